"""gaitdyn.dynamics against independent truths: Newton-Euler by hand, ABA round trips, energy,
Pinocchio's own external-force and frame-acceleration algorithms, coordinate conversions, bad input."""

import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.dynamics import (
    ContactLoad,
    center_of_mass,
    forward_dynamics,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    nonlinear_effects,
    q_to_segments,
    segment_accelerations_to_a,
    segment_velocities_to_v,
    segments_to_q,
    v_to_segment_velocities,
)
from gaitdyn.errors import InputShapeError, ModelError
from gaitdyn.models import body5, body7, leg3, load

P = segment_parameters(1.80, 72.6)
G = 9.81


def _model(builder, g=G):
    return load(builder(P), gravity=(0.0, -g, 0.0)).model


def _random_state(model, n, rng):
    nb = model.njoints - 1
    q = segments_to_q(model, rng.normal(size=(n, 2)), rng.uniform(-1.5, 1.5, (n, nb)))
    return q, rng.normal(size=(n, model.nv)) * 2, rng.normal(size=(n, model.nv)) * 10


def _load(frame, n, rng):
    return ContactLoad(frame, rng.normal(size=(n, 2)) * 300, rng.normal(size=(n, 2)),
                       np.column_stack([rng.normal(size=(n, 2)), rng.normal(size=n) * 5]))


def _cross(r, f):
    return r[:, 0] * f[:, 1] - r[:, 1] * f[:, 0]


def test_newton_euler_by_hand_leg3():
    """Winter's bottom-up Newton-Euler pass on the 3-link leg, 1000 random states and loads."""
    rng = np.random.default_rng(1)
    n = 1000
    model = _model(leg3)
    q, v, a = _random_state(model, n, rng)
    grf = _load("toe_r", n, rng)
    r = inverse_dynamics(model, q, v, a, [grf])
    th, sh, ft = P["thigh"], P["shank"], P["foot"]
    # kinematics by hand
    t1 = np.arctan2(q[:, 3], q[:, 2])
    ang = np.column_stack([t1, t1 + q[:, 4], t1 + q[:, 4] + q[:, 5]])
    om = np.column_stack([v[:, 2], v[:, 2] + v[:, 3], v[:, 2] + v[:, 3] + v[:, 4]])
    al = np.column_stack([a[:, 2], a[:, 2] + a[:, 3], a[:, 2] + a[:, 3] + a[:, 4]])
    c, s = np.cos(t1), np.sin(t1)
    vh = np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]])
    al_loc = a[:, :2] + v[:, 2:3] * np.column_stack([-v[:, 1], v[:, 0]])  # d/dt (R v) = R (a + w x v)
    ah = np.column_stack([c * al_loc[:, 0] - s * al_loc[:, 1], s * al_loc[:, 0] + c * al_loc[:, 1]])
    del vh

    def rot(k, x, y):
        ck, sk = np.cos(ang[:, k]), np.sin(ang[:, k])
        return np.column_stack([ck * x - sk * y, sk * x + ck * y])

    def acc(a0, k, rvec):  # a_P = a_O + alpha k x r - w^2 r
        return a0 + al[:, k: k + 1] * np.column_stack([-rvec[:, 1], rvec[:, 0]]) - om[:, k: k + 1] ** 2 * rvec

    p_h = q[:, :2]
    r_k = rot(0, 0.0, -th.length)
    p_k = p_h + r_k
    r_a = rot(1, 0.0, -sh.length)
    p_a = p_k + r_a
    r_ct, r_cs = rot(0, 0.0, -th.com), rot(1, 0.0, -sh.com)
    r_cf = rot(2, ft.com - ft.ankle_from_heel, -ft.ankle_height)
    a_k = acc(ah, 0, r_k)
    a_a = acc(a_k, 1, r_a)
    a_ct, a_cs, a_cf = acc(ah, 0, r_ct), acc(a_k, 1, r_cs), acc(a_a, 2, r_cf)
    c_t, c_s, c_f = p_h + r_ct, p_k + r_cs, p_a + r_cf
    g = np.array([0.0, -G])
    F, cop, Mz = grf.force, grf.cop, grf.moment[:, 2]
    # bottom-up: foot, shank, thigh (force/moment of the proximal segment on the distal one)
    F_a = ft.mass * (a_cf - g) - F
    M_a = ft.izz * al[:, 2] - _cross(cop - c_f, F) - Mz - _cross(p_a - c_f, F_a)
    F_k = sh.mass * (a_cs - g) + F_a
    M_k = sh.izz * al[:, 1] + M_a - _cross(p_a - c_s, -F_a) - _cross(p_k - c_s, F_k)
    F_h = th.mass * (a_ct - g) + F_k
    M_h = th.izz * al[:, 0] + M_k - _cross(p_k - c_t, -F_k) - _cross(p_h - c_t, F_h)
    errs = {
        "hip moment": r.residual[:, 2] - M_h, "knee moment": r.moment("knee_r") - M_k,
        "ankle moment": r.moment("ankle_r") - M_a, "hip force": r.residual[:, :2] - F_h,
        "knee force": r.reaction_forces[:, 1, :2] - F_k, "ankle force": r.reaction_forces[:, 2, :2] - F_a,
        "CoM acc": r.com_accelerations[:, :, :2] - np.stack([a_ct, a_cs, a_cf], axis=1),
        "I alpha": r.inertial_torques - al * np.array([th.izz, sh.izz, ft.izz]),
    }
    for name, e in errs.items():
        print(f"Newton-Euler by hand vs gaitdyn, {name}: max |diff| {np.abs(e).max():.2e}")
        assert np.abs(e).max() < 1e-9, name


