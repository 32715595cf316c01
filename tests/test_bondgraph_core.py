"""The general bond-graph machinery: SCAP, derivative causality, state equations, DOT."""

import numpy as np
import pytest

from gaitdyn.bondgraph import (
    BondGraph,
    BondGraphError,
    FunctionModulus,
    MassMatrixEquations,
    StateEquations,
    TrigModulus,
    to_dot,
)


def _graph(elements, bonds):
    g = BondGraph()
    for kind, name, value in elements:
        g.add(kind, name, value)
    for a, b in bonds:
        g.connect(a, b)
    return g


def test_mass_spring_damper_state_equations_match_the_analytic_ode():
    m, k, b, F = 2.0, 3.0, 0.4, 1.5
    g = _graph([("Se", "F", None), ("1", "v", None), ("I", "m", m), ("C", "k", 1 / k), ("R", "b", b)],
               [("F", "v"), ("v", "m"), ("v", "k"), ("v", "b")])
    eq = StateEquations(g)
    assert eq.causality.integral == ["m", "k"] and eq.causality.derivative == []
    rng = np.random.default_rng(1)
    x = rng.normal(size=(50, 2))  # p, q
    dx = eq.derivative(x, np.full((50, 1), F))
    v = x[:, 0] / m
    np.testing.assert_allclose(dx[:, 0], F - k * x[:, 1] - b * v, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(dx[:, 1], v, rtol=1e-13)


def test_two_masses_on_one_rod_are_dependent_and_reduce_to_their_sum():
    g = _graph([("Se", "F", 6.0), ("1", "v", None), ("I", "m1", 1.0), ("I", "m2", 2.0)],
               [("F", "v"), ("v", "m1"), ("v", "m2")])
    c = g.assign_causality()
    assert c.integral == ["m1"] and c.derivative == ["m2"]
    with pytest.raises(BondGraphError, match="derivative causality"):
        StateEquations(g)
    g.generalized = ["v"]
    eq = MassMatrixEquations(g)
    assert eq.natural.derivative == ["m2"] and eq.causality.derivative == ["m1", "m2"]
    assert float(eq.mass_matrix([0.0])[0, 0]) == 3.0
    assert float(eq.accelerations([0.0], [1.0])[0]) == pytest.approx(2.0, rel=1e-15)


def test_two_effort_sources_on_a_zero_junction_are_a_causal_conflict():
    g = _graph([("Se", "a", 1.0), ("Se", "b", 2.0), ("0", "j", None), ("I", "m", 1.0)],
               [("a", "j"), ("b", "j"), ("j", "m")])
    with pytest.raises(BondGraphError, match="causal conflict"):
        g.assign_causality()


def test_malformed_graphs_are_refused_with_the_culprit_named():
    g = _graph([("I", "m", 1.0), ("1", "v", None)], [("m", "v")])
    with pytest.raises(BondGraphError, match="must point into"):
        g.assign_causality()
    with pytest.raises(BondGraphError, match="already exists"):
        g.add("I", "m", 2.0)
    with pytest.raises(BondGraphError, match="needs a Modulus"):
        g.add("MTF", "t", 2.0)


def test_a_function_modulus_gives_the_same_pendulum_as_the_trig_one():
    """Pendulum, CoM at l from the pin: (vx, vy) = l (cos th, sin th) dth/dt; -g l sin th / l^2."""
    l, m, g0 = 0.8, 3.0, 9.81

    def pendulum(mx, my):
        g = BondGraph()
        g.add("1", "w")
        g.generalized = ["w"]
        for c, mod in (("x", mx), ("y", my)):
            g.add("MTF", f"T{c}", mod)
            g.add("1", f"v{c}")
            g.add("I", f"m{c}", m)
            g.connect("w", f"T{c}")
            g.connect(f"T{c}", f"v{c}")
            g.connect(f"v{c}", f"m{c}")
        g.add("Se", "weight", -m * g0)
        g.connect("weight", "vy")
        return MassMatrixEquations(g)

    trig = pendulum(TrigModulus(l, 0.0, (1.0,)), TrigModulus(l, -np.pi / 2, (1.0,)))
    func = pendulum(FunctionModulus(lambda q: l * np.cos(q[..., 0]), lambda q: -l * np.sin(q)),
                    FunctionModulus(lambda q: l * np.sin(q[..., 0]), lambda q: l * np.cos(q)))
    q = np.linspace(-3, 3, 7)[:, None]
    u = np.linspace(-2, 2, 7)[:, None]
    np.testing.assert_allclose(trig.accelerations(q, u), -g0 / l * np.sin(q), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(func.accelerations(q, u), trig.accelerations(q, u), rtol=1e-13, atol=1e-13)


def test_dot_marks_causal_strokes_and_kinds():
    g = _graph([("Se", "F", 1.0), ("1", "v", None), ("I", "m", 2.0)], [("F", "v"), ("v", "m")])
    text = to_dot(g, causality=g.assign_causality(), title="mass")
    assert text.count('kind="Se"') == 1 and text.count('kind="1"') == 1
    # effort goes from the source into the junction, and from the junction into the mass (integral)
    assert text.count("arrowhead=lnormaltee") == 2
