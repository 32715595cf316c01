"""Write a :class:`~gaitdyn.moments.pipeline.MomentsResult` as files, all at once or not at all.

The output folder holds

``moments.csv``
    time (s) and every time series of :attr:`MomentsResult.columns` (names carry units and signs);
``cycles.csv``
    each variable over the gait cycle (0-100 %, 101 rows): mean and SD per side over the cycles
    (moments and ground reactions only over the cycles whose stance lies on a plate);
``moments.sto``
    the joint moments as OpenSim's inverse-dynamics output (``hip_flexion_r_moment``,
    ``knee_angle_r_moment``, ``ankle_angle_r_moment``: generalized forces of OpenSim's gait-model
    coordinates, which for gaitdyn's planar models equal Pinocchio's tau);
``ik.mot``, ``grf.mot``, ``model.urdf``
    the processed kinematics (body7 only) and ground reactions in OpenSim's formats, and the
    subject-scaled model: ``gaitdyn moments --ik ik.mot --grf grf.mot --urdf model.urdf`` reproduces the moments;
``trajectory.npz``
    the replay's input (:mod:`gaitdyn.trajectory`);
``angles.png``, ``moments.png``, ``grf.png``
    the curves over the gait cycle.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitdyn.io import output_dir
from gaitdyn.mocap.events import normalise_cycle
from gaitdyn.mocap.opensim import Table, write_sto
from gaitdyn.trajectory import Trajectory

_KINETIC = ("moment", "reaction", "grf_", "cop_")
#: gaitdyn joint -> OpenSim gait-model coordinate (same positive direction as Pinocchio's q).
OPENSIM_COORDINATES = {"hip": "hip_flexion", "knee": "knee_angle", "ankle": "ankle_angle"}


def _is_kinetic(name: str) -> bool:
    return any(k in name for k in _KINETIC)


def cycle_curves(result) -> dict[str, dict[str, np.ndarray]]:
    """Each column over each of its side's cycles: ``{column: {side: (n_cycles, 101)}}``."""
    out: dict[str, dict[str, np.ndarray]] = {}
    for side in result.sides:
        k = side[0].lower()
        cycles = result.cycles.get(side, [])
        for name, series in result.columns.items():
            if name.split("_")[1] != k:
                continue
            rows = [normalise_cycle(result.time, series, t0, t1) for t0, t1, ok in cycles
                    if ok or not _is_kinetic(name)]
            if rows:
                out.setdefault(name, {})[side] = np.array(rows)
    return out


def _write_csv(path: Path, header: list[str], rows: np.ndarray) -> None:
    """CSV with 17 significant digits (a float64 round trip is exact)."""
    np.savetxt(path, rows, delimiter=",", fmt="%.17g", header=",".join(header), comments="")


def _opensim_tables(result):
    """ik.mot and grf.mot tables (body7 or one leg3 per side) and the moments table."""
    name, (urdf, model) = next(iter(result.models.items()))
    state = result.states[name]
    from gaitdyn.dynamics import q_to_segments

    root, angles = q_to_segments(model, state.q)
    cols, data = ["pelvis_tilt", "pelvis_tx", "pelvis_ty"], [np.rad2deg(angles[:, 0]), root[:, 0], root[:, 1]]
    for j in range(2, model.njoints):
        joint, side = model.names[j].split("_")
        cols.append(f"{OPENSIM_COORDINATES[joint]}_{side}")
        data.append(np.rad2deg(state.q[:, model.idx_qs[j]]))
    ik = Table(cols, result.time, np.column_stack(data), {"inDegrees": "yes"}, "ik")
    grf_cols, grf_data = [], []
    for i, (side, loads) in enumerate(result.loads.items()):
        pre = "" if i == 0 else f"{i}_"
        cop = result.model_cops[side]
        for stem, arr in (("ground_force_v", loads.force), ("ground_force_p", cop)):
            grf_cols += [f"{pre}{side[0].lower()}_{stem}{a}" for a in "xyz"]
            grf_data.append(np.nan_to_num(arr))
    for i, (side, loads) in enumerate(result.loads.items()):
        pre = "" if i == 0 else f"{i}_"
        grf_cols += [f"{pre}{side[0].lower()}_ground_torque_{a}" for a in "xyz"]
        grf_data.append(loads.free_moment)
    grf = Table(grf_cols, result.time, np.column_stack(grf_data), {"inDegrees": "no"}, "grf")
    mom_cols, mom_data = [], []
    for res in result.inverse.values():
        for j, jn in enumerate(res.joint_names):
            joint, side = jn.split("_")
            mom_cols.append(f"{OPENSIM_COORDINATES[joint]}_{side}_moment")
            mom_data.append(res.moments[:, j])
        if res.segment_names[0].startswith("thigh"):  # leg3: the hip moment is the root's Mz
            mom_cols.append(f"hip_flexion_{res.segment_names[0][-1]}_moment")
            mom_data.append(res.residual[:, 2])
    moments = Table(mom_cols, result.time, np.column_stack(mom_data), {"inDegrees": "no"}, "inverse_dynamics")
    return ik, grf, moments, urdf


