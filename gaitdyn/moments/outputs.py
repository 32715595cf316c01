"""Write a :class:`~gaitdyn.moments.result.MomentsResult` as data files, all at once or not at all.

The output folder holds

``moments.csv``
    time (s) and every time series of :attr:`MomentsResult.columns` (names carry units and signs;
    a leg's kinetic columns are NaN over a stance off the plates, and all of them over the trial's
    first and last 1 / (2 cutoff): :mod:`gaitdyn.moments.stances`);
``cycles.csv``
    each variable over the gait cycle (0-100 %, 101 rows): mean and SD per side over the cycles
    (moments and ground reactions only over the cycles whose stance lies on a plate, and up to
    their ``kinetics_until_s``; a cycle more than 10 % off the median stride is left out);
``cycle_list.csv``
    one row per gait cycle: side, start, end and foot off (s), whether its stance is on a plate
    (``stance_on_plate``, 1/0: kinetics), whether it enters the means (``in_means``) and until
    when its kinetics hold (``kinetics_until_s``: the end, or earlier where its next strike is off
    the plates, :attr:`~gaitdyn.moments.result.Cycle.kinetic_end`);
``moments.sto``
    the joint moments as OpenSim's inverse-dynamics output (``hip_flexion_r_moment``,
    ``knee_angle_r_moment``, ``ankle_angle_r_moment``: generalized forces of OpenSim's gait-model
    coordinates, which for gaitdyn's planar models equal Pinocchio's tau);
``ik.mot``, ``grf.mot``, ``model.urdf``
    the processed kinematics (body7 only) and ground reactions in OpenSim's formats, and the
    subject-scaled model: ``gaitdyn moments --ik ik.mot --grf grf.mot --urdf model.urdf`` reproduces the moments
    (``ik.mot``'s header line ``gaitdyn_lowpass_hz`` says the cutoff its coordinates were filtered at,
    from which that rerun masks the filter's margins; ``grf.mot`` has zeros where ``moments.csv`` has NaN);
``trajectory.npz``
    the replay's input (:mod:`gaitdyn.trajectory`);
``settings.json``
    how the result was made (:func:`gaitdyn.moments.options.write_settings`): ``gaitdyn moments
    --settings settings.json`` reruns it.

Only data files: the plots of a result (``angles.png``, ``moments.png``, ``grf.png``) are drawn by
:func:`gaitdyn.viz.moments_plots.plot_result`, which the ``gaitdyn moments`` command calls into the
same folder (:func:`write_files` writes into a folder the caller holds, :func:`write_outputs` makes
the folder itself, whole or not at all).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitdyn.conventions import OPENSIM_COORDINATES, Side, parse_column, parse_joint
from gaitdyn.dynamics import q_to_segments
from gaitdyn.io import atomic_write, output_dir
from gaitdyn.mocap.events import nan_mean_sd, normalise_cycle
from gaitdyn.mocap.opensim import Table, write_sto
from gaitdyn.moments.opensim_inputs import LOWPASS_KEY
from gaitdyn.moments.options import SETTINGS_FILE, write_settings
from gaitdyn.moments.stances import is_kinetic
from gaitdyn.trajectory import Trajectory

__all__ = ["cycle_curves", "write_files", "write_outputs"]


def _cycle_rows(time, series: list, cycle, kinetic: bool) -> np.ndarray:
    """Columns over one cycle, shape (101, k): :func:`normalise_cycle` once, on the samples that bracket it.

    A kinetic block is NaN after the cycle's :attr:`~gaitdyn.moments.result.Cycle.kinetic_end`.
    """
    # normalise_cycle reads each point's bracketing samples j and j + 1: from the start's j to the end's j + 1
    lo = max(int(np.searchsorted(time, cycle.start, side="right")) - 1, 0)
    hi = min(int(np.searchsorted(time, cycle.end, side="right")) + 1, len(time))
    rows = normalise_cycle(time[lo:hi], np.column_stack([s[lo:hi] for s in series]), cycle.start, cycle.end)
    if kinetic and cycle.kinetic_end is not None:
        rows[np.linspace(cycle.start, cycle.end, len(rows)) > cycle.kinetic_end] = np.nan
    return rows


def cycle_curves(result) -> dict[str, dict[str, np.ndarray]]:
    """Each column over each of its side's cycles: ``{column: {side: (n_cycles, 101)}}``.

    Kinetic columns (moments, reactions, ground loads) only over the cycles whose stance is on a
    plate, and NaN after a cycle's ``kinetic_end`` (its next strike off the plates). The columns
    of one side and kind are normalised together, one block per cycle.
    """
    groups: dict = {}
    for name in result.columns:
        side = parse_column(name).side
        if side in result.sides:
            groups.setdefault((side, is_kinetic(name)), []).append(name)
    curves = {}
    for (side, kinetic), names in groups.items():
        cycles = [c for c in result.cycles_of(side) if c.stride_ok and (c.on_plate or not kinetic)]
        if cycles:
            series = [result.columns[name] for name in names]
            rows = np.stack([_cycle_rows(result.time, series, c, kinetic) for c in cycles])  # (n_cycles, 101, k)
            curves.update({name: {side: np.ascontiguousarray(rows[:, :, i])} for i, name in enumerate(names)})
    return {name: curves[name] for name in result.columns if name in curves}


def _write_csv(path: Path, header: list[str], rows: np.ndarray) -> None:
    """CSV with 17 significant digits (a float64 round trip is exact), written atomically."""
    with atomic_write(path) as fh:
        np.savetxt(fh, rows, delimiter=",", fmt="%.17g", header=",".join(header), comments="")


def _model_sides(model) -> list:
    """The legs a model carries (it has their ``foot_<s>`` frame)."""
    return [s for s in Side if model.existFrame(f"foot_{s.code}")]


def _ik_table(result, model, state) -> Table:
    root, angles = q_to_segments(model, state.q)
    cols, data = ["pelvis_tilt", "pelvis_tx", "pelvis_ty"], [np.rad2deg(angles[:, 0]), root[:, 0], root[:, 1]]
    for j in range(2, model.njoints):
        joint, side = parse_joint(model.names[j])
        cols.append(f"{OPENSIM_COORDINATES[joint]}_{side.code}")
        data.append(np.rad2deg(state.q[:, model.idx_qs[j]]))
    header = {"inDegrees": "yes"}
    if result.options is not None:  # how the coordinates were filtered: what --ik needs to mask the filter's margins
        header[LOWPASS_KEY] = "none" if result.options.cutoff is None else f"{result.options.cutoff:g}"
    return Table(cols, result.time, np.column_stack(data), header, "ik")


def _grf_table(result, sides) -> Table:
    """Each model foot's ground reaction at the model's centre of pressure, in OpenSim's layout."""
    cols, data = [], []
    for i, side in enumerate(sides):
        pre = "" if i == 0 else f"{i}_"
        for stem, arr in (("ground_force_v", result.loads[side].force), ("ground_force_p", result.model_cops[side])):
            cols += [f"{pre}{side.code}_{stem}{a}" for a in "xyz"]
            data.append(np.nan_to_num(arr))
    for i, side in enumerate(sides):
        pre = "" if i == 0 else f"{i}_"
        cols += [f"{pre}{side.code}_ground_torque_{a}" for a in "xyz"]
        data.append(result.loads[side].free_moment)
    return Table(cols, result.time, np.column_stack(data), {"inDegrees": "no"}, "grf")


