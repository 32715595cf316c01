"""The seed's figures (Fig. 7, 9, 12, 13) from gaitdyn's outputs on a real trial.

:func:`seed_figure_data` computes every curve (one gait cycle of the trial, the first whose stance
lies on a force plate); :func:`write_seed_figures` draws them as PNGs:

- ``fig07_ankle_relative.png``: the model's relative ankle angle (body7 ``q_ankle``, foot against
  the perpendicular to the shank, dorsiflexion +, deg) over the cycle (0-100 %);
- ``fig09_thighs.png``: right and left thigh absolute angles (from the downward vertical,
  counter-clockwise seen from the right, i.e. thigh forward +, deg) against time: recorded, and
  the pinned 5-DOF model driven by its inverse-dynamics torques with the PD feedback;
- ``fig12_reactions.png``: inter-segment reaction forces of the cycle side (proximal segment on
  distal, ISB world axes: x forward, y up; N) at hip, knee and ankle, over the cycle;
- ``fig13_ankle_moment.png``: the model's ankle plantarflexion moment (net internal, N m/kg)
  against the reference, with the normalised error.

Reference and error (Fig. 13)
    The reference is the CGM2.4 model's own ankle moment stored in the C3D (``<S>AnkleMoment``,
    component X, the flexion axis; N mm/kg -> N m/kg; positive = plantarflexor, the same sign as
    gaitdyn's ``ankle_s_plantarflexion_moment``). The error is
    ``RMS(model - reference) / (max(reference) - min(reference))`` over the cycle, the seed's
    "error around 0.05" read as a fraction of the reference's range.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitdyn.active.recorded import recorded_cycle
from gaitdyn.active.simulate import simulate_body5
from gaitdyn.mocap.events import normalise_cycle

FIGURES = ("fig07_ankle_relative", "fig09_thighs", "fig12_reactions", "fig13_ankle_moment")


def normalised_error(model, reference) -> float:
    """RMS of ``model - reference`` over the reference's peak-to-peak range (dimensionless).

    Examples
    --------
    >>> round(normalised_error([0.0, 1.0, 2.0], [0.0, 1.0, 1.0]), 4)  # sqrt(1/3) / 1
    0.5774
    """
    m, r = np.asarray(model, float), np.asarray(reference, float)
    ok = np.isfinite(m) & np.isfinite(r)
    return float(np.sqrt(np.mean((m[ok] - r[ok]) ** 2)) / np.ptp(r[ok]))


def reference_ankle_moment(trial, side: str) -> np.ndarray | None:
    """CGM's sagittal ankle moment (N m/kg, plantarflexor +) stored in a C3D's model outputs, or None.

    Examples
    --------
    >>> from gaitdyn.mocap.trial import Trial
    >>> t = Trial({}, 100.0, np.zeros(1), model_outputs={"RAnkleMoment": np.array([[1200.0, 0, 0]])})
    >>> reference_ankle_moment(t, "Right")
    array([1.2])
    """
    s = side[0].upper()
    for label in (f"{s}AnkleMoment", f"{s}AnkleMoment_CGM_2.4"):
        if label in trial.model_outputs:
            return np.asarray(trial.model_outputs[label], float)[:, 0] / 1000.0
    return None


def seed_figure_data(path, *, feedback=(5.0, 1.0), n: int = 101, **pipeline) -> dict:
    """Every curve of the four figures, from a C3D trial (see the module docstring).

    Parameters
    ----------
    path : path-like
        C3D file.
    feedback : (float, float)
        PD term of the body5 simulation (Hz, damping ratio; :mod:`gaitdyn.active.simulate`).
    n : int
        Points per normalised cycle.
    **pipeline
        Options of :func:`gaitdyn.moments.pipeline.compute_moments`.

    Returns
    -------
    dict
        ``side``, ``cycle`` (t0, t1), ``percent``; ``fig07`` {``ankle_deg``}; ``fig09``
        {``time``, ``thigh_r_deg``, ``thigh_l_deg``, ``sim_thigh_r_deg``, ``sim_thigh_l_deg``,
        ``r``: correlation of the recorded thighs}; ``fig12`` {``<joint>_Fx_N``, ``<joint>_Fy_N``};
        ``fig13`` {``model_Nm_per_kg``, ``reference_Nm_per_kg`` (or None), ``error``}.

    Examples
    --------
    >>> d = seed_figure_data("walk.c3d")  # doctest: +SKIP
    >>> d["fig09"]["r"] < -0.8  # doctest: +SKIP
    True
    """
    from gaitdyn.conventions import Side
    from gaitdyn.mocap.readers import read_trial

    gait = recorded_cycle(path, **pipeline)
    res, k = gait.moments, Side.parse(gait.side).code
    t0, t1 = gait.t_start, gait.t_end
    time = res.time
    _, model = res.models["body7"]
    state, inv = res.states["body7"], res.inverse["body7"]

    def cyc(x):
        return normalise_cycle(time, x, t0, t1, n=n)

    ankle = np.degrees(state.q[:, model.joints[model.getJointId(f"ankle_{k}")].idx_q])
    out = {"side": gait.side, "cycle": (t0, t1), "percent": np.linspace(0, 100, n), "fig07": {"ankle_deg": cyc(ankle)}}

    sim = simulate_body5(gait, feedback=feedback)
    cols = {nm: i for i, nm in enumerate(sim.names)}
    rec, simd = np.degrees(sim.recorded), np.degrees(sim.simulated)
    fig9 = {"time": sim.time, "thigh_r_deg": rec[:, cols["thigh_r"]], "thigh_l_deg": rec[:, cols["thigh_l"]],
            "sim_thigh_r_deg": simd[:, cols["thigh_r"]], "sim_thigh_l_deg": simd[:, cols["thigh_l"]],
            "rms_deg": sim.rms_deg()}
    fig9["r"] = float(np.corrcoef(fig9["thigh_r_deg"], fig9["thigh_l_deg"])[0, 1])
    out["fig09"] = fig9

    fig12 = {}
    for joint in ("hip", "knee", "ankle"):
        j = inv.reaction_joint_names.index(f"{joint}_{k}")
        for a, axis in enumerate("xy"):
            fig12[f"{joint}_F{axis}_N"] = cyc(inv.reaction_forces[:, j, a])
    out["fig12"] = fig12

    model_m = cyc(res.columns[f"ankle_{k}_plantarflexion_moment_Nm_per_kg"])
    ref_full = reference_ankle_moment(read_trial(path), gait.side)
    ref = None if ref_full is None else cyc(ref_full)
    out["fig13"] = {"model_Nm_per_kg": model_m, "reference_Nm_per_kg": ref,
                    "error": None if ref is None else normalised_error(model_m, ref)}
    return out


def write_seed_figures(data: dict, outdir) -> list[Path]:
    """Draw the four figures of :func:`seed_figure_data` as PNGs in ``outdir``; returns the paths.

    Examples
    --------
    >>> paths = write_seed_figures(seed_figure_data("walk.c3d"), "out")  # doctest: +SKIP
    >>> [p.name for p in paths][0]  # doctest: +SKIP
    'fig07_ankle_relative.png'
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    pct, side = data["percent"], data["side"]
    paths = []

    def save(fig, name):
        fig.tight_layout()
        p = outdir / f"{name}.png"
        fig.savefig(p, dpi=120)
        plt.close(fig)
        paths.append(p)

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(pct, data["fig07"]["ankle_deg"])
    ax.set(xlabel="gait cycle (%)", ylabel="ankle angle, relative (deg, dorsiflexion +)",
           title=f"Fig. 7: {side} ankle (body7 q_ankle)")
    save(fig, FIGURES[0])

    f9 = data["fig09"]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(f9["time"], f9["thigh_r_deg"], color="tab:blue", label="right (recorded)")
    ax.plot(f9["time"], f9["thigh_l_deg"], color="tab:orange", label="left (recorded)")
    ax.plot(f9["time"], f9["sim_thigh_r_deg"], "--", color="navy", label="right (5-DOF sim)")
    ax.plot(f9["time"], f9["sim_thigh_l_deg"], "--", color="saddlebrown", label="left (5-DOF sim)")
    ax.set(xlabel="time (s)", ylabel="thigh angle from vertical (deg, forward +)",
           title=f"Fig. 9: thighs (r = {f9['r']:.2f}; sim RMS {f9['rms_deg']:.2g} deg)")
    ax.legend(fontsize=8)
    save(fig, FIGURES[1])

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for a, axis in enumerate("xy"):
        for joint in ("hip", "knee", "ankle"):
            axes[a].plot(pct, data["fig12"][f"{joint}_F{axis}_N"], label=joint)
        axes[a].set(xlabel="gait cycle (%)", ylabel=f"F{axis} (N), proximal on distal",
                    title=f"Fig. 12: {side} reaction forces, {axis}")
        axes[a].legend(fontsize=8)
    save(fig, FIGURES[2])

    f13 = data["fig13"]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(pct, f13["model_Nm_per_kg"], label="gaitdyn body7")
    title = "Fig. 13: ankle moment"
    if f13["reference_Nm_per_kg"] is not None:
        ax.plot(pct, f13["reference_Nm_per_kg"], "--", label="CGM2.4 (reference)")
        title += f" (error {f13['error']:.3f} of range)"
    ax.set(xlabel="gait cycle (%)", ylabel="plantarflexion moment (N m/kg)", title=title)
    ax.legend(fontsize=8)
    save(fig, FIGURES[3])
    return paths
