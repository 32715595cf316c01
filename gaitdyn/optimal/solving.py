"""What the tracking and the predictive problems share: the pelvis height of a guess, warm starts
from a solution on another mesh or at another speed, and the solution built from IPOPT's values.
"""

from __future__ import annotations

import numpy as np

from gaitdyn.optimal.collocation import Collocation, HalfStride
from gaitdyn.optimal.solution import WalkingSolution


def pelvis_height(problem: HalfStride, s: np.ndarray, clearance: float = -0.003) -> np.ndarray:
    """Pelvis heights that put the lowest contact point of each node at ``clearance`` (m)."""
    s0 = s.copy()
    s0[:, 1] = 0.0
    _, _, _, points = problem.evaluate(s0, np.zeros_like(s0), np.zeros_like(s0))
    lowest = points[:, 1::2].min(axis=1)
    return clearance - lowest


def refined_guess(problem: HalfStride, coarse: WalkingSolution):
    """A coarser mesh's solution on ``problem``'s nodes (a warm start): ``(s, sd, sdd, duration)``.

    Positions and rates from the solution's cubic Hermite interpolation, accelerations linear
    between its nodes (:meth:`WalkingSolution.resample`), over the same duration.
    """
    n = problem.n_nodes
    half = coarse.resample(1, (n - 1) / coarse.duration)
    return half.s[:n], half.sd[:n], half.sdd[:n], coarse.duration


def solve_from(col: Collocation, objective, guess, coarse: WalkingSolution | None, *, verbose: bool = False,
               warm: bool = False):
    """Solve ``col`` from ``guess``, or from another mesh's or speed's solution when one is given
    (:func:`refined_guess`).

    ``warm``: a solve from ``coarse`` keeps IPOPT's barrier parameter small
    (:meth:`Collocation.solve`). Returns IPOPT's ``(values, stats)``; a refined solve's stats hold
    the coarse one's under ``"coarse"``.
    """
    col.set_guess(*(guess if coarse is None else refined_guess(col.problem, coarse)))
    values, stats = col.solve(objective, verbose=verbose, warm=warm and coarse is not None)
    if coarse is not None:
        stats["coarse"] = {"n_nodes": coarse.problem.n_nodes, **coarse.stats}
    return values, stats


def make_solution(kind, urdf, col: Collocation, values, stats) -> WalkingSolution:
    """A :class:`WalkingSolution` from a solved :class:`Collocation`'s values and stats."""
    S, SD, SDD = (np.asarray(values[k]).T for k in ("S", "SD", "SDD"))
    return WalkingSolution.from_nodes(kind, urdf, col.problem, col.speed, S, SD, SDD, float(values["T"]), stats)


def solve_chain(stats: dict) -> list[dict]:
    """IPOPT's stats of every solve that led to a solution, first to last (:func:`solve_from` nests
    each solve's stats in the next one's under ``"coarse"``).

    Examples
    --------
    >>> [s["iterations"] for s in solve_chain({"iterations": 80, "coarse": {"iterations": 635}})]
    [635, 80]
    """
    chain = []
    while stats is not None:
        chain.append(stats)
        stats = stats.get("coarse")
    return chain[::-1]