def _moments_table(result) -> Table:
    """Every model's joint moments as OpenSim generalized forces (a leg3's hip: the root's Mz)."""
    cols, data = [], []
    for res in result.inverse.values():
        for j, jn in enumerate(res.joint_names):
            joint, side = parse_joint(jn)
            cols.append(f"{OPENSIM_COORDINATES[joint]}_{side.code}_moment")
            data.append(res.moments[:, j])
        root = res.segment_names[0]
        if root.startswith("thigh"):  # leg3: the hip moment is the root's Mz
            side = parse_joint(root)[1]
            cols.append(f"{OPENSIM_COORDINATES['hip']}_{side.code}_moment")
            data.append(res.residual[:, 2])
    return Table(cols, result.time, np.column_stack(data), {"inDegrees": "no"}, "inverse_dynamics")


def _cycles_table(curves) -> tuple[list[str], np.ndarray]:
    header, cols = ["percent"], [np.linspace(0, 100, 101)]
    for name, sides in curves.items():
        (arr,) = sides.values()  # a column belongs to one side
        header += [f"{name}_mean", f"{name}_sd"]
        mean, sd = nan_mean_sd(arr)
        cols += [mean, sd if len(arr) > 1 else np.zeros(101)]
    return header, np.column_stack(cols)


def write_files(result, folder) -> dict[str, str]:
    """Write every data file of ``result`` into the existing ``folder``; return their names by kind.

    Kinds: ``moments``, ``cycles``, ``sto``, ``urdf``, ``trajectory``, ``ik`` and ``grf`` (a
    whole-body model only) and ``settings`` (a result that knows its options).
    """
    folder = Path(folder)
    names = list(result.columns)
    _write_csv(folder / "moments.csv", ["time_s", *names],
               np.column_stack([result.time] + [result.columns[n] for n in names]))
    _write_csv(folder / "cycles.csv", *_cycles_table(cycle_curves(result)))
    with atomic_write(folder / "cycle_list.csv") as fh:
        fh.write("side,start_s,end_s,foot_off_s,stance_on_plate,in_means,kinetics_until_s\n")
        for c in result.cycles:
            fh.write(f"{c.side.value},{c.start:.17g},{c.end:.17g},{'' if c.foot_off is None else f'{c.foot_off:.17g}'},"
                     f"{int(c.on_plate)},{int(c.stride_ok)},{c.kinetics_until:.17g}\n")
    written = {"moments": "moments.csv", "cycles": "cycles.csv", "cycle_list": "cycle_list.csv",
               "sto": "moments.sto", "urdf": "model.urdf", "trajectory": "trajectory.npz"}
    write_sto(folder / "moments.sto", _moments_table(result))
    name = next(iter(result.states))
    urdf, model = result.models[name]
    legs = _model_sides(model)
    if len(legs) == 2:  # a whole-body model: OpenSim's coordinates and ground reactions reproduce it
        write_sto(folder / "ik.mot", _ik_table(result, model, result.states[name]))
        write_sto(folder / "grf.mot", _grf_table(result, legs))
        written.update(ik="ik.mot", grf="grf.mot")
    with atomic_write(folder / "model.urdf") as fh:
        fh.write(urdf)
    forces = {f"foot_{s.code}": np.where(result.loads[s].loaded[:, None], result.loads[s].force, np.nan)
              for s in legs}
    cops = {f"foot_{s.code}": result.model_cops[s] for s in legs}
    Trajectory(urdf, result.time, result.states[name].q, forces, cops).save(folder / "trajectory.npz")
    if result.options is not None:
        write_settings(folder, result.options, result.source)
        written["settings"] = SETTINGS_FILE
    return written


def write_outputs(result, out: str | Path) -> dict[str, Path]:
    """Write every data file into the folder ``out`` (created or replaced whole; nothing on failure).

    Returns
    -------
    dict of str to Path
        What was written, by kind (see :func:`write_files`).

    Examples
    --------
    >>> paths = write_outputs(result, "results")  # doctest: +SKIP
    >>> paths["moments"].name  # doctest: +SKIP
    'moments.csv'
    """
    out = Path(out)
    with output_dir(out) as tmp:
        written = write_files(result, tmp)
    return {k: out / v for k, v in written.items()}
