"""The compiled CasADi functions of a walker's step: flows, the fixed-point residual and its Jacobian.

The unknowns of a period-one gait are ``w = [z, tau]``: the post-impact state ``z`` and the duration
``tau_i`` of every phase. Each phase's flow is ``n_steps`` fixed DOP853 steps unrolled in CasADi
(``mapaccum``), so the residual ``[P(z, tau) - z, g_i(x_i(tau_i))]`` and its exact Jacobian are CasADi
functions, built once per walker (:func:`step_functions`) and kept on the walker.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca

from gaitdyn.passive._dop853 import step_function
from gaitdyn.passive.walkers import HybridWalker, Phase

__all__ = ["StepFunctions", "step_functions"]


@dataclass(frozen=True)
class StepFunctions:
    """A walker's compiled step functions (``w = [z, tau]``, ``gamma`` the slope in rad).

    Attributes
    ----------
    rk : tuple of casadi.Function
        Per phase, one DOP853 step ``(x, h, gamma) -> x_next``.
    flow : tuple of casadi.Function
        Per phase, ``n_steps`` such steps ``(x, h, gamma) -> (nx, n_steps)`` states; the last column
        is the state at the end of the phase.
    step_jac : casadi.Function
        ``(w, gamma) -> (out, d out / dw)`` with ``out = [P(z, tau), g_1, ..., g_k]``.
    residual : casadi.Function
        ``(w, gamma) -> [P(z, tau) - z, g_1, ..., g_k]``.
    step_tau : casadi.Function
        ``(z, tau, gamma) -> (z_next, G, dG/dt, valid)``: the step map at given event times, the
        guards at the events, their time rates and the events' validity (one row per phase).
    rootfinder : casadi.Function
        CasADi's Newton ``rootfinder`` on :attr:`residual`.
    """

    rk: tuple
    flow: tuple
    step_jac: ca.Function
    residual: ca.Function
    step_tau: ca.Function
    rootfinder: ca.Function
    _maps: dict = field(default_factory=dict, repr=False, compare=False)

    def step_tau_map(self, n: int) -> ca.Function:
        """:attr:`step_tau` mapped over ``n`` columns (built once per ``n``)."""
        if n not in self._maps:
            self._maps[n] = self.step_tau.map(n)
        return self._maps[n]


def _guard_rate(ph: Phase) -> ca.Function:
    """``(x, gamma) -> dg/dt`` along the phase's flow."""
    xs, gs = ca.SX.sym("x", 2 * ph.nq), ca.SX.sym("gamma")
    return ca.Function("guard_rate", [xs, gs], [ca.dot(ca.gradient(ph.guard(xs), xs), ph.rhs(xs, gs))])


def _build(w: HybridWalker) -> StepFunctions:
    k, nz = len(w.phases), w.nx
    rk = tuple(step_function(ph.rhs, 2 * ph.nq) for ph in w.phases)
    flow = tuple(f.mapaccum(ph.n_steps) for f, ph in zip(rk, w.phases, strict=True))

    def through(z0, taus, gam):
        """Post-impact state after the step, and per phase: end state, guard, guard rate, validity."""
        x, ends = z0, []
        for i, ph in enumerate(w.phases):
            x = flow[i](x, taus[i] / ph.n_steps, gam)[:, -1]
            ends.append((ph.guard(x), _guard_rate(ph)(x, gam),
                         ph.valid(x, z0 if i == 0 else ca.MX.zeros(2 * ph.nq))))
            x = ph.impact(x, gam)
        return x, [ca.vertcat(*col) for col in zip(*ends, strict=True)]

    wv, gam = ca.MX.sym("w", nz + k), ca.MX.sym("gamma")
    x, (G, _, _) = through(wv[:nz], wv[nz:], gam)
    out = ca.vertcat(x, G)
    step_jac = ca.Function("step_jac", [wv, gam], [out, ca.jacobian(out, wv)])
    residual = ca.Function("residual", [wv, gam], [ca.vertcat(x - wv[:nz], G)])
    # the plain step map for iteration: a Newton step on the event times needs no sensitivities
    z0, taus = ca.MX.sym("z", nz), ca.MX.sym("tau", k)
    x, (G, Gdot, valid) = through(z0, taus, gam)
    step_tau = ca.Function("step_tau", [z0, taus, gam], [x, G, Gdot, valid])
    if nz <= 4:  # flat SX for the small walkers: no MX call overhead per Runge-Kutta step
        step_tau = step_tau.expand()
    rootfinder = ca.rootfinder("gait", "newton", residual,
                               {"abstol": 1e-12, "max_iter": 40, "error_on_fail": False,
                                "show_eval_warnings": False})
    return StepFunctions(rk, flow, step_jac, residual, step_tau, rootfinder)


def step_functions(walker: HybridWalker) -> StepFunctions:
    """The walker's compiled step functions, built on first use and kept on the walker.

    Examples
    --------
    >>> from gaitdyn.passive import simplest_walker
    >>> w = simplest_walker()
    >>> f = step_functions(w)
    >>> f is step_functions(w), f.residual.size1_in(0)  # w = [theta, phi, rates, tau]
    (True, 5)
    """
    if walker.compiled is None:
        walker.compiled = _build(walker)
    return walker.compiled