@pytest.mark.parametrize("builder,feet", [(leg3, ["foot_r"]), (body5, ["ajc_r", "shank_l"]),
                                          (body7, ["heel_r", "toe_l"])])
def test_aba_round_trip(builder, feet):
    rng = np.random.default_rng(2)
    n = 200
    model = _model(builder)
    q, v, _ = _random_state(model, n, rng)
    tau = rng.normal(size=(n, model.nv)) * 50
    loads = [_load(f, n, rng) for f in feet]
    a = forward_dynamics(model, q, v, tau, loads)
    r = inverse_dynamics(model, q, v, a, loads)
    theta = q_to_segments(model, q)[1][:, 0]
    c, s = np.cos(theta), np.sin(theta)
    root_local = np.column_stack([c * r.residual[:, 0] + s * r.residual[:, 1],
                                  -s * r.residual[:, 0] + c * r.residual[:, 1], r.residual[:, 2]])
    err = max(np.abs(r.moments - tau[:, 3:]).max(), np.abs(root_local - tau[:, :3]).max())
    print(f"{model.name}: ABA -> ID round trip, max |tau error| {err:.2e} N m")
    assert err < 1e-8
    # the ABA is also M a + h = tau + J^T w with CRBA and nonlinear effects
    M, h = mass_matrix(model, q), nonlinear_effects(model, q, v)
    assert np.allclose(M, np.swapaxes(M, 1, 2))
    a0 = forward_dynamics(model, q, v, tau)
    assert np.allclose(np.einsum("nij,nj->ni", M, a0) + h, tau, atol=1e-8)


def _body7_under_loads(n, seed):
    """body7, its data, ``n`` random states (q, v, a) and random loads on the right foot and left forefoot."""
    rng = np.random.default_rng(seed)
    model = _model(body7)
    state = _random_state(model, n, rng)
    return model, model.createData(), state, [_load("foot_r", n, rng), _load("mth_l", n, rng)]


def _fext(model, data, loads, i):
    """Pinocchio's external forces (joint frames) of the loads at frame ``i``, kinematics computed."""
    fext = pin.StdVec_Force()
    fext.extend([pin.Force.Zero() for _ in range(model.njoints)])
    for ld in loads:
        jid = model.frames[model.getFrameId(ld.frame)].parentJoint
        f3, p3 = np.r_[ld.force[i], 0.0], np.r_[ld.cop[i], 0.0]
        fext[jid] = fext[jid] + data.oMi[jid].actInv(pin.Force(f3, np.cross(p3, f3) + ld.moment[i]))
    return fext


def test_matches_pinocchio_fext_and_frame_accelerations():
    """Against pin.rnea with fext in the joint frames, data.f, and getFrameClassicalAcceleration."""
    n = 50
    model, data, (q, v, a), loads = _body7_under_loads(n, seed=3)
    r = inverse_dynamics(model, q, v, a, loads)
    com_fids = [model.getFrameId(f"{s}_com") for s in r.segment_names]
    worst = 0.0
    for i in range(n):
        pin.forwardKinematics(model, data, q[i], v[i], a[i])
        tau = pin.rnea(model, data, q[i], v[i], a[i], _fext(model, data, loads, i))
        worst = max(worst, np.abs(tau[3:] - r.moments[i]).max(), abs(tau[2] - r.residual[i, 2]))
        for j in range(1, model.njoints):
            fw = data.oMi[j].rotation @ data.f[j].linear
            worst = max(worst, np.abs(fw - r.reaction_forces[i, j - 1]).max())
        pin.forwardKinematics(model, data, q[i], v[i], a[i])
        pin.updateFramePlacements(model, data)
        for k, fid in enumerate(com_fids):
            acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            worst = max(worst, np.abs(acc.linear - r.com_accelerations[i, k]).max(),
                        abs(acc.angular[2] - r.angular_accelerations[i, k]))
    print(f"gaitdyn vs pin.rnea(fext), data.f, frame accelerations: max |diff| {worst:.2e}")
    assert worst < 1e-9


