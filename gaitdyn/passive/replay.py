"""Walk a gait for several steps and save it as a :class:`~gaitdyn.trajectory.Trajectory` for the replay.

The replay model is the walker with a planar floating base at the hip
(:func:`~gaitdyn.models.compass_floating`, :func:`~gaitdyn.models.kneed_floating`); the legs swap
roles at each heel strike (leg A is the stance leg on even steps) so that the stance foot stays
where it landed. The level (slope-aligned) solution is rotated by the slope into world
coordinates (X forward, Y up: walking downhill in +X), and the Trajectory records ``slope``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitdyn.errors import ModelError
from gaitdyn.passive.gait import PeriodicGait, simulate
from gaitdyn.trajectory import Trajectory

__all__ = ["walk", "swing_clearance", "SwingClearance"]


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

    Raises
    ------
    ModelError
        When the walker has no replay model (:attr:`HybridWalker.floating_model`).
    ConvergenceError
        When the walker falls.

    Examples
    --------
    >>> from gaitdyn.passive import find_gait, compass_walker
    >>> traj = walk(find_gait(compass_walker(), 0.05), 2)
    >>> traj.q.shape[1], round(traj.slope, 2)
    (5, 0.05)
    """
    w, gam = gait.walker, gait.slope
    if w.floating_model is None:
        raise ModelError(f"the {w.name} walker has no replay model (its floating_model is None)")
    steps = simulate(w, gait.state, gam, n_steps, dt=dt)
    R = _rot(gam)
    times, qs = [], []
    foot = np.zeros(2)  # stance foot, slope frame
    for k, step in enumerate(steps):
        for ph in step.phases:
            th_st, th_sw, knee = w.leg_angles(ph.x)
            hip = foot[None, :] + w.l * np.column_stack([-np.sin(th_st), np.cos(th_st)])
            hip_w = hip @ R.T
            a_st = k % 2 == 0
            th_a = (th_st if a_st else th_sw) - gam
            th_b = (th_sw if a_st else th_st) - gam
            q = [hip_w[:, 0], hip_w[:, 1], np.cos(th_a), np.sin(th_a), th_b - th_a]
            if w.has_knees:
                zero = np.zeros(len(ph.x))
                q += [zero, knee] if a_st else [knee, zero]
            times.append(ph.t)
            qs.append(np.column_stack(q))
        # the swing foot lands: the new stance foot
        th_st, th_sw, _ = w.leg_angles(step.phases[-1].x[-1])
        foot = foot + w.l * np.array([-np.sin(th_st[0]) + np.sin(th_sw[0]), np.cos(th_st[0]) - np.cos(th_sw[0])])
    t = np.concatenate(times)
    q = np.vstack(qs)
    keep = np.concatenate([[True], np.diff(t) > 1e-12])  # drop duplicated event samples
    return Trajectory(w.floating_model(), t[keep], q[keep], slope=float(gam))


@dataclass(frozen=True)
class SwingClearance:
    """Height of the swing foot above the slope during one step, m.

    Attributes
    ----------
    phases : dict
        ``{phase name: (t, height)}``, ``t`` from the start of the step (s), ``height`` in m.
    min_after_knee_strike : float
        The smallest height in the last phase (knee strike to heel strike for the kneed walker)
        before its final 10 %, where the foot comes down to land, m.
    positive_after_knee_strike : bool
        Whether the height stays above 0 up to heel strike.
    """

    phases: dict
    min_after_knee_strike: float
    positive_after_knee_strike: bool


def swing_clearance(gait: PeriodicGait, *, dt: float | None = None) -> SwingClearance:
    """Height of the swing foot above the slope during each phase of one step of the gait, m.

    Parameters
    ----------
    gait : PeriodicGait
    dt : float, keyword-only, optional
        Integration (and sample) step, s (:func:`~gaitdyn.passive.gait.simulate_step`).

    Returns
    -------
    SwingClearance

    Examples
    --------
    >>> from gaitdyn.passive import find_gait, compass_walker
    >>> c = swing_clearance(find_gait(compass_walker(), 0.05))
    >>> sorted(c.phases)  # one phase; the kneed walker's are ['three_link', 'two_link']
    ['swing']
    """
    w = gait.walker
    step = simulate(w, gait.state, gait.slope, 1, dt=dt)[0]
    phases = {}
    for ph, seg in zip(w.phases, step.phases, strict=True):
        j = ph.point_names.index("swing_foot")
        phases[seg.name] = (seg.t, np.array([float(ph.points(x)[1, j]) for x in seg.x]))
    t, h = phases[step.phases[-1].name]
    approach = t < t[-1] - 0.1 * (t[-1] - t[0])  # leave out the final 10 %: the foot coming down to land
    return SwingClearance(phases, float(np.min(h[approach])), bool(np.all(h[:-1] > 0)))
