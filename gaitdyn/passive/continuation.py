"""Continuation of a periodic gait in slope, period doubling, and the bifurcation diagram."""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass

import numpy as np

from gaitdyn.errors import ConvergenceError
from gaitdyn.io import atomic_write
from gaitdyn.passive.gait import PeriodicGait, find_gait, step_map
from gaitdyn.passive.walkers import HybridWalker

__all__ = ["Continuation", "BifurcationDiagram", "continue_in_slope", "period_doubling", "bifurcation_diagram",
           "write_diagram_csv"]


@dataclass
class Continuation:
    """A branch of period-one gaits followed in slope.

    Attributes
    ----------
    slopes : numpy.ndarray
        rad, where a gait was found (in order).
    gaits : list of PeriodicGait
    period_doubling : float or None
        Slope (rad) where a real eigenvalue crosses -1, refined by bisection; None if not crossed.
    stopped : str or None
        Why the branch stopped early (the last ConvergenceError), if it did.
    """

    slopes: np.ndarray
    gaits: list
    period_doubling: float | None
    stopped: str | None = None


@dataclass(frozen=True)
class BifurcationDiagram:
    """The step-to-step map iterated at each slope of a sweep.

    Attributes
    ----------
    slope : numpy.ndarray
        (K,) slopes, rad.
    theta : numpy.ndarray
        (record, K) post-impact stance angle of the recorded steps, rad; NaN where the walker fell.
    period : numpy.ndarray
        (record, K) step period of the recorded steps, s (dimensionless for the simplest walker);
        NaN where the walker fell.
    branch : Continuation or None
        The period-one branch followed first.
    time_unit : str
        Unit of :attr:`period` (the walker's :attr:`~HybridWalker.time_unit`).
    """

    slope: np.ndarray
    theta: np.ndarray
    period: np.ndarray
    branch: Continuation | None = None
    time_unit: str = "s"

    @property
    def fell(self) -> np.ndarray:
        """(K,) True at the slopes where the walker fell before the last recorded step."""
        return ~np.all(np.isfinite(self.period), axis=0)

    @property
    def fell_at(self) -> np.ndarray:
        """The slopes where the walker fell, rad."""
        return self.slope[self.fell]


def _w(g: PeriodicGait):
    return np.concatenate([g.state, g.phase_times])


def _pd_indicator(g: PeriodicGait) -> float:
    """det(I + J): changes sign where a real eigenvalue crosses -1 (complex pairs add |1+l|^2 > 0)."""
    return float(np.real(np.prod(1.0 + g.eigenvalues)))


def continue_in_slope(walker: HybridWalker, slopes, *, start: PeriodicGait | None = None,
                      refine: bool = True) -> Continuation:
    """Follow the period-one gait through ``slopes`` (increasing), warm-starting each solve.

    A secant predictor from the two previous solutions gives each guess; the stability (all
    eigenvalues) is computed at every point. Stops at the first slope where no gait is found.

    Parameters
    ----------
    walker : HybridWalker
    slopes : array_like
        rad.
    start : PeriodicGait, optional
        A gait at ``slopes[0]`` (found from the walker's guess otherwise).
    refine : bool, keyword-only
        Locate the period doubling between grid points by bisection.

    Returns
    -------
    Continuation

    Examples
    --------
    >>> from gaitdyn.passive import simplest_walker
    >>> c = continue_in_slope(simplest_walker(), np.linspace(0.013, 0.016, 4))
    >>> round(c.period_doubling, 3)
    0.015
    """
    slopes = np.asarray(slopes, float)
    gaits, found = [], []
    stopped = None
    g = start or find_gait(walker, slopes[0])
    gaits.append(g)
    found.append(slopes[0])
    for s in slopes[1:]:
        if len(gaits) >= 2:
            s0, s1 = found[-2], found[-1]
            w_pred = _w(gaits[-1]) + (_w(gaits[-1]) - _w(gaits[-2])) * (s - s1) / (s1 - s0)
        else:
            w_pred = _w(gaits[-1])
        nz = walker.nx
        try:
            g = find_gait(walker, s, w_pred[:nz], phase_times=w_pred[nz:], iterate=0)
        except ConvergenceError as exc:
            stopped = str(exc)
            break
        gaits.append(g)
        found.append(s)
    pd = None
    ind = [_pd_indicator(g) for g in gaits]
    for i in range(1, len(gaits)):
        if ind[i - 1] > 0 >= ind[i]:
            pd = _bisect_pd(walker, gaits[i - 1], gaits[i]) if refine else 0.5 * (found[i - 1] + found[i])
            break
    return Continuation(np.array(found), gaits, pd, stopped)