def write_outputs(result, out: str | Path, *, plots: bool = True) -> dict[str, Path]:
    """Write every output file into ``out`` (replaced whole; nothing written on failure).

    Returns
    -------
    dict of str to Path
        What was written, by kind (``moments``, ``cycles``, ``sto``, ``ik``, ``grf``, ``urdf``,
        ``trajectory``, and the plots).
    """
    out = Path(out)
    curves = cycle_curves(result)
    with output_dir(out) as tmp:
        names = list(result.columns)
        _write_csv(tmp / "moments.csv", ["time_s", *names],
                   np.column_stack([result.time] + [result.columns[n] for n in names]))
        header, cols = ["percent"], [np.linspace(0, 100, 101)]
        for name, sides in curves.items():
            (arr,) = sides.values()  # a column belongs to one side
            header += [f"{name}_mean", f"{name}_sd"]
            cols += [arr.mean(axis=0), arr.std(axis=0, ddof=1) if len(arr) > 1 else np.zeros(101)]
        _write_csv(tmp / "cycles.csv", header, np.column_stack(cols))
        ik, grf, moments, urdf = _opensim_tables(result)
        write_sto(tmp / "moments.sto", moments)
        if "body7" in result.models:
            write_sto(tmp / "ik.mot", ik)
            write_sto(tmp / "grf.mot", grf)
        (tmp / "model.urdf").write_text(urdf)
        name = next(iter(result.states))
        forces = {f"foot_{s[0].lower()}": np.where(result.loads[s].loaded[:, None], result.loads[s].force, np.nan)
                  for s in result.loads}
        cops = {f"foot_{s[0].lower()}": result.model_cops[s] for s in result.loads}
        Trajectory(urdf, result.time, result.states[name].q, forces, cops).save(tmp / "trajectory.npz")
        if plots:
            _plots(result, curves, tmp)
    written = {"moments": "moments.csv", "cycles": "cycles.csv", "sto": "moments.sto", "urdf": "model.urdf",
               "trajectory": "trajectory.npz"}
    if "body7" in result.models:
        written.update(ik="ik.mot", grf="grf.mot")
    if plots:
        written.update(angles_png="angles.png", moments_png="moments.png", grf_png="grf.png")
    return {k: out / v for k, v in written.items()}


def _label(name: str) -> str:
    """``hip_r_extension_moment`` -> ``hip extension`` (the side goes to the legend)."""
    parts = name.split("_")
    return " ".join([parts[0]] + [p for p in parts[2:] if p != "moment"])


def _plots(result, curves, folder: Path) -> None:
    from gaitdyn.viz.plots import plot_grf, plot_joint_angles, plot_joint_moments

    def by_variable(suffix):
        groups: dict[str, dict[str, np.ndarray]] = {}
        for name, sides in curves.items():
            if name.endswith(suffix):
                key = _label(name.removesuffix(suffix))
                for side, arr in sides.items():
                    groups.setdefault(key, {})[side] = arr
        return groups

    angles = by_variable("_deg")
    if angles:
        plot_joint_angles(angles, path=folder / "angles.png")
    moments = by_variable("_Nm_per_kg")
    if moments:
        plot_joint_moments(moments, path=folder / "moments.png")
    forces = {s: np.where(result.loads[s].loaded[:, None], result.loads[s].force, np.nan) for s in result.loads}
    plot_grf(result.time, forces, body_weight=result.mass * 9.80665, path=folder / "grf.png")
