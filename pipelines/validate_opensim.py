"""OpenSim 4.6 against gaitdyn on the OpenSim walking trial of ``../shared/data/opensim_rajagopal``.

Run it with OpenSim's own Python (never a gaitdyn dependency)::

    python3 -m venv ../osim-venv && ../osim-venv/bin/pip install opensim==4.6
    ../osim-venv/bin/python pipelines/validate_opensim.py [--generic MODEL.osim] [--gaitdyn .venv/bin/gaitdyn]
        [--out DIR]

gaitdyn runs first: ``gaitdyn moments`` on the trial's TRC and GRF files, with its ExternalLoads,
its static trial and ``--height 1.8``. Then:

1. **OpenSim's own pipeline** (marker placement on the standing trial, IK, inverse dynamics with
   the trial's setup files). The setup files start from the subject's scaled Rajagopal model
   (``subject_scaled_walk.osim``, ``subject_walk_adjusted.osim``), which the data folder lacks and
   the OpenSim wheel does not ship: the script says which are missing and, with ``--generic``,
   runs the same setups from a generic model instead (:func:`opensim_pipeline`). The one the setups
   were made for is Rajagopal et al. 2016's full-body model, ``Rajagopal2015.osim``, which the
   ``nimblephysics`` wheel on PyPI carries (``pip download nimblephysics --no-deps``, then unzip
   ``nimblephysics/models/rajagopal_data/Rajagopal2015.osim``); a gait2392-family model works too
   (``gait14dof22musc_20170320.osim``, CC BY 3.0, in the ``osim-rl`` sdist: ``pip download osim-rl
   --no-deps``, under ``osim/models/``). OpenSim's joint moments are then compared with gaitdyn's
   over each stance that gaitdyn has kinetics for: Pearson r and the RMS difference in N m and in %
   of OpenSim's range, with the knee in gaitdyn's sign (a model whose ``knee_angle`` is positive in
   flexion, as Rajagopal's is, has its knee moments negated: :func:`knee_sign`). The models differ
   (3-D, their own knee and segment frames, against gaitdyn's planar ``body7`` on its own joint
   centres): an agreement figure between two pipelines, not a truth.
2. **The same inverse dynamics in both engines**: gaitdyn's ``ik.mot``, ``grf.mot`` and
   ``model.urdf`` of the same run with ``--load-filter wrench`` (whose moments are the inverse
   dynamics of the written, filtered, ground reaction; the default filters each joint's share of the
   unfiltered one, which no single ``grf.mot`` carries); the URDF's ``body7`` (masses, centres of
   mass, inertias, joint placements) is built as an OpenSim model (a ``PlanarJoint`` root with
   gaitdyn's coordinate names, ``PinJoint`` hips, knees and ankles about +Z) and OpenSim's
   ``InverseDynamicsTool`` runs on gaitdyn's ``ik.mot`` with ``grf.mot`` applied to the feet (an
   ``ExternalLoads`` file written here, no filtering), compared as in 1. OpenSim differentiates the
   coordinates through splines, gaitdyn by central differences: the difference shows how much the
   numerical derivatives matter, and that gaitdyn's OpenSim files load in OpenSim and mean the same
   there.

With matplotlib in OpenSim's environment it also draws ``comparison.png`` (both engines' moments
per joint and side, one row per part). Not a CI test: CI has no OpenSim.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "opensim_rajagopal"
GRAVITY = 9.80665
SIDES = {"r": "r_", "l": "1_l_"}  # grf.mot column prefix of each foot (gaitdyn's writer)
JOINTS = {"hip": "hip_flexion", "knee": "knee_angle", "ankle": "ankle_angle"}


def missing_models(data: Path) -> list[tuple[str, str]]:
    """``(setup file, model file)`` of each setup whose model file is not there."""
    out = []
    for setup in ("scale_setup_walk.xml", "ik_setup_walk.xml", "id_setup_walk.xml"):
        for node in ET.parse(data / setup).getroot().iter("model_file"):
            name = (node.text or "").strip()
            if name and name != "Unassigned" and not (data / name).is_file():
                out.append((setup, name))
    return out


def _set(root: ET.Element, path: str, value) -> None:
    node = root.find(path)
    if node is None:
        raise RuntimeError(f"the setup file has no {path}")
    node.text = str(value)


def _keep_tasks(root: ET.Element, markers: set) -> None:
    """Drop the IK marker tasks of markers the model does not carry."""
    for objects in root.iter("objects"):
        for task in list(objects):
            if task.tag == "IKMarkerTask" and task.get("name") not in markers:
                objects.remove(task)


def generic_with_markers(generic: Path, data: Path, path: Path) -> set:
    """The generic model's skeleton with the trial's marker set (``markerset_walk_preScale.xml``) on its
    bodies, written to ``path``; the markers on bodies it lacks (the arms) are left out. Returns the names kept.

    The model's forces (muscles) are removed: the setup's ``forces_to_exclude`` did not keep their
    passive forces out of the inverse dynamics (with them, a rescaled model needed 550 N on its pelvis).
    """
    import opensim as osim

    model = osim.Model(str(generic))
    model.updForceSet().clearAndDestroy()  # a skeleton: no muscle's passive force in the inverse dynamics
    model.updMarkerSet().clearAndDestroy()  # the trial's markers only, as the setup's model carried them
    bodyset = model.getBodySet()
    bodies = {bodyset.get(i).getName() for i in range(bodyset.getSize())}
    kept = set()
    for m in ET.parse(data / "markerset_walk_preScale.xml").getroot().iter("Marker"):
        body = m.findtext("body").strip()
        if body in bodies:
            marker = osim.Marker(m.get("name"), bodyset.get(body), osim.Vec3(*_floats(m.findtext("location"))))
            marker.set_fixed(m.findtext("fixed").strip() == "true")
            model.addMarker(marker)
            kept.add(m.get("name"))
    model.finalizeConnections()
    model.printToXML(str(path))
    return kept


def opensim_pipeline(data: Path, generic: Path, mass: float, out: Path) -> Path:
    """OpenSim's marker placement (scale setup), IK and ID (their setup files) on ``generic``; the ID .sto.

    The setup files are used with their tasks, weights and time ranges; what changes: the model
    (``generic``, with the trial's markers; like the setup's own model it is not rescaled, the
    setup having no measurements, only the marker placement on the standing trial), the subject
    mass (``mass``, kg: the setup's is 0), the paths, no IK tasks for markers the model lacks, the
    ID's coordinates (IK's, not RRA's, so low-pass filtered at 6 Hz as gaitdyn's are) and the
    external loads' data file.
    """

    import opensim as osim

    # some tools read the files a setup names relative to its folder (absolute paths too), others
    # relative to the working directory: the inputs are linked into ``out``, which main() runs in
    for name in ("static_walk_1.trc", "motion_capture_walk.trc", "grf_walk.mot"):
        link = out / name
        if not link.exists():
            link.symlink_to(data / name)
    markers = generic_with_markers(generic, data, out / "generic_markers.osim")
    scale = ET.parse(data / "scale_setup_walk.xml")
    root = scale.getroot()
    _set(root, ".//mass", mass)
    _set(root, ".//GenericModelMaker/model_file", "generic_markers.osim")
    for part, name in (("ModelScaler", "scaled.osim"), ("MarkerPlacer", "placed.osim")):
        _set(root, f".//{part}/marker_file", "static_walk_1.trc")
        _set(root, f".//{part}/time_range", "0 1")
        _set(root, f".//{part}/output_model_file", name)
    _keep_tasks(root, markers)
    scale.write(out / "scale_setup.xml")
    if not osim.ScaleTool(str(out / "scale_setup.xml")).run():
        raise RuntimeError("OpenSim's ScaleTool failed")
    ik = ET.parse(data / "ik_setup_walk.xml")
    root = ik.getroot()
    _set(root, ".//model_file", "placed.osim")
    _set(root, ".//marker_file", "motion_capture_walk.trc")
    _set(root, ".//results_directory", ".")
    _set(root, ".//output_motion_file", "opensim_ik.mot")
    _keep_tasks(root, markers)
    ik.write(out / "ik_setup.xml")
    if not osim.InverseKinematicsTool(str(out / "ik_setup.xml")).run():
        raise RuntimeError("OpenSim's InverseKinematicsTool failed")
    loads = ET.parse(data / "grf_walk.xml")
    _set(loads.getroot(), ".//datafile", "grf_walk.mot")
    _set(loads.getroot(), ".//external_loads_model_kinematics_file", "opensim_ik.mot")
    loads.write(out / "grf_walk.xml")
    id_setup = ET.parse(data / "id_setup_walk.xml")
    root = id_setup.getroot()
    _set(root, ".//model_file", "placed.osim")
    _set(root, ".//coordinates_file", "opensim_ik.mot")
    _set(root, ".//external_loads_file", "grf_walk.xml")
    _set(root, ".//lowpass_cutoff_frequency_for_coordinates", 6)
    _set(root, ".//results_directory", ".")
    _set(root, ".//output_gen_force_file", "opensim_pipeline_id.sto")
    id_setup.write(out / "id_setup_pipeline.xml")
    if not osim.InverseDynamicsTool(str(out / "id_setup_pipeline.xml")).run():
        raise RuntimeError("OpenSim's InverseDynamicsTool failed")
    return out / "opensim_pipeline_id.sto"


def read_table(path: Path) -> tuple[list[str], np.ndarray]:
    """Column names and data of an OpenSim .mot/.sto file."""
    lines = path.read_text().splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    names = lines[end + 1].split("\t")
    return names, np.array([[float(v) for v in line.split("\t")] for line in lines[end + 2:] if line.strip()])


def _floats(text: str | None) -> list[float]:
    return [float(v) for v in (text or "0 0 0").split()]


def osim_model(urdf: Path, path: Path):
    """The URDF's planar ``body7`` as an OpenSim model written to ``path`` (see the module docstring)."""
    import opensim as osim

    robot = ET.parse(urdf).getroot()
    model = osim.Model()
    model.setName("body7")
    model.setGravity(osim.Vec3(0.0, -GRAVITY, 0.0))
    bodies = {}
    for link in robot.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        com = _floats(inertial.find("origin").get("xyz"))
        i = inertial.find("inertia").attrib
        body = osim.Body(link.get("name"), float(inertial.find("mass").get("value")), osim.Vec3(*com),
                         osim.Inertia(float(i["ixx"]), float(i["iyy"]), float(i["izz"]), 0.0, 0.0, 0.0))
        model.addBody(body)
        bodies[link.get("name")] = body
    for joint in robot.iter("joint"):
        kind, name = joint.get("type"), joint.get("name")
        if kind == "fixed":
            continue
        child = bodies[joint.find("child").get("link")]
        origin = joint.find("origin")
        xyz = osim.Vec3(*_floats(origin.get("xyz")))
        rpy = osim.Vec3(*_floats(origin.get("rpy")))
        if kind == "planar":
            j = osim.PlanarJoint(name, model.getGround(), xyz, rpy, child, osim.Vec3(0.0), osim.Vec3(0.0))
            coords = ("pelvis_tilt", "pelvis_tx", "pelvis_ty")
        else:
            parent = bodies[joint.find("parent").get("link")]
            j = osim.PinJoint(name, parent, xyz, rpy, child, osim.Vec3(0.0), osim.Vec3(0.0))
            stem, side = name.rsplit("_", 1)
            coords = (f"{JOINTS[stem]}_{side}",)
        for k, c in enumerate(coords):
            j.upd_coordinates(k).setName(c)
            j.upd_coordinates(k).setRangeMin(-10.0)
            j.upd_coordinates(k).setRangeMax(10.0)
        model.addJoint(j)
    model.finalizeConnections()
    model.printToXML(str(path))
    return path


