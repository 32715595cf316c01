"""Files of a solved gait: trajectory, joint torques, per-foot GRF and CoP, plots, replay, summary.

Written into a folder (the caller makes it atomic with :func:`gaitdyn.io.output_dir`):

``trajectory.npz``
    :class:`~gaitdyn.trajectory.Trajectory` of ``n_strides`` strides at 100 Hz, loads on ``sole_s``;
``torques.csv``
    time (s) and each joint's torque (N m, Pinocchio's sign: proximal on distal, CCW about +Z);
``grf.csv``
    time (s) and per foot Fx, Fy (N, on the foot, world) and CoP x (m; empty where unloaded);
``angles.png``, ``moments.png``, ``grf.png``
    one stride from the right heel strike (clinical signs; moments in N m/kg);
``replay.html``
    the self-contained 3-D replay;
``summary.json``
    solver statistics and the figures of :func:`gaitdyn.optimal.figures.gait_figures`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

RATE = 100.0


def _csv(path: Path, header, columns) -> None:
    np.savetxt(path, np.column_stack(columns), delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def write_solution(sol, folder, *, n_strides: int = 2, figures: dict | None = None) -> list[Path]:
    """Write the files of the module docstring into ``folder``; returns their paths."""
    from gaitdyn.viz import write_html
    from gaitdyn.viz.plots import plot_grf, plot_joint_angles, plot_joint_moments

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
        pct = figures["percent"]
        label = {"hip": "hip flexion", "knee": "knee flexion", "ankle": "ankle dorsiflexion"}
        angles = {label[j]: {"Right": a[None]} for j, a in figures["angles_deg"].items()}
        normative = {label[j]: (pct, c, np.zeros_like(c)) for j, c in figures.get("reference_deg", {}).items()}
        plot_joint_angles(angles, path=folder / "angles.png", normative=normative or None,
                          title=f"Joint angles ({sol.kind} gait; dashed: tracked reference)")
        moments = {k.replace("_", " "): {"Right": v[None]} for k, v in figures["moment_curves"].items()}
        plot_joint_moments(moments, path=folder / "moments.png", title=f"Joint moments ({sol.kind} gait)")
        f = np.column_stack([figures["fore_aft_bw"], figures["vgrf_bw"], np.zeros_like(pct)])
        plot_grf(pct, {"sole_r": f}, cycle=True, path=folder / "grf.png", title="Ground reaction (BW)")
        summary = {k: v for k, v in figures.items() if not isinstance(v, np.ndarray) and k not in
                   ("angles_deg", "moment_curves", "reference_deg")}
        summary["solver"] = sol.stats
        summary["kind"] = sol.kind
        (folder / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
        paths += [folder / n for n in ("angles.png", "moments.png", "grf.png", "summary.json")]
    write_html(traj, folder / "replay.html")
    paths.append(folder / "replay.html")
    return paths
