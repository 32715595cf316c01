"""OpenSim 4.6 against gaitdyn on the OpenSim walking trial of ``../shared/data/opensim_rajagopal``.

Run it with OpenSim's own Python (never a gaitdyn dependency)::

    python3 -m venv ../osim-venv && ../osim-venv/bin/pip install opensim==4.6
    ../osim-venv/bin/python pipelines/validate_opensim.py [--gaitdyn .venv/bin/gaitdyn] [--out DIR]

1. **OpenSim's own pipeline** (scale, IK, inverse dynamics with the trial's setup files): the
   setup files name the models they start from (``subject_scaled_walk.osim``,
   ``subject_walk_adjusted.osim``); where those are not in the data folder this part reports which
   one is missing and is skipped (the OpenSim wheel ships no models).
2. **The same inverse dynamics in both engines**: ``gaitdyn moments`` on the trial's TRC and GRF
   files (with its static trial, ``--height 1.8``) writes ``ik.mot``, ``grf.mot`` and
   ``model.urdf``; the URDF's ``body7`` (masses, centres of mass, inertias, joint placements) is
   built as an OpenSim model (a ``PlanarJoint`` root with gaitdyn's coordinate names, ``PinJoint``
   hips, knees and ankles about +Z) and OpenSim's ``InverseDynamicsTool`` runs on gaitdyn's
   ``ik.mot`` with ``grf.mot`` applied to the feet (an ``ExternalLoads`` file written here, no
   filtering). Per joint, over each stance that gaitdyn has kinetics for (the foot's vertical force
   above 20 N), it prints Pearson r and the RMS difference in N m and in % of OpenSim's range.
   OpenSim differentiates the coordinates through splines, gaitdyn by central differences: the
   difference shows how much the numerical derivatives matter, and that gaitdyn's OpenSim files
   load in OpenSim and mean the same there.

Not a CI test: CI has no OpenSim.
"""

from __future__ import annotations

import argparse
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


def compare(gaitdyn_sto: Path, opensim_sto: Path, grf: Path) -> None:
    """Print r and RMS per joint over each stance (see the module docstring)."""
    gn, g = read_table(gaitdyn_sto)
    on, o = read_table(opensim_sto)
    fn, f = read_table(grf)
    if not (np.allclose(g[:, 0], o[:, 0], atol=1e-6) and np.allclose(g[:, 0], f[:, 0], atol=1e-6)):
        raise RuntimeError("gaitdyn's and OpenSim's results are not on the same times")
    for s, pre in SIDES.items():
        for coord in JOINTS.values():
            name = f"{coord}_{s}_moment"
            mine, theirs = g[:, gn.index(name)], o[:, on.index(name)]
            for k, sl in enumerate(stances(f[:, fn.index(f"{pre}ground_force_vy")], np.isfinite(mine)), 1):
                a, b = mine[sl], theirs[sl]
                rms = float(np.sqrt(np.mean((a - b) ** 2)))
                share = 100 * rms / float(np.ptp(b))
                print(f"  {name:24s} stance {k} ({g[sl.start, 0]:.2f}-{g[sl.stop - 1, 0]:.2f} s): "
                      f"r {np.corrcoef(a, b)[0, 1]:.4f}, RMS {rms:.2f} N m = {share:.1f} % of OpenSim's range")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gaitdyn", default=str(ROOT / ".venv" / "bin" / "gaitdyn"))
    parser.add_argument("--data", type=Path, default=DATA)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    import opensim as osim

    print(f"OpenSim {osim.GetVersionAndDate()}")
    missing = missing_models(args.data)
    if missing:
        for setup, name in missing:
            print(f"1. OpenSim's scale/IK/ID with the trial's setup files: skipped, {setup} starts from {name}, "
                  f"which is not in {args.data}")
    else:
        print("1. the setup files' models are there: running them is not written yet (they never were at hand)")
    out = args.out or Path(tempfile.mkdtemp(prefix="validate_opensim_"))
    out.mkdir(parents=True, exist_ok=True)
    d = args.data
    cmd = [args.gaitdyn, "moments", str(d / "motion_capture_walk.trc"), "--grf", str(d / "grf_walk.mot"),
           "--loads", str(d / "grf_walk.xml"), "--static", str(d / "static_walk_1.trc"), "--height", "1.8",
           "-o", str(out / "gaitdyn"), "--no-plots"]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stdout + run.stderr, file=sys.stderr)
        return run.returncode
    mass = re.search(r"body mass ([\d.]+) kg", run.stdout + run.stderr)
    print(f"2. gaitdyn moments on the TRC + GRF: {mass.group(0) if mass else ''}; results in {out / 'gaitdyn'}")
    gd = out / "gaitdyn"
    model = osim_model(gd / "model.urdf", out / "body7.osim")
    sto = opensim_id(model, gd / "ik.mot", external_loads(gd / "grf.mot", out / "grf_loads.xml"), out)
    print(f"   OpenSim's InverseDynamicsTool on gaitdyn's ik.mot, grf.mot and body7 ({model.name}): {sto}")
    compare(gd / "moments.sto", sto, gd / "grf.mot")
    return 0


if __name__ == "__main__":
    sys.exit(main())