def test_a_filtered_load_contribution_is_pinocchios_load_share_filtered():
    """``load_filter`` filters the loads' share of every joint force: Pinocchio's ``rnea`` with
    ``fext`` minus ``rnea`` without, filtered frame over frame (here a 5-frame moving mean), added
    to ``rnea`` without; the segment accelerations stay the motion's."""
    n = 40
    model, data, (q, v, a), loads = _body7_under_loads(n, seed=5)

    def mean5(x):
        pad = np.concatenate([x[:1].repeat(2, 0), x, x[-1:].repeat(2, 0)])
        return sum(pad[k:k + len(x)] for k in range(5)) / 5.0

    r = inverse_dynamics(model, q, v, a, loads, load_filter=mean5)
    free, share = np.empty((n, model.nv)), np.empty((n, model.nv))
    for i in range(n):
        pin.forwardKinematics(model, data, q[i], v[i], a[i])
        free[i] = pin.rnea(model, data, q[i], v[i], a[i])
        share[i] = pin.rnea(model, data, q[i], v[i], a[i], _fext(model, data, loads, i)) - free[i]
    expected = free + mean5(share)
    assert np.abs(r.moments - expected[:, 3:]).max() < 1e-9
    assert np.abs(r.residual[:, 2] - expected[:, 2]).max() < 1e-9
    unloaded = inverse_dynamics(model, q, v, a)
    assert np.abs(r.com_accelerations - unloaded.com_accelerations).max() < 1e-9
    same = inverse_dynamics(model, q, v, a, loads, load_filter=lambda x: x)
    assert np.abs(same.reaction_forces - inverse_dynamics(model, q, v, a, loads).reaction_forces).max() < 1e-9


def _rk4_lie_step(model, data, q0, v0, dt):
    """One RK4 step of the Runge-Kutta-Munthe-Kaas kind: q = integrate(q0, xi), xi' = dIntegrate^-1 v."""
    zero = np.zeros(model.nv)

    def f(xi, v):
        q = pin.integrate(model, q0, xi)
        jv = pin.dIntegrate(model, q0, xi, pin.ArgumentPosition.ARG1)
        return np.linalg.solve(jv, v), pin.aba(model, data, q, v, zero)

    xi = np.zeros(model.nv)
    k1 = f(xi, v0)
    k2 = f(xi + dt / 2 * k1[0], v0 + dt / 2 * k1[1])
    k3 = f(xi + dt / 2 * k2[0], v0 + dt / 2 * k2[1])
    k4 = f(xi + dt * k3[0], v0 + dt * k3[1])
    xi = dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
    v1 = v0 + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return pin.integrate(model, q0, xi), v1


def test_energy_conserved_body7():
    """No torque, contact or gravity: kinetic energy constant over 1 s (RKMK4 on the planar group)."""
    model = _model(body7, g=0.0)
    data = model.createData()
    rng = np.random.default_rng(4)
    q, v, _ = _random_state(model, 1, rng)
    q, v = q[0], v[0]
    dt, steps = 5e-4, 2000
    qs, vs = [q], [v]
    for _ in range(steps):
        q, v = _rk4_lie_step(model, data, q, v, dt)
        qs.append(q)
        vs.append(v)
    ke = kinetic_energy(model, np.array(qs), np.array(vs))
    drift = np.abs(ke - ke[0]).max() / ke[0]
    com = center_of_mass(model, np.array(qs), np.array(vs))
    print(f"body7 free flight 1 s, RKMK4 dt = 0.5 ms: KE {ke[0]:.3f} J, max relative drift {drift:.1e}; "
          f"CoM velocity drift {np.abs(com.velocity - com.velocity[0]).max():.1e} m/s")
    assert drift < 1e-8
    assert np.abs(com.velocity - com.velocity[0]).max() < 1e-8