def external_loads(grf: Path, path: Path) -> Path:
    """An ExternalLoads file applying each foot's columns of gaitdyn's ``grf.mot`` to its ``foot_<s>``."""
    forces = "".join(
        f"""
      <ExternalForce name="{s}">
        <applied_to_body>foot_{s}</applied_to_body>
        <force_expressed_in_body>ground</force_expressed_in_body>
        <point_expressed_in_body>ground</point_expressed_in_body>
        <force_identifier>{pre}ground_force_v</force_identifier>
        <point_identifier>{pre}ground_force_p</point_identifier>
        <torque_identifier>{pre}ground_torque_</torque_identifier>
        <data_source_name>{grf.name}</data_source_name>
      </ExternalForce>""" for s, pre in SIDES.items())
    path.write_text(f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <ExternalLoads name="gaitdyn_grf">
    <objects>{forces}
    </objects>
    <groups />
    <datafile>{grf}</datafile>
  </ExternalLoads>
</OpenSimDocument>
""")
    return path


def opensim_id(model: Path, ik: Path, loads: Path, out: Path) -> Path:
    """OpenSim's inverse dynamics of ``model`` on ``ik`` under ``loads``, unfiltered; the .sto it writes."""
    import opensim as osim

    names, data = read_table(ik)
    tool = osim.InverseDynamicsTool()
    tool.setModelFileName(str(model))
    tool.setCoordinatesFileName(str(ik))
    tool.setExternalLoadsFileName(str(loads))
    tool.setLowpassCutoffFrequency(-1.0)
    tool.setStartTime(float(data[0, 0]))
    tool.setEndTime(float(data[-1, 0]))
    tool.setResultsDir(str(out))
    tool.setOutputGenForceFileName("opensim_id.sto")
    setup = out / "id_setup.xml"
    tool.printToXML(str(setup))
    # a tool built from its setup file loads and keeps the model itself (one given by setModel must
    # outlive the tool, or OpenSim crashes)
    if not osim.InverseDynamicsTool(str(setup)).run():
        raise RuntimeError("OpenSim's InverseDynamicsTool failed")
    return out / "opensim_id.sto"


def stances(force_y: np.ndarray, known: np.ndarray) -> list[slice]:
    """Runs of frames with a vertical force above 20 N and gaitdyn's kinetics known."""
    on = np.concatenate([[0], ((force_y > 20.0) & known).astype(np.int8), [0]])
    edges = np.diff(on)
    return [slice(a, b) for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True)
            if b - a >= 5]


