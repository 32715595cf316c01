"""Plots of a solved gait (:mod:`gaitdyn.optimal`): one stride from the right heel strike."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitdyn.viz.plots import plot_grf, plot_joint_angles, plot_joint_moments


def plot_solution(sol, figures: dict, folder) -> list[Path]:
    """Write ``angles.png``, ``moments.png`` and ``grf.png`` of a solution into ``folder``.

    Parameters
    ----------
    sol : gaitdyn.optimal.solution.WalkingSolution
        The solved gait (its ``kind`` goes into the titles).
    figures : dict
        :func:`gaitdyn.optimal.figures.gait_figures` of ``sol``: clinical angles (deg), moments
        (N m/kg) and ground reaction (body weights) over one stride, 0-100 %.
    folder : path
        An existing folder.

    Returns
    -------
    list of Path
    """
    folder = Path(folder)
    pct = figures["percent"]
    label = {"hip": "hip flexion", "knee": "knee flexion", "ankle": "ankle dorsiflexion"}
    angles = {label[j]: {"Right": a[None]} for j, a in figures["angles_deg"].items()}
    normative = {label[j]: (pct, c, np.zeros_like(c)) for j, c in figures.get("reference_deg", {}).items()}
    tracked = "; dashed: tracked reference" if normative else ""
    plot_joint_angles(angles, path=folder / "angles.png", normative=normative or None,
                      title=f"Joint angles ({sol.kind} gait{tracked})")
    moments = {k.replace("_", " "): {"Right": v[None]} for k, v in figures["moment_curves"].items()}
    plot_joint_moments(moments, path=folder / "moments.png", title=f"Joint moments ({sol.kind} gait)")
    bw = sol.problem.weight  # the figures are in body weights, plot_grf takes N
    f = bw * np.column_stack([figures["fore_aft_bw"], figures["vgrf_bw"], np.zeros_like(pct)])
    plot_grf(pct, {"Right": f}, body_weight=bw, cycle=True, path=folder / "grf.png",
             title=f"Ground reaction ({sol.kind} gait)")
    return [folder / n for n in ("angles.png", "moments.png", "grf.png")]