def test_coordinates_against_pinocchio_difference():
    """v from world rates matches pin.difference of q over a step; a matches the derivative of v."""
    model = _model(body7)
    t = np.linspace(0.0, 1.0, 2001)
    dt = t[1] - t[0]
    nb = model.njoints - 1
    w = np.arange(1, nb + 1)
    ang = np.sin(np.outer(t, w) * 1.3) + 0.2 * w
    om = 1.3 * w * np.cos(np.outer(t, w) * 1.3)
    al = -(1.3 * w) ** 2 * np.sin(np.outer(t, w) * 1.3)
    root = np.column_stack([1.2 * t + 0.1 * np.sin(5 * t), 0.9 + 0.05 * np.cos(7 * t)])
    rv = np.column_stack([1.2 + 0.5 * np.cos(5 * t), -0.35 * np.sin(7 * t)])
    ra = np.column_stack([-2.5 * np.sin(5 * t), -2.45 * np.cos(7 * t)])
    q = segments_to_q(model, root, ang)
    v = segment_velocities_to_v(model, ang, rv, om)
    a = segment_accelerations_to_a(model, ang, rv, om, ra, al)
    fd = np.array([pin.difference(model, q[i - 1], q[i + 1]) / (2 * dt) for i in range(1, len(t) - 1)])
    err_v = np.abs(fd - v[1:-1]).max()
    err_a = np.abs(np.gradient(v, dt, axis=0)[1:-1] - a[1:-1]).max()
    root2, ang2 = q_to_segments(model, q)
    rv2, om2 = v_to_segment_velocities(model, q, v)
    print(f"coordinates: |v - pin.difference/2dt| {err_v:.1e}, |a - dv/dt| {err_a:.1e}")
    assert err_v < 1e-4 and err_a < 1e-3  # O(dt^2) differencing errors
    assert np.allclose(root2, root) and np.allclose(ang2, ang) and np.allclose(rv2, rv) and np.allclose(om2, om)
    # naive R^T d2p/dt2 (without the w x v term) is wrong: the test can tell
    assert np.abs(a[:, 0] - (np.cos(ang[:, 0]) * ra[:, 0] + np.sin(ang[:, 0]) * ra[:, 1])).max() > 0.1


def test_bad_input():
    model = _model(leg3)
    q, v, a = _random_state(model, 10, np.random.default_rng(5))
    with pytest.raises(InputShapeError, match="9 frames but q has 10"):
        inverse_dynamics(model, q, v[:9], a)
    with pytest.raises(InputShapeError, match="shape"):
        inverse_dynamics(model, q[:, :5], v, a)
    bad = a.copy()
    bad[[3, 7], 1] = np.nan
    with pytest.raises(InputShapeError, match=r"a has NaN .* frames 3, 7"):
        inverse_dynamics(model, q, v, bad)
    with pytest.raises(ModelError, match="'foot_x' does not exist"):
        inverse_dynamics(model, q, v, a, [ContactLoad("foot_x", np.ones((10, 2)), np.zeros((10, 2)))])
    with pytest.raises(InputShapeError, match="contact force has 8 frames"):
        inverse_dynamics(model, q, v, a, [ContactLoad("foot_r", np.ones((8, 2)), np.zeros((8, 2)))])
    cop = np.zeros((10, 2))
    cop[4] = np.nan
    with pytest.raises(InputShapeError, match="loaded frames 4"):
        inverse_dynamics(model, q, v, a, [ContactLoad("foot_r", np.ones((10, 2)), cop)])
    # NaN force with NaN CoP: unloaded, not an error
    force = np.ones((10, 2))
    force[4] = np.nan
    r = inverse_dynamics(model, q, v, a, [ContactLoad("foot_r", force, cop)])
    assert np.isfinite(r.moments).all()
    qn = q.copy()
    qn[2, 2] = 2.0
    with pytest.raises(InputShapeError, match="not a unit vector at frames 2"):
        inverse_dynamics(model, qn, v, a)


def test_derivatives_analytic():
    from gaitdyn.processing import differentiate

    t = np.linspace(0.0, 2.0, 2001)
    x = np.column_stack([np.sin(3 * t), t**2])
    for method, tol in (("central", 1e-4), ("spline", 1e-6)):
        d1, d2 = differentiate(x, t, method=method)
        e1 = np.abs(d1 - np.column_stack([3 * np.cos(3 * t), 2 * t])).max()
        e2 = np.abs(d2 - np.column_stack([-9 * np.sin(3 * t), 2 + 0 * t]))[2:-2].max()
        print(f"{method}: max error d/dt {e1:.1e}, d2/dt2 {e2:.1e}")
        assert e1 < tol * 10 and e2 < tol * 100