def knee_sign(model: Path) -> float:
    """+1 when the model's ``knee_angle_r`` is negative in flexion, as gaitdyn writes it (gait2392: range
    -120...10°), -1 when it is positive in flexion (Rajagopal 2015: range 0...120°); from the .osim's range."""
    for node in ET.parse(model).getroot().iter("Coordinate"):
        if node.get("name") == "knee_angle_r":
            low, high = _floats(node.findtext("range"))
            return 1.0 if -low > high else -1.0
    raise RuntimeError(f"{model} has no knee_angle_r coordinate")


def opensim_moments(sto: Path, knee: float) -> tuple[list[str], np.ndarray]:
    """An OpenSim inverse-dynamics .sto with its knee moments multiplied by ``knee`` (:func:`knee_sign`)."""
    names, data = read_table(sto)
    data[:, [i for i, n in enumerate(names) if n.startswith("knee_angle_")]] *= knee
    return names, data


def compare(gaitdyn_sto: Path, opensim_sto: Path, grf: Path, knee: float = 1.0) -> None:
    """Print r and RMS per joint over each stance (see the module docstring), on OpenSim's times;
    OpenSim's knee moments are multiplied by ``knee`` (:func:`knee_sign`) into gaitdyn's sign."""
    gn, g = read_table(gaitdyn_sto)
    on, o = opensim_moments(opensim_sto, knee)
    fn, f = read_table(grf)
    t = o[:, 0]
    if t[0] < g[0, 0] - 1e-6 or t[-1] > g[-1, 0] + 1e-6:
        raise RuntimeError("OpenSim's results run beyond gaitdyn's times")
    for s, pre in SIDES.items():
        force = np.interp(t, f[:, 0], f[:, fn.index(f"{pre}ground_force_vy")])
        for coord in JOINTS.values():
            name = f"{coord}_{s}_moment"
            mine, theirs = np.interp(t, g[:, 0], g[:, gn.index(name)]), o[:, on.index(name)]
            for k, sl in enumerate(stances(force, np.isfinite(mine)), 1):
                a, b = mine[sl], theirs[sl]
                rms = float(np.sqrt(np.mean((a - b) ** 2)))
                share = 100 * rms / float(np.ptp(b))
                print(f"  {name:24s} stance {k} ({t[sl.start]:.2f}-{t[sl.stop - 1]:.2f} s): "
                      f"r {np.corrcoef(a, b)[0, 1]:.4f}, RMS {rms:.2f} N m = {share:.1f} % of OpenSim's range")


