"""Write a synthetic trial: the lab's C3D, the ground-truth CSV and the model's URDF, in one folder."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitdyn.datasets.lab import isb_to_lab
from gaitdyn.datasets.synthetic import SIDES, SyntheticTrial
from gaitdyn.io import output_dir
from gaitdyn.mocap.c3d_write import write_c3d

__all__ = ["write_trial"]


def write_c3d_file(trial: SyntheticTrial, path) -> None:
    """The trial's lab file (Z-up, mm, N and N·mm channels) through :func:`gaitdyn.mocap.c3d_write.write_c3d`."""
    units = {lab: "N" if lab[:2] in ("Fx", "Fy", "Fz") else "Nmm" for lab in trial.analogs}
    write_c3d(path, {lab: isb_to_lab(m) for lab, m in trial.markers.items()}, trial.rate,
              analogs=trial.analogs, analog_rate=trial.rate * trial.params["analog_ratio"], analog_units=units,
              plates=[dict(corners=p["corners"], origin=p["origin"], channels=list(p["channels"]))
                      for p in trial.plates],
              events=[(label, context, time) for label, context, time in trial.events],
              subject_mass=trial.params["mass"], subject_height=trial.params["height"])


def _truth_csv(trial: SyntheticTrial) -> str:
    cols = ["time_s", "root_x_m", "root_y_m", "root_theta_rad"]
    cols += [f"{nm}_rad" for nm in trial.joint_names]
    cols += [f"{nm}_tau_Nm" for nm in trial.joint_names]
    for s in SIDES:
        cols += [f"grf_{s}_x_N", f"grf_{s}_y_N", f"cop_{s}_x_m"]
    theta = np.arctan2(trial.q[:, 3], trial.q[:, 2])
    table = [trial.time, trial.q[:, 0], trial.q[:, 1], theta, *trial.joint_angles.T, *trial.tau.T]
    for s in SIDES:
        table += [trial.grf[s][:, 0], trial.grf[s][:, 1], trial.cop[s][:, 0]]
    arr = np.stack(table, -1)
    head = [
        "# gaitdyn synthetic walking trial: ground truth (ISB axes: X forward, Y up, Z right; SI)",
        "# joint angles: hip flexion +, knee extension + (clinical flexion = -knee), ankle "
        "dorsiflexion +",
        "# *_tau_Nm: Pinocchio tau, net moment of the proximal on the distal segment about +Z "
        "(CCW seen from the right): hip + flexor, knee + extensor, ankle + dorsiflexor",
        "# grf_*: ground reaction force ON the subject per foot (N); cop_*: centre of pressure "
        "x on the floor y = 0 (m), empty when unloaded",
        ",".join(cols),
    ]
    lines = [",".join("" if not np.isfinite(x) else f"{x:.9g}" for x in row) for row in arr]
    return "\n".join(head + lines) + "\n"


def write_trial(trial: SyntheticTrial, out_dir) -> dict:
    """Write the trial as ``synthetic_walk.c3d`` and ``truth.csv`` in a new or replaced folder.

    Parameters
    ----------
    trial : SyntheticTrial
    out_dir : str or Path
        Folder to create (or replace); its parent must exist. Written whole or not at all.

    Returns
    -------
    dict of str to Path
        ``{'c3d': ..., 'truth': ..., 'urdf': ...}``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from gaitdyn.datasets import generate_trial
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "walk"
    >>> paths = write_trial(generate_trial(n_cycles=1), out)
    >>> sorted(p.name for p in paths.values())
    ['body7.urdf', 'synthetic_walk.c3d', 'truth.csv']
    """

    out_dir = Path(out_dir)
    with output_dir(out_dir) as tmp:
        write_c3d_file(trial, tmp / "synthetic_walk.c3d")
        (tmp / "truth.csv").write_text(_truth_csv(trial))
        (tmp / "body7.urdf").write_text(trial.urdf)
    return {"c3d": out_dir / "synthetic_walk.c3d", "truth": out_dir / "truth.csv",
            "urdf": out_dir / "body7.urdf"}
