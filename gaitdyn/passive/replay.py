"""Walk a gait for several steps and save it as a :class:`~gaitdyn.trajectory.Trajectory` for the replay.

The replay model is the walker with a planar floating base at the hip
(:func:`~gaitdyn.models.compass_floating`, :func:`~gaitdyn.models.kneed_floating`); the legs swap
roles at each heel strike (leg A is the stance leg on even steps) so that the stance foot stays
where it landed. The level (slope-aligned) solution is rotated by the slope into world
coordinates (X forward, Y up: walking downhill in +X), and the Trajectory records ``slope``.
"""

from __future__ import annotations

import numpy as np

from gaitdyn.models.walkers import compass_floating, kneed_floating
from gaitdyn.passive.gait import PeriodicGait, simulate
from gaitdyn.trajectory import Trajectory

__all__ = ["walk", "swing_clearance"]


def _rot(gamma):
    c, s = np.cos(gamma), np.sin(gamma)
    return np.array([[c, s], [-s, c]])  # slope frame -> world (the slope descends in +X)


def walk(gait: PeriodicGait, n_steps: int, *, dt: float | None = None) -> Trajectory:
    """Simulate ``n_steps`` steps from the gait's fixed point; return the replay trajectory.

    Parameters
    ----------
    gait : PeriodicGait
    n_steps : int
        Number of steps.
    dt : float, keyword-only, optional
        Integration (and sample) step, s.

    Returns
    -------
    Trajectory
        ``q`` of the floating model: ``[x_hip, y_hip, cos, sin, hip_b, (knee_a, knee_b)]`` (m, rad),
        leg A's absolute angle from the vertical; ``slope`` in rad.

    Examples
    --------
    >>> from gaitdyn.passive import find_gait, compass_walker
    >>> traj = walk(find_gait(compass_walker(), 0.05), 2)
    >>> traj.q.shape[1], round(traj.slope, 2)
    (5, 0.05)
    """
    w, gam = gait.walker, gait.slope
    steps = simulate(w, gait.state, gam, n_steps, dt=dt)
    R = _rot(gam)
    kneed = w.name == "kneed"
    if kneed:
        p = w.params
        urdf = kneed_floating(p.m_h, p.m_t, p.m_s, p.a1, p.b1, p.a2, p.b2)
    elif w.name == "compass":
        p = w.params
        urdf = compass_floating(p.m, p.m_H, p.a, p.b)
    else:  # the simplest walker: massless legs of length 1, drawn with the compass geometry
        urdf = compass_floating(1e-3, 1.0, 0.5, 0.5)
    times, qs = [], []
    foot = np.zeros(2)  # stance foot, slope frame
    for k, step in enumerate(steps):
        for ph in step["phases"]:
            x = ph["x"]
            nq = x.shape[1] // 2
            if w.name == "simplest":
                th_st, th_sw, knee = x[:, 0], x[:, 0] - x[:, 1], np.zeros(len(x))
            else:
                th_st, th_sw = x[:, 0], x[:, 0] + x[:, 1]
                knee = x[:, 2] if nq == 3 else np.zeros(len(x))
            hip = foot[None, :] + w.l * np.column_stack([-np.sin(th_st), np.cos(th_st)])
            hip_w = hip @ R.T
            a_st = k % 2 == 0
            th_a = (th_st if a_st else th_sw) - gam
            th_b = (th_sw if a_st else th_st) - gam
            q = [hip_w[:, 0], hip_w[:, 1], np.cos(th_a), np.sin(th_a), th_b - th_a]
            if kneed:
                zero = np.zeros(len(x))
                q += [zero, knee] if a_st else [knee, zero]
            times.append(ph["t"])
            qs.append(np.column_stack(q))
        # the swing foot lands: the new stance foot
        xe = step["phases"][-1]["x"][-1]
        th_st = xe[0]
        th_sw = xe[0] - xe[1] if w.name == "simplest" else xe[0] + xe[1]
        foot = foot + w.l * np.array([-np.sin(th_st) + np.sin(th_sw), np.cos(th_st) - np.cos(th_sw)])
    t = np.concatenate(times)
    q = np.vstack(qs)
    keep = np.concatenate([[True], np.diff(t) > 1e-12])  # drop duplicated event samples
    return Trajectory(urdf, t[keep], q[keep], slope=float(gam))


def swing_clearance(gait: PeriodicGait, *, dt: float | None = None) -> dict:
    """Height of the swing foot above the slope during each phase of one step of the gait, m.

    Returns
    -------
    dict
        ``{phase name: (t, height)}`` with ``t`` from the start of the step, s, plus
        ``"min_after_knee_strike"``: the smallest height in the last phase (knee strike to heel
        strike for the kneed walker) before the final 10 % of it, where the foot comes down to
        land; ``"positive_after_knee_strike"``: whether the height stays above 0 up to heel strike.

    Examples
    --------
    >>> from gaitdyn.passive import find_gait, compass_walker
    >>> c = swing_clearance(find_gait(compass_walker(), 0.05))
    >>> sorted(c)
    ['min_after_knee_strike', 'positive_after_knee_strike', 'swing']
    """
    w = gait.walker
    step = simulate(w, gait.state, gait.slope, 1, dt=dt)[0]
    out = {}
    for ph, seg in zip(w.phases, step["phases"], strict=True):
        j = ph.point_names.index("swing_foot")
        h = np.array([float(ph.points(x)[1, j]) for x in seg["x"]])
        out[seg["name"]] = (seg["t"], h)
    t, h = out[step["phases"][-1]["name"]]
    approach = t < t[-1] - 0.1 * (t[-1] - t[0])  # leave out the final 10 %: the foot coming down to land
    out["min_after_knee_strike"] = float(np.min(h[approach]))
    out["positive_after_knee_strike"] = bool(np.all(h[:-1] > 0))
    return out
