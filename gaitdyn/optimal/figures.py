"""Biomechanical figures of a solved gait: angles against a reference, GRF shape, stance, moments.

Everything is measured on the right leg over one stride from its heel strike (the start of its
longest interval with a vertical force above ``threshold``), on the solution resampled at ``rate`` Hz.
Clinical signs: hip and knee flexion, ankle dorsiflexion positive (deg); moments per body mass
(N m/kg) with knee extensor ``+tau_knee``, hip extensor ``-tau_hip``, ankle plantarflexor
``-tau_ankle``; forces in body weights.

Examples
--------
>>> figs = gait_figures(solution, reference)   # doctest: +SKIP
>>> figs["stance_percent"]                     # doctest: +SKIP
61.2
"""

from __future__ import annotations

import numpy as np

from gaitdyn.conventions import CONTACT_N
from gaitdyn.errors import ModelError
from gaitdyn.optimal.solution import WalkingSolution


def _stride_from_strike(sol: WalkingSolution, rate: float, threshold: float):
    smp = sol.resample(2, rate)
    loads = smp.foot_loads()
    fy = loads.force["r"][:, 1]
    n_stride = int(round(sol.stride_time * rate))
    loaded = np.concatenate([[False], fy >= threshold, [False]])
    starts = np.flatnonzero(loaded[1:-1] & ~loaded[:-2])
    ends = np.flatnonzero(loaded[1:-1] & ~loaded[2:]) + 1
    if starts.size == 0:
        raise ModelError("the right foot never loads: no heel strike")
    i0 = int(starts[np.argmax(ends - starts)])  # heel strike: the start of the longest contact
    if i0 + n_stride > len(fy):
        i0 -= n_stride
    return smp, loads, slice(i0, i0 + n_stride)


def _zero_crossings(force: np.ndarray, floor: float) -> int:
    """Sign changes of ``force`` counted between excursions beyond ``±floor`` (a hysteresis band).

    A force that comes back within the band and leaves it on the same side has not crossed zero,
    nor does a blip that never leaves the band count as a phase.
    """
    signs = np.sign(force[np.abs(force) >= floor])
    return int(np.count_nonzero(signs[1:] != signs[:-1]))


def gait_figures(sol: WalkingSolution, reference=None, *, rate: float = 500.0, threshold: float = CONTACT_N,
                 floor: float = 0.01) -> dict:
    """The figures of issue 14's acceptance for one solution (see the module docstring).

    Parameters
    ----------
    sol : WalkingSolution
    reference : GaitReference, optional
        When given, RMS (deg) and Pearson r of each joint angle against it, time-normalised.
    rate : float
        Resampling rate, Hz.
    threshold : float
        Vertical force (N) that marks contact.
    floor : float
        Fore-aft force (BW) that a braking or propulsive phase must exceed to count: sign changes of
        the fore-aft force are counted where the foot carries at least 5 % of body weight, between
        excursions beyond ``±floor`` (1 % BW: about a force plate's resolution; a 2 N blip at the
        heel's touchdown is not a propulsive phase).

    Returns
    -------
    dict
        ``stance_percent``, ``vgrf_peaks_bw`` (first, second: each half of stance's largest
        value, NaN where it lies at the boundary between the halves, a shoulder of a single-peaked
        curve rather than a peak), ``vgrf_valley_bw`` (the lowest value between them; NaN without two peaks),
        ``fore_aft_zero_crossings``, ``braking_bw``, ``propulsion_bw``, ``moment_peaks`` (knee
        extensor, hip extensor, ankle plantarflexor, N m/kg), ``swing_knee_flexion_deg``,
        ``within_limits``, ``max_penetration_m``, ``stride_length_m``, ``stride_time_s``, the
        curves ``percent``, ``angles_deg``, ``vgrf_bw``, ``fore_aft_bw`` and ``moment_curves``
        (N m/kg), and with a reference ``rms_deg``, ``r`` and its curves ``reference_deg``.
    """
    smp, loads, win = _stride_from_strike(sol, rate, threshold)
    bw = sol.problem.weight
    fy = loads.force["r"][win, 1] / bw
    fx = loads.force["r"][win, 0] / bw
    n = fy.size
    pct = np.arange(n) / n * 100.0
    stance = fy >= threshold / bw
    off = np.flatnonzero(~stance)
    end = off[0] if off.size else n
    st_fy, st_fx = fy[:end], fx[:end]
    half = end // 2
    p1, p2 = float(st_fy[:half].max()), float(st_fy[half:].max())
    i1, i2 = int(np.argmax(st_fy[:half])), half + int(np.argmax(st_fy[half:]))
    valley = float(st_fy[i1:i2 + 1].min()) if i2 > i1 else p1
    # a half whose largest value lies where the halves meet holds a shoulder of the other half's peak
    if i1 == half - 1 or i2 == half:
        p1, p2, valley = (np.nan if i1 == half - 1 else p1), (np.nan if i2 == half else p2), np.nan
    crossings = _zero_crossings(st_fx[st_fy >= 0.05], floor)
    tree = sol.problem.tree
    col = {j: tree.segment_index(f"{j}_r") for j in ("hip", "knee", "ankle")}
    s = smp.s[win]
    angles = {"hip": np.rad2deg(s[:, col["hip"]]), "knee": np.rad2deg(-s[:, col["knee"]]),
              "ankle": np.rad2deg(s[:, col["ankle"]])}
    tau = smp.tau[win] / sol.mass
    jt = {j: tree.joint_names.index(f"{j}_r") for j in ("hip", "knee", "ankle")}
    moments = {"knee_extensor": float(tau[:end, jt["knee"]].max()), "hip_extensor": float((-tau[:, jt["hip"]]).max()),
               "ankle_plantarflexor": float((-tau[:, jt["ankle"]]).max())}
    nodes = sol.nodes.s[:, 3:]
    within = bool(np.all(nodes >= sol.problem.lower - 1e-6) and np.all(nodes <= sol.problem.upper + 1e-6))
    out = {
        "stance_percent": 100.0 * end / n, "vgrf_peaks_bw": (p1, p2), "vgrf_valley_bw": valley,
        "fore_aft_zero_crossings": crossings, "braking_bw": float(-st_fx.min()), "propulsion_bw": float(st_fx.max()),
        "moment_peaks": moments, "swing_knee_flexion_deg": float(angles["knee"][end:].max()) if end < n else 0.0,
        "within_limits": within, "max_penetration_m": float(max(0.0, -smp.points[..., 1].min())),
        "stride_length_m": sol.stride_length, "stride_time_s": sol.stride_time, "percent": pct,
        "angles_deg": angles, "vgrf_bw": fy, "fore_aft_bw": fx,
        "moment_curves": {"hip_extension": -tau[:, jt["hip"]], "knee_extension": tau[:, jt["knee"]],
                          "ankle_plantarflexion": -tau[:, jt["ankle"]]},
    }
    if reference is not None:
        ref = reference.at(pct / 100.0)
        rms, r, curves = {}, {}, {}
        for j in angles:
            want = np.rad2deg(ref[j]) * (-1.0 if j == "knee" else 1.0)
            curves[j] = want
            rms[j] = float(np.sqrt(np.mean((angles[j] - want) ** 2)))
            r[j] = float(np.corrcoef(angles[j], want)[0, 1])
        out["rms_deg"], out["r"], out["reference_deg"] = rms, r, curves
    return out
