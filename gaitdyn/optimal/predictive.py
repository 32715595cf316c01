"""Predictive gait: minimum effort at a given speed, from a generic guess, no normative data.

The cost is ``mean_t sum_j (tau_j / (m g * 1 m))^2`` (squared joint torques) plus a torque-rate
regulariser ``mean_t sum_j (tau_j' / (m g * 1 m / 0.1 s))^2`` and the contact-force-rate
regulariser of :meth:`Collocation.force_rate` and the no-slip penalty of
:meth:`Collocation.slipping`, under the same collocation, symmetry, contact and
joint-limit constraints as the tracking problem. The initial guess is generic: sinusoidal hip
angles of +-0.3 rad, a swing knee flexing to 0.6 rad, the ankle at 0, the HAT upright, the pelvis
at the height that puts the lowest contact point on the ground and advancing so that the stance
heel does not slide (which sets the guess's duration); the duration is free in 0.3-0.8 s.

The gait is solved on 40 nodes from that guess, then on 80 from that solution (as the tracking
gait is refined: :func:`~gaitdyn.optimal.tracking.solve_from`). At 1.3 m/s an ABA forward
simulation driven by the 40-node torques leaves the solution by 5.1° within 0.2 s, by 0.5° on
80 nodes (80 iterations, 6 s more) and 0.16° on 120 (500 iterations, 63 s); refined to 160
nodes, IPOPT reports the problem locally infeasible.

Examples
--------
>>> from gaitdyn.anthropometry import segment_parameters
>>> sol = solve_predictive(segment_parameters(1.80, 72.6, "male"), 1.3)  # doctest: +SKIP
>>> sol.stride_length > 1.0                                                # doctest: +SKIP
True
"""

from __future__ import annotations

import numpy as np

from gaitdyn.optimal.collocation import Collocation, HalfStride
from gaitdyn.optimal.solution import WalkingSolution
from gaitdyn.optimal.tracking import make_solution, pelvis_height, solve_from


def generic_guess(problem: HalfStride, speed: float):
    """A generic walking-like guess ``(s, sd, sdd, duration)`` on the nodes (see the module docstring).

    The right leg is the stance leg: the pelvis advances so that its heel does not slide, which
    sets the guess's duration (the half-stride advance divided by ``speed``).
    """
    n, tree = problem.n_nodes, problem.tree
    phase = np.linspace(0.0, 1.0, n)  # of the half stride
    s = np.zeros((n, problem.ns))
    for side, shift in (("r", 0.0), ("l", np.pi)):
        ph = np.pi * phase + shift
        s[:, tree.segment_index(f"hip_{side}")] = 0.3 * np.cos(ph)
        # knee extension (negative in flexion): -0.3 (1 - cos) peaks at -0.6 rad late in the stride
        s[:, tree.segment_index(f"knee_{side}")] = -0.3 * (1 - np.cos(ph + 0.4 * np.pi))
    _, _, _, points = problem.evaluate(s, np.zeros_like(s), np.zeros_like(s))
    heel = points[:, 0]  # heel_r, x relative to the pelvis
    s[:, 0] = heel[0] - heel
    duration = float(s[-1, 0] / speed)
    s[:, 1] = pelvis_height(problem, s)
    t = phase * duration
    sd = np.gradient(s, t, axis=0)
    sdd = np.gradient(sd, t, axis=0)
    return s, sd, sdd, duration


def solve_predictive(params, speed: float, *, n_nodes: int = 80, coarse: int | None = 40, torque_rate: float = 1.0,
                     smoothness: float = 1.0, problem: HalfStride | None = None,
                     verbose: bool = False) -> WalkingSolution:
    """Solve the minimum-effort gait of a ``body7`` subject at ``speed`` m/s (see the module docstring).

    Parameters
    ----------
    params : SubjectParameters
    speed : float
        m/s.
    n_nodes : int
        Collocation nodes of the half stride.
    coarse : int, optional
        Mesh refinement: first solved on ``coarse`` nodes from the generic guess, then on
        ``n_nodes`` from that solution. ``None``, or not fewer than ``n_nodes``: one solve from the
        generic guess.
    torque_rate, smoothness : float
        Weights of the torque-rate and contact-force-rate regularisers.
    problem : HalfStride, optional
        A prebuilt problem of the same model for the final mesh (reuses its node function).
    verbose : bool
        Print IPOPT's iterations.

    Returns
    -------
    WalkingSolution
        Its ``stats``: IPOPT's on the final mesh, and under ``"coarse"`` those of the first one.
    """
    from gaitdyn.models import body7, load

    urdf = body7(params)
    if problem is None:
        problem = HalfStride(load(urdf).model, n_nodes=n_nodes)
    col = Collocation(problem, speed, (0.3, 0.8))
    bw = problem.weight
    effort = col.time_mean((col.tau / bw) ** 2)
    objective = effort + torque_rate * col.torque_rate() + smoothness * col.force_rate() + col.slipping()
    first, guess = None, None
    if coarse is not None and coarse < problem.n_nodes:
        first = solve_predictive(params, speed, n_nodes=coarse, coarse=None, torque_rate=torque_rate,
                                 smoothness=smoothness, verbose=verbose)
    else:
        s, sd, sdd, duration = generic_guess(problem, speed)
        guess = (s, sd, sdd, float(np.clip(duration, 0.31, 0.79)))
    values, stats = solve_from(col, objective, guess, first, verbose=verbose)
    return make_solution("predictive", urdf, col, values, stats)
