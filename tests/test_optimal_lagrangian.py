"""The collocation problem's Hessian of the Lagrangian (gaitdyn.optimal.lagrangian) against CasADi's own."""

import casadi as ca
import numpy as np
import pytest

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.models import body7, load
from gaitdyn.optimal.collocation import Collocation, HalfStride
from gaitdyn.optimal.lagrangian import lagrangian_hessian
from gaitdyn.optimal.tracking import double_support


@pytest.fixture(scope="module")
def problem():
    """A 9-node half stride with every cost term that the tracking and predictive problems use."""
    half = HalfStride(load(body7(segment_parameters(1.80, 72.6, "male"))).model, n_nodes=9)
    col = Collocation(half, 1.3, (0.4, 0.6))
    track = col.time_mean(((col.S[3:, :] - 0.1) / 0.1) ** 2) + col.time_mean(((col.S[1, :] - 0.9) / 0.02) ** 2)
    objective = (track + 15.0 * col.time_mean((col.tau / half.weight) ** 2) + 0.3 * col.force_rate()
                 + col.slipping() + 5.0 * double_support(col, 0.1) + 5.0 * col.torque_rate())
    col.opti.minimize(objective)
    return col


def test_the_assembled_hessian_is_casadis_own_at_random_points(problem):
    col = problem
    opti = col.opti
    mine = lagrangian_hessian(opti, col.Z, col.problem.stacked, col.Y)
    lam_f = ca.MX.sym("lam_f")
    lagrangian = lam_f * opti.f + ca.dot(opti.lam_g, opti.g)
    own = ca.Function("own", [opti.x, opti.p, lam_f, opti.lam_g],
                      [ca.triu(ca.hessian(lagrangian, opti.x)[0])]).expand()
    assert mine.sparsity_out(0).nnz() == own.sparsity_out(0).nnz()
    rng = np.random.default_rng(7)
    nz = col.Z.numel()
    for _ in range(5):
        x = rng.normal(0.0, 0.5, opti.x.shape[0])
        x[nz] = rng.uniform(0.4, 0.6)  # the duration T, the variable after the nodes
        lam_g = rng.normal(0.0, 1.0, opti.lam_g.shape[0])
        lam = rng.uniform(0.5, 2.0)
        a = ca.densify(own(x, [], lam, lam_g)).full()
        b = ca.densify(mine(x, [], lam, lam_g)).full()
        assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()


def test_the_nodes_must_be_the_first_variable():
    opti = ca.Opti()
    t = opti.variable()
    Z = opti.variable(2, 3)
    z = ca.SX.sym("z", 2)
    node = ca.Function("node", [z], [z[0] * z[1]])
    Y = node.map(3)(Z)
    opti.minimize(ca.sumsqr(Y) + t**2)
    with pytest.raises(ValueError, match="first variable"):
        lagrangian_hessian(opti, Z, node, Y)
