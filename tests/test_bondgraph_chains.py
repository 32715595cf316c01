"""The bond graphs of the seed's 3-link leg and 7-link body against Pinocchio and a CasADi Lagrangian.

Run with ``-s`` to see the figures (errors, drift, counts).
"""

import shutil

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.bondgraph import body7_graph, leg3_graph, render, to_dot
from gaitdyn.models import body7, leg3, load

P = segment_parameters(1.741, 73.0)
N = 1000


def pinned_leg3_model():
    """leg3 with its planar root replaced by a hinge at the hip: the swing leg (3 DOF)."""
    urdf = leg3(P).replace('name="root" type="planar"', 'name="root" type="revolute"')
    hinge = '<child link="thigh_r" />\n    <origin xyz="0.0 0.0 0.0" rpy="0 0 0" />\n    <axis xyz="0.0 0.0 1.0" />'
    assert hinge in urdf
    urdf = urdf.replace(hinge, hinge + '\n    <limit lower="-100" upper="100" effort="1000" velocity="100" />')
    model = load(urdf).model
    assert model.nq == model.nv == 3
    return model


CASES = {
    "leg3_pinned": (lambda: leg3_graph(P), pinned_leg3_model),
    "leg3_floating": (lambda: leg3_graph(P, base="floating"), lambda: load(leg3(P)).model),
    "body7": (lambda: body7_graph(P), lambda: load(body7(P)).model),
}


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    make_chain, make_model = CASES[request.param]
    return request.param, make_chain(), make_model()


def random_states(chain, model, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (N, chain.nq))
    u = rng.uniform(-5.0, 5.0, (N, chain.nq))
    tau = rng.uniform(-50.0, 50.0, (N, model.nv))
    if chain.floating:
        q[:, :2] = rng.uniform(-1.0, 1.0, (N, 2))
        tau[:, :2] *= 10.0  # root forces
    return q, u, tau


def test_accelerations_match_pinocchio_aba(case):
    name, chain, model = case
    data = model.createData()
    q, u, tau = random_states(chain, model)
    du = chain.equations.accelerations(q, u, chain.inputs_from_pinocchio(model, q, tau))
    a_bg = chain.accelerations_to_pinocchio(model, q, u, du)
    q_pin, v_pin = chain.to_pinocchio(model, q, u)
    a_pin = np.array([pin.aba(model, data, q_pin[i], v_pin[i], tau[i]) for i in range(N)])
    err = np.abs(a_bg - a_pin).max(axis=1)
    scale = 1.0 + np.abs(a_pin).max(axis=1)
    print(f"\n{name}: nv={model.nv}, {N} states, max |a_bg - a_aba| = {err.max():.2e} "
          f"(max |a| {np.abs(a_pin).max():.3g}), max relative {np.max(err / scale):.2e}")
    assert np.all(err <= 1e-9 * scale)
    # and the round trip of the coordinate maps
    q2, u2 = chain.from_pinocchio(model, q_pin, v_pin)
    np.testing.assert_allclose(np.cos(q2 - q), 1.0, atol=1e-12)
    np.testing.assert_allclose(u2, u, atol=1e-12)


def test_geometry_matches_pinocchio_com_positions_velocities_and_masses(case):
    """T_ik(q) (read off the graph's flows) times u is each CoM's velocity as Pinocchio has it."""
    name, chain, model = case
    data = model.createData()
    q, u, _ = random_states(chain, model, seed=1)
    q, u = q[:50], u[:50]
    T = chain.kinematic_transform(q)
    v_bg = np.einsum("brk,bk->br", T, u).reshape(50, len(chain.segments), 3)
    com = chain.com_positions(q)
    q_pin, v_pin = chain.to_pinocchio(model, q, u)
    for i in range(50):
        pin.forwardKinematics(model, data, q_pin[i], v_pin[i])
        pin.updateFramePlacements(model, data)
        for k, seg in enumerate(chain.segments):
            fid = model.getFrameId(f"{seg.name}_com")
            v = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(v_bg[i, k], [v.linear[0], v.linear[1], v.angular[2]], atol=1e-12)
            np.testing.assert_allclose(com[i, k], data.oMf[fid].translation[:2], atol=1e-12)
    for seg in chain.segments:  # the I elements carry the URDF's inertial numbers
        inertia = model.inertias[model.frames[model.getFrameId(seg.name)].parentJoint]
        els = chain.graph.elements
        assert els[f"I_vx_{seg.name}"].value == els[f"I_vy_{seg.name}"].value == pytest.approx(inertia.mass, 1e-12)
        assert els[f"I_w_{seg.name}"].value == pytest.approx(inertia.inertia[2, 2], 1e-12)
        np.testing.assert_allclose(seg.com, inertia.lever[:2], atol=1e-12)