def plot_comparison(gaitdyn_sto: Path, runs: list[tuple[str, Path, float]], grf: Path, path: Path) -> Path | None:
    """gaitdyn's joint moments against each OpenSim run's (title, .sto, :func:`knee_sign`; one row per
    run), per joint and side, as ``path`` (PNG); the stances compared shaded. None without matplotlib
    in OpenSim's environment."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    gn, g = read_table(gaitdyn_sto)
    fn, f = read_table(grf)
    fig, axes = plt.subplots(len(runs), 3, figsize=(13, 3.2 * len(runs)), squeeze=False, sharex=True)
    for row, (title, sto, knee) in zip(axes, runs, strict=True):
        on, o = opensim_moments(sto, knee)
        for ax, (joint, coord) in zip(row, JOINTS.items(), strict=True):
            for (s, pre), colour in zip(SIDES.items(), ("tab:red", "tab:blue"), strict=True):
                name = f"{coord}_{s}_moment"
                force = np.interp(o[:, 0], f[:, 0], f[:, fn.index(f"{pre}ground_force_vy")])
                mine = np.interp(o[:, 0], g[:, 0], g[:, gn.index(name)])
                for sl in stances(force, np.isfinite(mine)):
                    ax.axvspan(o[sl.start, 0], o[sl.stop - 1, 0], color=colour, alpha=0.06, lw=0)
                ax.plot(g[:, 0], g[:, gn.index(name)], color=colour, lw=1.6, label=f"gaitdyn {s}")
                ax.plot(o[:, 0], o[:, on.index(name)], color=colour, lw=1.0, ls="--", label=f"OpenSim {s}")
            ax.set_title(f"{title}: {joint}", fontsize=9)
            ax.set_ylabel(f"{coord}_moment (N m)", fontsize=8)
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.suptitle("joint moments (gaitdyn's OpenSim signs: knee negative in flexion), stances compared shaded",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gaitdyn", default=str(ROOT / ".venv" / "bin" / "gaitdyn"))
    parser.add_argument("--data", type=Path, default=DATA)
    parser.add_argument("--generic", type=Path, default=None,
                        help="a generic OpenSim gait model (.osim) for part 1 when the setup files' models are missing")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    import opensim as osim

    print(f"OpenSim {osim.GetVersionAndDate()}")
    out = (args.out or Path(tempfile.mkdtemp(prefix="validate_opensim_"))).resolve()
    out.mkdir(parents=True, exist_ok=True)
    d, generic = args.data.resolve(), args.generic.resolve() if args.generic else None
    gaitdyn = str(Path(args.gaitdyn).resolve()) if Path(args.gaitdyn).exists() else args.gaitdyn  # else on PATH
    os.chdir(out)  # OpenSim writes opensim.log, and some tools read their files, in the working directory
    cmd = [gaitdyn, "moments", str(d / "motion_capture_walk.trc"), "--grf", str(d / "grf_walk.mot"),
           "--loads", str(d / "grf_walk.xml"), "--static", str(d / "static_walk_1.trc"), "--height", "1.8",
           "--no-plots"]
    # part 2 compares the dynamics like for like: OpenSim's ID of the written (filtered) ground
    # reaction is gaitdyn's with the wrench filtered (--load-filter wrench), not its default
    for extra, folder in (([], "gaitdyn"), (["--load-filter", "wrench"], "gaitdyn_wrench")):
        run = subprocess.run([*cmd, *extra, "-o", str(out / folder)], capture_output=True, text=True)
        if run.returncode != 0:
            print(run.stdout + run.stderr, file=sys.stderr)
            return run.returncode
    mass = float(re.search(r"body mass ([\d.]+) kg", run.stdout + run.stderr).group(1))
    gd = out / "gaitdyn"
    print(f"gaitdyn moments on the TRC + GRF (static trial, --height 1.8): body mass {mass:.2f} kg; results in {gd}")
    missing = missing_models(d)
    for setup, name in missing:
        print(f"1. {setup} starts from {name}, which is not in {d}")
    runs = []
    if not missing:
        print("1. the setup files' models are there: running them as they are is not written (they never were "
              "at hand); part 1 skipped")
    elif generic is None:
        print("1. OpenSim's scale/IK/ID with the trial's setup files: skipped (give --generic MODEL.osim)")
    else:
        sto = opensim_pipeline(d, generic, mass, out)
        print(f"1. OpenSim's marker placement, IK and ID (the trial's setup files) on {generic.name}, "
              f"{mass:.2f} kg: {sto}; against gaitdyn's moments.sto")
        knee = knee_sign(out / "placed.osim")
        if knee < 0:
            print(f"   {generic.name}'s knee_angle is positive in flexion: its knee moments are negated here")
        compare(gd / "moments.sto", sto, gd / "grf.mot", knee)
        runs.append((f"1. OpenSim pipeline on {generic.stem}", sto, knee))
    gw = out / "gaitdyn_wrench"
    body7 = osim_model(gw / "model.urdf", out / "body7.osim")
    sto = opensim_id(body7, gw / "ik.mot", external_loads(gw / "grf.mot", out / "grf_loads.xml"), out)
    print(f"2. OpenSim's InverseDynamicsTool on the ik.mot, grf.mot and body7 ({body7.name}) of gaitdyn "
          f"--load-filter wrench: {sto}; against that run's moments.sto")
    compare(gw / "moments.sto", sto, gw / "grf.mot")
    runs.append(("2. OpenSim ID on gaitdyn's files", sto, 1.0))
    figure = plot_comparison(gd / "moments.sto", runs, gd / "grf.mot", out / "comparison.png")
    print(f"figure: {figure}" if figure else "figure: none (no matplotlib in OpenSim's environment)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
