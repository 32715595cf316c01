"""Predictive gait: minimum effort at a given speed, from a generic guess, no normative data.

The cost is ``mean_t sum_j (tau_j / (m g * 1 m))^2`` (squared joint torques) plus a torque-rate
regulariser ``mean_t sum_j (tau_j' / (m g * 1 m / 0.1 s))^2`` and the contact-force-rate
regulariser of :meth:`Collocation.force_rate` and the no-slip penalty of
:meth:`Collocation.slipping`, under the same collocation, symmetry, contact and
joint-limit constraints as the tracking problem. The initial guess is generic: sinusoidal hip
angles of +-0.3 rad, knee flexion ``0.3 (1 - cos)`` peaking at 0.6 rad at 60 % of the half stride
(on the leg that starts the half stride in stance: the guess's timing is not a human one), the
ankle at 0, the HAT upright, the pelvis at the height that puts the lowest contact point on the
ground and advancing so that the stance heel does not slide (which sets the guess's duration); the
duration is free in 0.3-0.8 s.

The guess is solved at :data:`START_SPEED` (1.3 m/s) on 40 nodes; another speed is reached by
continuation, in steps of at most :data:`SPEED_STEP` (0.1 m/s) on the 40 nodes, each solve
started from the one before; the last is refined to 80 nodes (as the tracking gait is:
:func:`~gaitdyn.optimal.solving.solve_from`). Every solve after the first is warm-started, its
barrier parameter kept small (:meth:`~gaitdyn.optimal.collocation.Collocation.solve`). Measured
for the 1.80 m, 72.6 kg male: solved from the guess directly, 1.0 m/s stops locally infeasible
after 754 iterations and 1.6 m/s at the iteration limit; by continuation each step takes 22-40
iterations and the refinement to 80 nodes 30-79 (the refinement failed at 1.0 m/s while IPOPT's
adaptive rule could raise the barrier parameter, to 0.16 in its first iterations); 25 s in all
at either speed. Strides 1.33, 1.42, 1.48 m at 1.0, 1.3, 1.6 m/s, stance 72, 68, 65 % of the
cycle.

At 1.3 m/s an ABA forward simulation driven by the 40-node torques leaves the solution by 5.1°
within 0.2 s, by 0.5° on 80 nodes and (with the adaptive barrier in the refinement, stop 26) by
0.16° on 120 (500 iterations, 63 s); refined to 160 nodes that way, IPOPT reported the problem
locally infeasible.

Examples
--------
>>> from gaitdyn.anthropometry import segment_parameters
>>> sol = solve_predictive(segment_parameters(1.80, 72.6, "male"), 1.3)  # doctest: +SKIP
>>> sol.stride_length > 1.0                                                # doctest: +SKIP
True
"""

from __future__ import annotations

import numpy as np

from gaitdyn.errors import ConvergenceError
from gaitdyn.optimal.collocation import Collocation, HalfStride
from gaitdyn.optimal.solution import WalkingSolution
from gaitdyn.optimal.solving import make_solution, pelvis_height, solve_from

#: Speed (m/s) at which the generic guess is solved; every other speed is reached from that solution.
START_SPEED = 1.3
#: Largest speed change (m/s) of one continuation step.
SPEED_STEP = 0.1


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
        # knee extension (negative in flexion): -0.3 (1 - cos) peaks at -0.6 rad at 60 % of the half stride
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


def continuation_speeds(speed: float, start: float = START_SPEED, step: float = SPEED_STEP) -> list[float]:
    """The speeds (m/s) at which the coarse mesh is solved on the way from ``start`` to ``speed``.

    ``start`` first, then equal steps of at most ``step`` ending at ``speed``.

    Examples
    --------
    >>> [round(v, 3) for v in continuation_speeds(1.0)]
    [1.3, 1.2, 1.1, 1.0]
    >>> continuation_speeds(1.3), [round(v, 3) for v in continuation_speeds(1.35)]
    ([1.3], [1.3, 1.35])
    """
    n = int(np.ceil(abs(speed - start) / step - 1e-9))
    return [start, *np.linspace(start, speed, n + 1)[1:].tolist()]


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
        Mesh refinement: the generic guess and the speed continuation are solved on ``coarse``
        nodes, the last of them then refined to ``n_nodes``. ``None``, or not fewer than
        ``n_nodes``: all on ``n_nodes``.
    torque_rate, smoothness : float
        Weights of the torque-rate and contact-force-rate regularisers.
    problem : HalfStride, optional
        A prebuilt problem of the same model for the final mesh (reuses its node function).
    verbose : bool
        Print a line naming each solve (speed, nodes, what it starts from) and IPOPT's iterations.

    Returns
    -------
    WalkingSolution
        Its ``stats``: IPOPT's of the last solve, each holding the one before it under ``"coarse"``
        (its ``n_nodes`` and ``speed`` say which it was).
    """
    from gaitdyn.models import body7, load

    urdf = body7(params)
    final = problem if problem is not None else HalfStride(load(urdf).model, n_nodes=n_nodes)
    first = final if coarse is None or coarse >= final.n_nodes else HalfStride(final.model, n_nodes=coarse)

    def solve(half: HalfStride, v: float, previous: WalkingSolution | None) -> WalkingSolution:
        col = Collocation(half, v, (0.3, 0.8))
        objective = (col.time_mean((col.tau / half.weight) ** 2) + torque_rate * col.torque_rate()
                     + smoothness * col.force_rate() + col.slipping())
        guess = None
        if previous is None:
            s, sd, sdd, duration = generic_guess(half, v)
            guess = (s, sd, sdd, float(np.clip(duration, 0.31, 0.79)))
        start = ("the generic guess" if previous is None
                 else f"the {previous.speed:g} m/s gait on {previous.problem.n_nodes} nodes")
        where = f"predictive gait at {v:g} m/s on {half.n_nodes} nodes, from {start}"
        if verbose:
            print(where, flush=True)
        try:
            values, stats = solve_from(col, objective, guess, previous, verbose=verbose, warm=True)
        except ConvergenceError as exc:
            raise ConvergenceError(f"{where}: {exc}") from exc
        return make_solution("predictive", urdf, col, values, stats)

    sol = None
    for v in continuation_speeds(speed):
        sol = solve(first, v, sol)
    return sol if first is final else solve(final, speed, sol)