def test_junction_powers_vanish_and_stored_energy_is_pinocchio_kinetic_energy(case):
    name, chain, model = case
    data = model.createData()
    eq = chain.equations
    q, u, tau = random_states(chain, model, seed=2)
    inputs = chain.inputs_from_pinocchio(model, q, tau)
    du = eq.accelerations(q, u, inputs)
    efforts, flows, residual = eq.bond_variables(q, u, du, inputs)
    powers = eq.junction_powers(efforts, flows)
    scale = np.abs(efforts * flows).max(axis=1)
    worst = max(np.max(np.abs(p) / scale) for p in powers.values())
    gen = max(np.max(np.abs(powers[j]) / scale) for j in chain.graph.generalized)
    # power balance of the whole graph: what the sources deliver is what the inertias store
    g = chain.graph
    p_in = sum(efforts[:, g.port_bond(n)] * flows[:, g.port_bond(n)] for n in g.of_kind("Se"))
    p_I = sum(efforts[:, g.port_bond(n)] * flows[:, g.port_bond(n)] for n in g.of_kind("I"))
    q_pin, v_pin = chain.to_pinocchio(model, q, u)
    ke_pin = np.array([pin.computeKineticEnergy(model, data, q_pin[i], v_pin[i]) for i in range(N)])
    ke_bg = eq.stored_energy(q, u)
    rel_ke = np.max(np.abs(ke_bg - ke_pin) / ke_pin)
    print(f"\n{name}: {len(powers)} junctions, max |sum e f| / max|e f| = {worst:.1e} "
          f"(generalized junctions {gen:.1e}); max |P_sources - P_I| / max|e f| = "
          f"{np.max(np.abs(p_in - p_I) / scale):.1e}; max rel |E_I - KE_pin| = {rel_ke:.1e}")
    assert worst < 1e-12 and np.all(np.abs(p_in - p_I) <= 1e-12 * scale)
    assert np.all(np.abs(residual) <= 1e-9 * (1 + np.abs(efforts).max(axis=1, keepdims=True)))
    assert rel_ke < 1e-12


def test_scap_finds_the_dependent_inertias(case):
    """Rigid segments: of the 3 inertias per segment only nq are independent (integral)."""
    name, chain, model = case
    natural = chain.equations.natural
    n_I = 3 * len(chain.segments)
    print(f"\n{name}: SCAP integral {len(natural.integral)}, derivative {len(natural.derivative)}")
    assert len(natural.integral) == model.nv and len(natural.derivative) == n_I - model.nv
    assert chain.equations.causality.derivative == chain.graph.of_kind("I")  # all, with u imposed


def casadi_lagrangian(floating: bool):
    """Euler-Lagrange for leg3 in Pinocchio's relative angles (root x, y in the world frame),
    written from the segment table alone: returns f(q, qd, tau) -> qdd."""
    th, sh, ft = P["thigh"], P["shank"], P["foot"]
    n = 5 if floating else 3
    q, qd, tau = ca.SX.sym("q", n), ca.SX.sym("qd", n), ca.SX.sym("tau", n)
    x0 = ca.vertcat(q[0], q[1]) if floating else ca.DM.zeros(2)
    a = q[n - 3:]
    phi = [a[0], a[0] + a[1], a[0] + a[1] + a[2]]

    def rot(angle, r):
        return ca.vertcat(ca.cos(angle) * r[0] - ca.sin(angle) * r[1], ca.sin(angle) * r[0] + ca.cos(angle) * r[1])

    knee = x0 + rot(phi[0], (0.0, -th.length))
    ankle = knee + rot(phi[1], (0.0, -sh.length))
    coms = [x0 + rot(phi[0], (0.0, -th.com)), knee + rot(phi[1], (0.0, -sh.com)),
            ankle + rot(phi[2], (ft.com - ft.ankle_from_heel, -ft.ankle_height))]
    T = V = 0
    for seg, c, angle in zip((th, sh, ft), coms, phi, strict=True):
        v = ca.jtimes(c, q, qd)
        w = ca.jtimes(angle, q, qd)
        T += 0.5 * seg.mass * ca.dot(v, v) + 0.5 * seg.izz * w**2
        V += seg.mass * 9.80665 * c[1]
    L = T - V
    dL_dqd = ca.gradient(L, qd)
    M = ca.jacobian(dL_dqd, qd)
    rhs = tau + ca.gradient(L, q) - ca.jacobian(dL_dqd, q) @ qd
    return ca.Function("qdd", [q, qd, tau], [ca.solve(M, rhs)])


