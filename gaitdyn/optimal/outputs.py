"""Data files of a solved gait: trajectory, joint torques, per-foot GRF and CoP, summary.

Written into a folder (the caller makes it atomic with :func:`gaitdyn.io.output_dir`):

``trajectory.npz``
    :class:`~gaitdyn.trajectory.Trajectory` of ``n_strides`` strides at 100 Hz, loads on ``sole_s``;
``torques.csv``
    time (s) and each joint's torque (N m, Pinocchio's sign: proximal on distal, CCW about +Z);
``grf.csv``
    time (s) and per foot Fx, Fy (N, on the foot, world) and CoP x (m; empty where unloaded);
``summary.json``
    solver statistics, the figures of :func:`gaitdyn.optimal.figures.gait_figures` (null
    where a figure does not exist, such as the second vGRF peak of a single-peaked curve) and,
    under ``consistency``, Pinocchio's checks (:func:`gaitdyn.optimal.verify.consistency`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitdyn.io import json_text

RATE = 100.0


def _csv(path: Path, header, columns) -> None:
    np.savetxt(path, np.column_stack(columns), delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def write_solution(sol, folder, *, n_strides: int = 2, figures: dict | None = None,
                   consistency: dict | None = None) -> list[Path]:
    """Write the data files of the module docstring into ``folder``; returns their paths.

    ``summary.json`` is written with ``figures``, and holds ``consistency`` when it is given.

    The plots and the replay are drawn by :func:`gaitdyn.viz.solution_plots.plot_solution` and
    :func:`gaitdyn.viz.write_html` (computation draws nothing).
    """
    folder = Path(folder)
    traj = sol.to_trajectory(n_strides, RATE)
    traj.save(folder / "trajectory.npz")
    smp = sol.resample(n_strides, RATE)
    names = sol.joint_names
    _csv(folder / "torques.csv", ["time_s", *(f"{j}_Nm" for j in names)], [smp.time, smp.tau])
    loads = smp.foot_loads()
    cols, header = [smp.time], ["time_s"]
    for side in ("r", "l"):
        cols += [loads.force[side][:, 0], loads.force[side][:, 1], loads.cop[side]]
        header += [f"Fx_{side}_N", f"Fy_{side}_N", f"cop_x_{side}_m"]
    _csv(folder / "grf.csv", header, cols)
    paths = [folder / n for n in ("trajectory.npz", "torques.csv", "grf.csv")]
    if figures is not None:
        summary = {k: v for k, v in figures.items() if not isinstance(v, np.ndarray) and k not in
                   ("angles_deg", "moment_curves", "reference_deg")}
        summary["solver"] = sol.stats
        summary["kind"] = sol.kind
        if consistency is not None:
            summary["consistency"] = consistency
        (folder / "summary.json").write_text(json_text(summary, indent=2) + "\n")
        paths.append(folder / "summary.json")
    return paths