def _bisect_pd(walker, ga: PeriodicGait, gb: PeriodicGait, tol: float = 1e-8) -> float:
    nz = walker.nx
    fa, fb = _pd_indicator(ga), _pd_indicator(gb)
    for _ in range(60):
        if gb.slope - ga.slope < tol:
            break
        s = 0.5 * (ga.slope + gb.slope)  # bisection on the sign of det(I + J)
        wa = _w(ga)
        g = find_gait(walker, s, wa[:nz], phase_times=wa[nz:], iterate=0)
        f = _pd_indicator(g)
        if f > 0:
            ga, fa = g, f
        else:
            gb, fb = g, f
    return ga.slope + (gb.slope - ga.slope) * fa / (fa - fb)


def period_doubling(walker: HybridWalker, lo: float, hi: float, n: int = 12) -> float | None:
    """Slope (rad) of the period-doubling bifurcation between ``lo`` and ``hi``, or None.

    Examples
    --------
    >>> from gaitdyn.passive import simplest_walker
    >>> round(period_doubling(simplest_walker(), 0.012, 0.017), 4)
    0.0151
    """
    return continue_in_slope(walker, np.linspace(lo, hi, n)).period_doubling


def bifurcation_diagram(walker: HybridWalker, slopes, *, transient: int = 150, record: int = 32,
                        perturb: float = 1e-4, progress: bool = False) -> BifurcationDiagram:
    """Iterate the step-to-step map at each slope: period one, two, four and chaos.

    The period-one branch is followed first (:func:`continue_in_slope`); at each slope the map is
    started from that gait (or the last one found, slightly perturbed) and iterated ``transient``
    steps, then ``record`` more steps are kept. All slopes are iterated together (one CasADi
    ``map`` call per Newton iteration).

    Parameters
    ----------
    walker : HybridWalker
    slopes : array_like
        rad, increasing.
    transient, record : int, keyword-only
        Steps discarded and steps kept.
    perturb : float, keyword-only
        Perturbation of the starting state, rad (stance leg ``+perturb``, swing leg ``-perturb``).
    progress : bool, keyword-only
        Show a progress bar over the iterated steps (on stderr).

    Returns
    -------
    BifurcationDiagram

    Examples
    --------
    >>> from gaitdyn.passive import simplest_walker
    >>> d = bifurcation_diagram(simplest_walker(), [0.012, 0.0165], transient=60, record=4)
    >>> [len(set(np.round(d.period[:, j], 5))) for j in range(2)]  # period one, then period two
    [1, 2]
    """
    slopes = np.asarray(slopes, float)
    branch = continue_in_slope(walker, slopes)
    K = len(slopes)
    nz, k = walker.nx, len(walker.phases)
    z = np.empty((nz, K))
    taus = np.empty((k, K))
    for j, s in enumerate(slopes):
        i = int(np.searchsorted(branch.slopes, s, side="right")) - 1
        g = branch.gaits[max(i, 0)]
        z[:, j] = g.state
        taus[:, j] = g.phase_times
    z += walker.symmetric_perturbation(perturb)[:, None]
    theta = np.full((record, K), np.nan)
    period = np.full((record, K), np.nan)
    steps = range(transient + record)
    if progress:
        from tqdm import tqdm

        steps = tqdm(steps, desc="iterating the step map", unit="step")
    for it in steps:
        alive = np.all(np.isfinite(z), axis=0)
        if not alive.any():
            break
        zn, tn = step_map(walker, np.where(alive, z, 0.0), slopes, np.where(alive, taus, 1.0))
        zn[:, ~alive] = np.nan
        tn[:, ~alive] = np.nan
        z, taus = zn, tn
        if it >= transient:
            theta[it - transient] = z[0]
            period[it - transient] = np.sum(taus, axis=0)
    return BifurcationDiagram(slopes, theta, period, branch, walker.time_unit)


def write_diagram_csv(diagram: BifurcationDiagram, path: str | os.PathLike) -> None:
    """Write a bifurcation diagram as CSV: ``slope_rad, step, theta_post_rad, period``.

    Slopes are written to 12 significant digits (a sweep's grid, ``0.0192`` rather than
    ``0.019200000000000002``), angles and periods in full precision; ``nan`` rows are the steps
    after the walker fell (:attr:`BifurcationDiagram.fell`).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = BifurcationDiagram(np.array([0.0192]) + 1e-18, np.array([[0.2]]), np.array([[3.9]]))
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "b.csv"
    >>> write_diagram_csv(d, p)
    >>> p.read_text().splitlines()[1]
    '0.0192,0,0.2,3.9'
    """
    with atomic_write(path) as fh:
        wr = csv.writer(fh, lineterminator="\n")
        wr.writerow(["slope_rad", "step", "theta_post_rad", "period"])
        for j, s in enumerate(diagram.slope):
            for i in range(diagram.theta.shape[0]):
                wr.writerow([f"{float(s):.12g}", i, repr(float(diagram.theta[i, j])),
                             repr(float(diagram.period[i, j]))])