@pytest.mark.parametrize("floating", [False, True])
def test_leg3_matches_an_independent_casadi_lagrangian(floating):
    chain = leg3_graph(P, base="floating" if floating else "pinned")
    n = chain.nq
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, (N, n))
    u = rng.uniform(-5.0, 5.0, (N, n))
    tau = rng.uniform(-50.0, 50.0, (N, n))  # generalized forces of the Lagrangian's coordinates
    A = np.tril(np.ones((3, 3)))  # absolute angles = A @ relative angles
    rel = lambda x: np.concatenate([x[:, : n - 3], x[:, n - 3:] @ np.linalg.inv(A).T], 1)  # noqa: E731
    absolute = lambda x: np.concatenate([x[:, : n - 3], x[:, n - 3:] @ A.T], 1)  # noqa: E731
    # relative coordinates: generalized forces map to the graph's world forces and joint torques as is
    qdd = np.array(casadi_lagrangian(floating).map(N)(rel(q).T, rel(u).T, tau.T)).T
    du = chain.equations.accelerations(q, u, tau)
    err = np.abs(rel(du) - qdd).max(axis=1)
    scale = 1.0 + np.abs(qdd).max(axis=1)
    print(f"\nleg3 {'floating' if floating else 'pinned'}: max |qdd_bg - qdd_lagrangian| = {err.max():.2e}, "
          f"relative {np.max(err / scale):.2e}")
    assert np.all(err <= 1e-9 * scale)
    assert absolute(rel(q)) == pytest.approx(q)


def test_free_swing_conserves_energy_and_follows_pinocchio():
    chain, model = leg3_graph(P), pinned_leg3_model()
    data = model.createData()
    zero = np.zeros(3)
    x0 = np.array([0.6, 0.2, 0.1, 1.0, -2.0, 0.5])  # absolute angles (rad), rates (rad/s)
    t_eval = np.linspace(0.0, 2.0, 201)
    opts = dict(method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t_eval)
    bg = solve_ivp(chain.equations.rhs, (0.0, 2.0), x0, args=(zero,), **opts)
    q0, v0 = chain.to_pinocchio(model, x0[:3], x0[3:])

    def aba(t, x):
        return np.concatenate([x[3:], pin.aba(model, data, x[:3], x[3:], zero)])

    ref = solve_ivp(aba, (0.0, 2.0), np.concatenate([q0, v0]), **opts)
    assert bg.success and ref.success
    q_bg, _ = chain.to_pinocchio(model, bg.y[:3].T, bg.y[3:].T)
    dev = np.abs(q_bg - ref.y[:3].T).max()
    E = chain.energy(bg.y[:3].T, bg.y[3:].T)
    drift = np.abs(E - E[0]).max() / abs(E[0])
    ke_max = chain.equations.stored_energy(bg.y[:3].T, bg.y[3:].T).max()
    print(f"\nfree swing 2 s (DOP853 1e-12): E0 = {E[0]:.4f} J, max |E - E0| / |E0| = {drift:.1e} "
          f"(/ max KE {np.abs(E - E[0]).max() / ke_max:.1e}), max |q_bg - q_aba| = {dev:.1e} rad, "
          f"nfev {bg.nfev} vs {ref.nfev}")
    assert drift < 1e-8 and dev < 1e-6


def test_dot_export_of_the_pinned_leg_has_the_expected_elements(tmp_path):
    """Counts from the structure of Fig. 6 / eq. 10 (3 segments, hinge at the hip):

    - I: 3 per segment (mass in x, mass in y, Izz): 9;
    - Se: 3 weights (on the CoM y-velocity junctions) + 3 joint torques (hip, knee, ankle): 6;
    - MTF: one per non-constant entry of T_ik(q), eq. 10: a CoM velocity component of segment i
      depends on the angle of i and of every segment above it: 2 x (1 + 2 + 3) = 12;
    - 0-junctions: one per CoM velocity component (sums its row of T_ik u): 6, and one per joint
      between segments (relative rate = child - parent: knee, ankle): 2; total 8;
    - 1-junctions: 3 segment angular rates (the generalized flows), 6 CoM velocity components,
      2 relative joint rates (knee, ankle; the hip's is the thigh's own rate): 11.
    """
    chain = leg3_graph(P)
    text = to_dot(chain.graph, causality=chain.equations.natural, title="leg3 (pinned at the hip)")
    counts = {k: text.count(f'kind="{k}"') for k in ("I", "Se", "MTF", "0", "1")}
    print(f"\nleg3 pinned DOT: {counts}, bonds {text.count('->')}")
    assert counts == {"I": 9, "Se": 6, "MTF": 12, "0": 8, "1": 11}
    floating = leg3_graph(P, base="floating").graph.counts()
    # floating: + the two world-velocity junctions 1_xdot, 1_ydot and their forces
    assert (floating["I"], floating["Se"], floating["MTF"], floating["0"], floating["1"]) == (9, 8, 12, 8, 13)
    if shutil.which("dot"):
        png = render(chain.graph, tmp_path / "leg3.png", causality=chain.equations.natural)
        assert png.stat().st_size > 1000
        print(f"rendered {png} ({png.stat().st_size} bytes)")
