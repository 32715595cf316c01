"""Predictive gait: minimum effort at a given speed, from a generic guess, no normative data.

The cost is ``mean_t sum_j (tau_j / (m g * 1 m))^2`` (squared joint torques) plus a torque-rate
regulariser ``mean_t sum_j (tau_j' / (m g * 1 m / 0.1 s))^2`` and the contact-force-rate
regulariser of :meth:`Collocation.force_rate`, under the same collocation, symmetry, contact and
joint-limit constraints as the tracking problem. The initial guess is generic: sinusoidal hip
angles of +-0.3 rad, a swing knee flexing to 0.6 rad, the ankle at 0, the HAT upright, the pelvis
at the height that puts the lowest contact point on the ground, and a half stride of
``0.55 s`` at every speed; the duration is free in 0.3-0.8 s.

Examples
--------
>>> from gaitdyn.anthropometry import segment_parameters
>>> sol = solve_predictive(segment_parameters(1.80, 72.6, "male"), 1.3)  # doctest: +SKIP
>>> sol.stride_length > 1.0                                                # doctest: +SKIP
True
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from gaitdyn.optimal.collocation import Collocation, HalfStride
from gaitdyn.optimal.solution import WalkingSolution
from gaitdyn.optimal.tracking import make_solution, pelvis_height

#: Half-stride duration of the generic guess, s.
GUESS_DURATION = 0.55


def generic_guess(problem: HalfStride, speed: float, duration: float = GUESS_DURATION):
    """A generic walking-like guess ``(s, sd, sdd)`` on the nodes (see the module docstring)."""
    n, tree = problem.n_nodes, problem.tree
    t = np.linspace(0.0, duration, n)
    w = np.pi / duration  # one stride is 2 * duration
    s, sd, sdd = (np.zeros((n, problem.ns)) for _ in range(3))
    for side, shift in (("r", 0.0), ("l", np.pi)):
        ph = w * t + shift
        hip, knee = tree.segment_index(f"hip_{side}"), tree.segment_index(f"knee_{side}")
        s[:, hip], sd[:, hip], sdd[:, hip] = 0.3 * np.cos(ph), -0.3 * w * np.sin(ph), -0.3 * w**2 * np.cos(ph)
        # knee extension (negative in flexion): -0.3 (1 - cos) peaks at -0.6 rad late in the stride
        k = ph + 0.4 * np.pi
        s[:, knee] = -0.3 * (1 - np.cos(k))
        sd[:, knee] = -0.3 * w * np.sin(k)
        sdd[:, knee] = -0.3 * w**2 * np.cos(k)
    s[:, 0], sd[:, 0] = speed * t, speed
    s[:, 1] = pelvis_height(problem, s)
    sd[:, 1] = np.gradient(s[:, 1], t)
    sdd[:, 1] = np.gradient(sd[:, 1], t)
    return s, sd, sdd


def solve_predictive(params, speed: float, *, n_nodes: int = 40, torque_rate: float = 1.0, smoothness: float = 1.0,
                     problem: HalfStride | None = None, verbose: bool = False) -> WalkingSolution:
    """Solve the minimum-effort gait of a ``body7`` subject at ``speed`` m/s (see the module docstring).

    Parameters
    ----------
    params : SubjectParameters
    speed : float
        m/s.
    n_nodes : int
        Collocation nodes of the half stride.
    torque_rate, smoothness : float
        Weights of the torque-rate and contact-force-rate regularisers.
    problem : HalfStride, optional
        A prebuilt problem of the same model (reuses its node function).
    verbose : bool
        Print IPOPT's iterations.
    """
    from gaitdyn.models import body7, load

    urdf = body7(params)
    if problem is None:
        problem = HalfStride(load(urdf).model, n_nodes=n_nodes)
    col = Collocation(problem, speed, (0.3, 0.8))
    bw = problem.weight
    effort = col.time_mean((col.tau / bw) ** 2)
    rate = (col.tau[:, 1:] - col.tau[:, :-1]) / col.h / (bw / 0.1)
    objective = effort + torque_rate * ca.sum1(ca.sum2(rate**2)) / (problem.n_nodes - 1) \
        + smoothness * col.force_rate()
    col.set_guess(*generic_guess(problem, speed), GUESS_DURATION)
    values, stats = col.solve(objective, verbose=verbose)
    return make_solution("predictive", urdf, col, values, stats)
