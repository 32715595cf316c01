"""Periodic gaits of hybrid walkers: the step-to-step map, its fixed points and their stability.

The unknowns of a period-one gait are the post-impact state ``z`` and the duration ``tau_i`` of
every phase; the equations are ``P(z, tau) - z = 0`` and one guard per phase,
``g_i(x_i(tau_i)) = 0``, with the flows integrated by a fixed-step explicit Runge-Kutta method (DOP853's
8th-order tableau) unrolled in CasADi (``mapaccum``), so the residual and its exact Jacobian
are CasADi functions, built once per walker (:mod:`gaitdyn.passive.step_functions`). The fixed
point is found with CasADi's Newton ``rootfinder``.

The Jacobian of the Poincare map includes the effect of the event times through the implicit
function theorem: with ``G(z, tau) = 0`` the guards, ``dtau/dz = -G_tau^-1 G_z`` and
``dP/dz = P_z + P_tau dtau/dz`` (equivalent to the saltation matrices).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitdyn.errors import ConvergenceError
from gaitdyn.passive.step_functions import step_functions
from gaitdyn.passive.walkers import HybridWalker

__all__ = ["PeriodicGait", "PhaseTrajectory", "StepSimulation", "find_gait", "step_map", "map_jacobian_fd",
           "simulate_step", "simulate"]


@dataclass(frozen=True)
class PhaseTrajectory:
    """One phase of a simulated step, ending at its event (pre-impact).

    Attributes
    ----------
    name : str
        The phase's name (:attr:`Phase.name`).
    t : numpy.ndarray
        (n,) times, s (dimensionless for the simplest walker).
    x : numpy.ndarray
        (n, 2 nq) states ``[q, qd]``, rad and rad/s, time on the first axis; the last row is the
        state at the event.
    """

    name: str
    t: np.ndarray
    x: np.ndarray


@dataclass(frozen=True)
class StepSimulation:
    """One simulated step: its phases and the next post-impact state.

    Attributes
    ----------
    phases : tuple of PhaseTrajectory
    end : numpy.ndarray
        (nx,) post-impact state after the step's last impact, rad and rad/s.
    """

    phases: tuple
    end: np.ndarray

    def shifted(self, dt: float) -> StepSimulation:
        """The same step with every time later by ``dt`` (s)."""
        return StepSimulation(tuple(PhaseTrajectory(p.name, p.t + dt, p.x) for p in self.phases), self.end)


@dataclass
class PeriodicGait:
    """A period-one gait: the post-impact fixed point and its stability.

    Attributes
    ----------
    walker : HybridWalker
    slope : float
        rad.
    state : numpy.ndarray
        Post-impact state (the walker's :attr:`~HybridWalker.labels`), rad and rad/s.
    phase_times : numpy.ndarray
        Duration of each phase, s (dimensionless for the simplest walker).
    jacobian : numpy.ndarray
        Jacobian of the step-to-step map at the fixed point.
    eigenvalues : numpy.ndarray
        Its eigenvalues (Floquet multipliers), largest modulus first.
    residual : float
        Max-norm of the fixed-point equations at the solution.
    pre_impact : list of numpy.ndarray
        State at the end of each phase, before its impact.
    """

    walker: HybridWalker = field(repr=False)
    slope: float
    state: np.ndarray
    phase_times: np.ndarray
    jacobian: np.ndarray = field(repr=False)
    eigenvalues: np.ndarray
    residual: float
    pre_impact: list = field(repr=False)

    @property
    def period(self) -> float:
        """Step period, s (dimensionless for the simplest walker)."""
        return float(np.sum(self.phase_times))

    @property
    def spectral_radius(self) -> float:
        """Largest modulus of the eigenvalues."""
        return float(np.max(np.abs(self.eigenvalues)))

    @property
    def stable(self) -> bool:
        """True when every eigenvalue lies inside the unit circle."""
        return self.spectral_radius < 1.0

    @property
    def step_length(self) -> float:
        """Distance between the feet at heel strike, along the slope, m (the walker's ``length_unit``)."""
        ph = self.walker.phases[-1]
        pts = np.asarray(ph.points(self.pre_impact[-1]))
        j = ph.point_names.index("swing_foot")
        return float(pts[0, j])

    def published(self) -> dict:
        """The post-impact state in the convention of the walker's reference paper.

        Compass: Goswami's ``[theta_sw, theta_st, thetadot_sw, thetadot_st]``, angles from the
        vertical. Kneed: ``[theta_st, theta_thigh, theta_shank]`` from the vertical and rates.
        Simplest: Garcia's ``[theta, phi, thetadot, phidot]`` from the slope normal
        (:attr:`HybridWalker.publish`).

        Returns
        -------
        dict
            ``labels`` (list of str) and ``state`` (list of float, rad and rad/s).

        Examples
        --------
        >>> from gaitdyn.passive import find_gait, compass_walker
        >>> gait = find_gait(compass_walker(), 0.05236)
        >>> [round(v, 3) for v in gait.published()["state"]]
        [-0.323, 0.219, -0.377, -1.092]
        """
        if self.walker.publish is None:
            return {"labels": list(self.walker.labels), "state": [float(v) for v in self.state]}
        labels, values = self.walker.publish(self.state, self.slope)
        return {"labels": list(labels), "state": [float(v) for v in values]}


def _phase_guesses(w: HybridWalker, z, gamma) -> np.ndarray:
    """Phase durations of one simulated step from ``z``."""
    return np.array([p.t[-1] - p.t[0] for p in simulate_step(w, z, gamma).phases])


def _jacobian(w: HybridWalker, wv, gamma):
    out, J = step_functions(w).step_jac(wv, gamma)
    J = np.asarray(J)
    nz = w.nx
    Pz, Pt, Gz, Gt = J[:nz, :nz], J[:nz, nz:], J[nz:, :nz], J[nz:, nz:]
    dtau = -np.linalg.solve(Gt, Gz)
    return Pz + Pt @ dtau, np.asarray(out).ravel()


def _phase_ends(w: HybridWalker, wv, gamma):
    """Each phase's start and end (pre-impact) state for ``wv = [z, tau]``, with the search's fixed steps."""
    f = step_functions(w)
    nz = w.nx
    x, out = wv[:nz], []
    for i, ph in enumerate(w.phases):
        xe = np.asarray(f.flow[i](x, wv[nz + i] / ph.n_steps, gamma)[:, -1]).ravel()
        out.append((x, xe))
        x = np.asarray(ph.impact(xe, gamma)).ravel()
    return out


def _gait_from(w, wv, gamma, residual):
    nz = w.nx
    M, _ = _jacobian(w, wv, gamma)
    ev = np.linalg.eigvals(M)
    ev = ev[np.argsort(-np.abs(ev), kind="stable")]
    pre = [xe for _, xe in _phase_ends(w, wv, gamma)]
    return PeriodicGait(w, float(gamma), np.array(wv[:nz]), np.array(wv[nz:]), M, ev, float(residual), pre)


def _check(w, wv, gamma):
    """Residual max-norm, and whether the solution is a genuine gait (positive times, valid events)."""
    r = np.asarray(step_functions(w).residual(wv, gamma)).ravel()
    res = float(np.max(np.abs(r))) if np.all(np.isfinite(r)) else float("inf")
    nz = w.nx
    # a genuine step: finite, phases of non-trivial length, legs apart (not the standing solution)
    ok = bool(np.all(np.isfinite(wv)) and np.all(wv[nz:] > 0.02 * np.sqrt(w.l / w.g)) and abs(wv[1]) > 1e-3)
    if ok:
        ok = all(float(ph.valid(xe, x)) > 0 for ph, (x, xe) in zip(w.phases, _phase_ends(w, wv, gamma), strict=True))
    return res, bool(ok)


def find_gait(walker: HybridWalker, slope: float, guess=None, *, phase_times=None, tol: float = 1e-10,
              iterate: int = 30) -> PeriodicGait:
    """Find a period-one gait: a fixed point of the step-to-step map with free step time.

    Parameters
    ----------
    walker : HybridWalker
    slope : float
        rad, downhill in +x.
    guess : array_like, optional
        Rough post-impact state; the walker's own guess by default.
    phase_times : array_like, keyword-only, optional
        Guess of the phase durations, s; by default measured by simulating one step from ``guess``.
    tol : float, keyword-only
        Largest accepted residual of the fixed-point equations.
    iterate : int, keyword-only
        If Newton fails from the guess, walk up to this many steps (a stable gait attracts) and retry.

    Returns
    -------
    PeriodicGait

    Raises
    ------
    ConvergenceError
        "no periodic gait found near this guess", with the last residual.

    Examples
    --------
    >>> from gaitdyn.passive import simplest_walker
    >>> gait = find_gait(simplest_walker(), 0.009)
    >>> round(float(gait.state[0]), 6), round(gait.period, 4), gait.stable
    (0.200311, 3.8825, True)
    """
    f = step_functions(walker)
    z = np.asarray(walker.guess(slope) if guess is None else guess, dtype=float)
    last, why = float("inf"), "it diverged"

    def starts():
        if phase_times is not None:
            yield z, np.asarray(phase_times, dtype=float)
        elif walker.time_guess is not None:
            yield z, np.asarray(walker.time_guess(slope), dtype=float)
        yield z, None  # event times from a simulated step
        if iterate:  # walk towards an attracting gait, then retry
            zi = z
            for _ in range(iterate):
                zi = simulate_step(walker, zi, slope).end
            yield zi, None

    it = starts()
    while True:
        try:
            z0, taus = next(it)
            if taus is None:
                taus = _phase_guesses(walker, z0, slope)
            wv = np.asarray(f.rootfinder(np.concatenate([z0, taus]), slope)).ravel()
            res, ok = _check(walker, wv, slope)
            if np.isfinite(res):
                last = res
                why = "it ended on a degenerate, non-walking solution" if res < tol else "it did not converge"
            if ok and res < tol:
                return _gait_from(walker, wv, slope, res)
        except StopIteration:
            break
        except (ConvergenceError, RuntimeError, np.linalg.LinAlgError):
            if phase_times is not None and iterate == 0:
                break
    raise ConvergenceError(f"no periodic gait found near this guess for the {walker.name} walker at slope "
                           f"{slope:.6g} rad (last residual {last:.3g}: {why}); try another slope or guess")


def step_map(walker: HybridWalker, state, slope: float, phase_times, *, tol: float = 1e-13, max_iter: int = 20):
    """Apply the step-to-step map: solve the guards for the event times, return the next state.

    Parameters
    ----------
    walker : HybridWalker
    state : array_like
        (nx,) or (nx, K) post-impact states (K states mapped at once).
    slope : float or array_like
        rad, scalar or (K,).
    phase_times : array_like
        (k,) or (k, K) guesses of the phase durations (the previous step's are good).

    Returns
    -------
    next_state, phase_times : numpy.ndarray
        NaN columns where no valid event was found (the walker fell).

    Examples
    --------
    >>> from gaitdyn.passive import find_gait, simplest_walker
    >>> w = simplest_walker()
    >>> g = find_gait(w, 0.009)
    >>> z, t = step_map(w, g.state, 0.009, g.phase_times)
    >>> bool(np.allclose(z, g.state, atol=1e-9))
    True
    """
    f = step_functions(walker)
    nz, k = walker.nx, len(walker.phases)
    z = np.asarray(state, float)
    single = z.ndim == 1
    z = z.reshape(nz, -1)
    K = z.shape[1]
    taus = np.asarray(phase_times, float).reshape(k, -1) * np.ones((1, K))
    gam = np.broadcast_to(np.asarray(slope, float), (K,)).reshape(1, K)

    def call(cols, t_in):
        return [np.asarray(a) for a in f.step_tau_map(len(cols))(z[:, cols], t_in, gam[:, cols])]

    good = np.all(np.isfinite(z), axis=0) & np.all(np.isfinite(taus), axis=0)
    todo = np.flatnonzero(good)
    for _ in range(max_iter):
        if todo.size == 0:
            break
        _, G, Gdot, _ = call(todo, taus[:, todo])
        # Newton on each event time in turn (the guards' Jacobian in tau is lower triangular)
        dt = G / Gdot
        taus[:, todo] -= dt
        ok = np.all(np.isfinite(dt), axis=0)
        good[todo[~ok]] = False
        todo = todo[ok & (np.max(np.abs(np.where(np.isfinite(dt), dt, 0.0)), axis=0) > tol)]
    good[todo] = False  # not converged
    znext = np.full((nz, K), np.nan)
    cols = np.flatnonzero(good)
    if cols.size:
        zn, G, _, valid = call(cols, taus[:, cols])
        ok = (np.all(taus[:, cols] > 0, axis=0) & np.all(np.abs(G) < 1e-9, axis=0) & np.all(valid > 0, axis=0)
              & np.all(np.isfinite(zn), axis=0))
        znext[:, cols[ok]] = zn[:, ok]
        good[cols[~ok]] = False
    taus[:, ~good] = np.nan
    if single:
        return znext[:, 0], taus[:, 0]
    return znext, taus


def map_jacobian_fd(gait: PeriodicGait, *, eps: float = 1e-6) -> np.ndarray:
    """Central finite differences of the step-to-step map at the gait (event times re-solved).

    Examples
    --------
    >>> from gaitdyn.passive import find_gait, simplest_walker
    >>> g = find_gait(simplest_walker(), 0.009)
    >>> bool(np.allclose(map_jacobian_fd(g), g.jacobian, atol=1e-6))
    True
    """
    nz = gait.walker.nx
    cols = []
    for i in range(nz):
        e = np.zeros(nz)
        e[i] = eps
        zp, _ = step_map(gait.walker, gait.state + e, gait.slope, gait.phase_times)
        zm, _ = step_map(gait.walker, gait.state - e, gait.slope, gait.phase_times)
        cols.append((zp - zm) / (2 * eps))
    return np.column_stack(cols)


def simulate_step(walker: HybridWalker, state, slope: float, *, dt: float | None = None,
                  t_max: float | None = None) -> StepSimulation:
    """Simulate one step from a post-impact state, detecting each phase's event.

    Each phase is integrated with fixed DOP853 steps of ``dt`` (the 8th-order Dormand-Prince
    tableau, no step-size control) until its guard crosses zero upwards where the event is valid;
    the event time inside that last step is then refined by regula falsi on the step length (to a
    guard of 1e-14, at most 40 iterations), and the impact map gives the next phase's start.

    Parameters
    ----------
    walker : HybridWalker
    state : array_like
        Post-impact state, rad and rad/s.
    slope : float
        rad.
    dt : float, keyword-only, optional
        Integration (and sample) step, s (default ``0.025 sqrt(l/g)``, about 1/150 of a step).
    t_max : float, keyword-only, optional
        Give up after this time per phase, s (default ``20 sqrt(l/g)``).

    Returns
    -------
    StepSimulation
        One :class:`PhaseTrajectory` per phase (times from the start of the step, ending at the
        event, pre-impact) and the next post-impact state ``end``.

    Raises
    ------
    ConvergenceError
        When an event is not reached (the walker falls: the stance leg passes the horizontal, the
        state stops being finite, or ``t_max`` runs out).

    Examples
    --------
    >>> from gaitdyn.passive import simplest_walker
    >>> w = simplest_walker()
    >>> s = simulate_step(w, w.guess(0.009), 0.009)
    >>> bool(3.5 < s.phases[0].t[-1] < 4.2)
    True
    """
    f = step_functions(walker)
    scale = np.sqrt(walker.l / walker.g)
    dt = dt or 0.025 * scale
    t_max = t_max or 20.0 * scale
    x = np.asarray(state, float)
    t = 0.0
    phases = []
    for rk, ph in zip(f.rk, walker.phases, strict=True):
        x_start = x.copy()
        ts, xs = [t], [x]
        g_prev = float(ph.guard(x))
        t0 = t
        while True:
            xn = np.asarray(rk(x, dt, slope)).ravel()
            gn = float(ph.guard(xn))
            if not np.all(np.isfinite(xn)) or t - t0 > t_max or abs(xn[0]) > np.pi / 2:
                raise ConvergenceError(f"the {walker.name} walker fell: no {ph.name} event within {t - t0:.3g} "
                                       f"{walker.time_unit}")
            if g_prev < 0 <= gn and float(ph.valid(xn, x_start)) > 0:
                # the event lies inside this step: regula falsi on the step length h, bracket [lo, hi]
                lo, hi, glo, ghi = 0.0, dt, g_prev, gn
                h = dt * glo / (glo - ghi)
                for _ in range(40):
                    xh = np.asarray(rk(x, h, slope)).ravel()
                    gh = float(ph.guard(xh))
                    if abs(gh) < 1e-14:
                        break
                    if gh < 0:
                        lo, glo = h, gh
                    else:
                        hi, ghi = h, gh
                    h = lo + (hi - lo) * glo / (glo - ghi)
                t += h
                ts.append(t)
                xs.append(xh)
                break
            x, g_prev = xn, gn
            t += dt
            ts.append(t)
            xs.append(x)
        phases.append(PhaseTrajectory(ph.name, np.array(ts), np.array(xs)))
        x = np.asarray(ph.impact(xs[-1], slope)).ravel()
    return StepSimulation(tuple(phases), x)


def simulate(walker: HybridWalker, state, slope: float, n_steps: int, *,
             dt: float | None = None) -> list[StepSimulation]:
    """Simulate ``n_steps`` steps from a post-impact state (see :func:`simulate_step`).

    Returns
    -------
    list of StepSimulation
        One per step, times from the start of the first step.

    Raises
    ------
    ConvergenceError
        When the walker falls.

    Examples
    --------
    >>> from gaitdyn.passive import simplest_walker
    >>> w = simplest_walker()
    >>> steps = simulate(w, w.guess(0.009), 0.009, 2)
    >>> len(steps), bool(steps[1].phases[0].t[0] == steps[0].phases[-1].t[-1])
    (2, True)
    """
    out, t0 = [], 0.0
    x = np.asarray(state, float)
    for _ in range(n_steps):
        s = simulate_step(walker, x, slope, dt=dt).shifted(t0)
        t0 = s.phases[-1].t[-1]
        out.append(s)
        x = s.end
    return out
