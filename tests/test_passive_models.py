"""CasADi equations of the passive walkers against Pinocchio, the seed and Garcia's limit."""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.errors import ModelError
from gaitdyn.models import compass, kneed, load
from gaitdyn.models.walkers import CompassParams, KneedParams
from gaitdyn.passive import compass_walker, garcia_general_eom, kneed_walker, seed_compass_residuals
from gaitdyn.passive.walkers import _garcia


def _eom_functions(phase):
    eom = phase.eom
    gam = [s for s in ca.symvar(eom.G) if s.name() == "gamma"][0]
    D = ca.Function("D", [eom.q], [eom.D])
    h = ca.Function("h", [eom.q, eom.qd, gam], [eom.Hqd + eom.G])
    return D, h


@pytest.mark.parametrize("name", ["compass", "kneed"])
def test_casadi_eom_match_pinocchio(name):
    rng = np.random.default_rng(5)
    if name == "compass":
        p = CompassParams(4.0, 9.0, 0.45, 0.6)
        walker, urdf = compass_walker(p, g=9.8), compass(p.m, p.m_H, p.a, p.b)
    else:
        p = KneedParams()
        walker, urdf = kneed_walker(p, g=9.8), kneed()
    D, h = _eom_functions(walker.phases[0])
    worst = 0.0
    for _ in range(100):
        gam = rng.uniform(-0.2, 0.2)
        model, data, _ = load(urdf, gravity=(9.8 * np.sin(gam), -9.8 * np.cos(gam), 0.0))
        q = rng.uniform(-1.2, 1.2, model.nq)
        v = rng.uniform(-3, 3, model.nv)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        tau = pin.rnea(model, data, q, v, np.zeros(model.nv))
        worst = max(worst, np.abs(np.asarray(D(q)) - M).max(), np.abs(np.asarray(h(q, v, gam)).ravel() - tau).max())
    print(f"{name}: max |CasADi - Pinocchio| over 100 states = {worst:.2e}")
    assert worst < 1e-10


def test_seed_equations_recovered_and_misprint():
    eom, gam = _garcia(M=10.0, m=2.0, l=0.8, g=9.8)
    f = ca.Function("f", [eom.q, eom.qd, gam], [eom.D, eom.Hqd + eom.G])
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, qd, qdd, g_ = rng.uniform(-1, 1, 2), rng.uniform(-2, 2, 2), rng.uniform(-5, 5, 2), rng.uniform(0, .1)
        D, h = (np.asarray(a) for a in f(q, qd, g_))
        lagrange = (D @ qdd + h.ravel()) * [1.0, -1.0]  # the seed writes the phi equation negated
        seed = seed_compass_residuals(q, qd, qdd, g_, m_c=10.0, m=2.0, l=0.8, g=9.8)
        assert np.allclose(lagrange, seed, atol=1e-10)  # (5) corrected and (6) as printed
        printed = seed_compass_residuals(q, qd, qdd, g_, m_c=10.0, m=2.0, l=0.8, g=9.8, corrected=False)
        assert printed[1] == pytest.approx(seed[1])
        # the printed last term of (5) differs by exactly -(m_c + m) g l sin + m_c g sin
        miss = -(10.0 + 2.0) * 9.8 * 0.8 * np.sin(q[0] - g_) + 10.0 * 9.8 * np.sin(q[0] - g_)
        assert seed[0] - printed[0] == pytest.approx(miss)


def test_garcia_limit_of_general_model():
    rng = np.random.default_rng(2)
    for eps in (1e-4, 1e-6):
        eom, gam = _garcia(M=1.0, m=eps, l=1.0, g=1.0)
        qdd = ca.Function("qdd", [eom.q, eom.qd, gam], [eom.qdd])
        q, qd, g_ = rng.uniform(-0.5, 0.5, 2), rng.uniform(-1, 1, 2), 0.01
        th, ph = q
        garcia = [np.sin(th - g_), np.sin(th - g_) + (qd[0] ** 2 - np.cos(th - g_)) * np.sin(ph)]
        assert np.allclose(np.asarray(qdd(q, qd, g_)).ravel(), garcia, atol=20 * eps)
    assert garcia_general_eom().D.shape == (2, 2)


def test_non_physical_parameters_refused():
    with pytest.raises(ModelError):
        compass_walker(CompassParams(m=-1.0))
    with pytest.raises(ModelError):
        KneedParams(a1=0.0)


def test_dop853_tableau_is_scipys_and_eighth_order():
    from scipy.integrate._ivp import dop853_coefficients as ref

    from gaitdyn.passive import _dop853 as dop

    A = np.zeros((dop.N_STAGES, dop.N_STAGES))
    for (i, j), a in dop.A.items():
        A[i, j] = a
    assert np.array_equal(A, ref.A[:ref.N_STAGES, :ref.N_STAGES]) and np.array_equal(dop.B, ref.B)
    # one step of xdot = -x against exp(-h): the local error falls like h^9
    x, g = ca.SX.sym("x"), ca.SX.sym("g")
    step = dop.step_function(ca.Function("f", [x, g], [-x]), 1)
    err = [abs(float(step(1.0, h, 0.0)) - np.exp(-h)) for h in (0.5, 0.25)]
    print(f"DOP853 local errors {err}, ratio {err[0] / err[1]:.0f} (2^9 = 512)")
    assert 2 ** 8.5 < err[0] / err[1] < 2 ** 9.5
