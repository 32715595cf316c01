"""CasADi inverse dynamics and contact kinematics of gaitdyn.optimal against Pinocchio."""

import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.conventions import GRAVITY
from gaitdyn.models import body5, body7, load
from gaitdyn.optimal.casadi_dynamics import PlanarTree, root_force_to_world, to_pinocchio
from gaitdyn.optimal.contact import ContactModel


@pytest.mark.parametrize("builder", [body5, body7])
def test_casadi_inverse_dynamics_equals_rnea_at_1000_random_states(builder):
    model = load(builder(segment_parameters(1.80, 72.6, "male"))).model
    data = model.createData()
    tree = PlanarTree(model)
    rng = np.random.default_rng(14)
    n = 1000
    s = rng.uniform(-1.5, 1.5, (n, model.nv))
    sd = rng.uniform(-5.0, 5.0, (n, model.nv))
    sdd = rng.uniform(-50.0, 50.0, (n, model.nv))
    q, v, a = to_pinocchio(s, sd, sdd)
    ref = root_force_to_world(s, [pin.rnea(model, data, q[i], v[i], a[i]) for i in range(n)])
    got = np.asarray(tree.inverse_dynamics.map(n)(s.T, sd.T, sdd.T)).T
    assert np.abs(got - ref).max() < 1e-10


def test_contact_points_and_their_velocities_match_pinocchio_frames():
    model = load(body7(segment_parameters(1.80, 72.6, "male"))).model
    data = model.createData()
    tree = PlanarTree(model)
    rng = np.random.default_rng(3)
    for _ in range(20):
        s, sd = rng.uniform(-1, 1, model.nv), rng.uniform(-3, 3, model.nv)
        q, v, _ = to_pinocchio(s[None], sd[None])
        pin.forwardKinematics(model, data, q[0], v[0])
        pin.updateFramePlacements(model, data)
        for frame in ("heel_r", "mth_l", "toe_r"):
            fid = model.getFrameId(frame)
            p = tree.point(frame)
            assert np.allclose(np.asarray(p(s)).ravel(), data.oMf[fid].translation[:2], atol=1e-12)
            jac = np.asarray(p.jacobian()(s, 0)).reshape(2, -1)
            vel = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear[:2]
            assert np.allclose(jac @ sd, vel, atol=1e-12)


def test_contact_force_law():
    weight = 72.6 * GRAVITY
    c = ContactModel.for_body_weight(weight)
    # the softplus depth is never below the penetration: at most 1 cm under 1.3 body weights
    depth = np.linspace(0.0, 0.02, 201)
    fy = c.force_numeric(np.vstack([np.zeros_like(depth), -depth]), np.zeros((2, depth.size)))[1]
    assert np.all(depth[fy <= 1.3 * weight] <= 0.01 + 1e-12)
    assert c.force_numeric([0.0, 0.05], [0.0, 0.0])[1] < 1e-12 * weight  # 5 cm above: no force
    fx, fy = c.force_numeric([0.0, -0.005], [1.0, 0.0])  # sliding forward: friction backward at mu
    assert fx == pytest.approx(-c.friction * fy, rel=1e-6)
    # pressing in at 0.1 m/s: Hunt-Crossley damping multiplies the elastic force by (1 + 0.1 c)
    _, fy0 = c.force_numeric([0.0, -0.005], [0.0, -0.1])
    assert fy0 == pytest.approx((1 + 0.1 * c.damping) * c.stiffness * c.smoothing * np.logaddexp(0, 5.0), rel=1e-9)
    _, fy1 = c.force_numeric([0.0, -0.005], [0.0, 2.0 / c.damping])  # leaving fast: no pull
    assert 0.0 <= fy1 < 1e-6 * weight
