"""Periodic gaits against the published anchors (Garcia 1998, Goswami 1998, Hsu Chen 2007)."""

import numpy as np
import pytest

from gaitdyn.errors import ConvergenceError
from gaitdyn.passive import compass_walker, find_gait, kneed_walker, map_jacobian_fd, simplest_walker
from gaitdyn.passive.continuation import bifurcation_diagram, continue_in_slope
from gaitdyn.passive.replay import swing_clearance, walk


@pytest.fixture(scope="module")
def simplest():
    return simplest_walker()


@pytest.fixture(scope="module")
def compass():
    return compass_walker()


def test_simplest_long_period_gait(simplest):
    g = find_gait(simplest, 0.009)
    th, thd = g.state[0], g.state[2]
    ev = g.eigenvalues[:2]
    print(f"simplest 0.009: theta*={th:.10f} thetadot*={thd:.10f} tau={g.period:.6f} eig={ev}")
    assert th == pytest.approx(0.2003109005, abs=1e-8)
    assert thd == pytest.approx(-0.1998324730, abs=1e-8)
    assert g.period == pytest.approx(3.88246, abs=1e-4)
    assert g.state[3] == pytest.approx(-0.0158230, abs=1e-6)
    ev = ev[np.argsort(ev.imag)]
    assert np.abs(ev - np.array([-0.191 - 0.556j, -0.191 + 0.556j])).max() < 2e-3
    assert g.stable


def test_simplest_short_period_gait_unstable(simplest):
    g = find_gait(simplest, 0.009, simplest.guess(0.009, short=True), phase_times=[3.1])
    print(f"short gait: theta*={g.state[0]:.9f} tau={g.period:.5f} eig={g.eigenvalues[:2]}")
    assert g.state[0] == pytest.approx(0.193937370, abs=1e-8)
    assert g.period == pytest.approx(3.09611, abs=1e-4)
    assert not g.stable and g.spectral_radius == pytest.approx(4.00, abs=0.01)


def test_jacobian_with_event_time_matches_finite_differences(simplest, compass):
    for w, s in ((simplest, 0.009), (compass, 0.05)):
        g = find_gait(w, s)
        fd = map_jacobian_fd(g)
        err = np.abs(fd - g.jacobian).max()
        print(f"{w.name}: |J_casadi - J_fd| = {err:.1e}")
        assert err < 1e-6


def test_simplest_period_doubling(simplest):
    c = continue_in_slope(simplest, np.linspace(0.002, 0.0175, 40))
    print(f"period doubling at gamma = {c.period_doubling:.6f}")
    assert c.period_doubling == pytest.approx(0.0151, abs=2e-4)
    assert all(g.stable for g, s in zip(c.gaits, c.slopes, strict=True) if s < c.period_doubling)
    assert not any(g.stable for g, s in zip(c.gaits, c.slopes, strict=True) if s > c.period_doubling)


def test_bifurcation_period_two_and_four(simplest):
    d = bifurcation_diagram(simplest, [0.014, 0.016, 0.0179], transient=400, record=8)
    n = [len(set(np.round(d.period[:, j], 6))) for j in range(3)]
    print("distinct periods at 0.014, 0.016, 0.0179:", n)
    assert n == [1, 2, 4]


def test_compass_goswami(compass):
    gam = np.deg2rad(3.0)
    g = find_gait(compass, gam)
    pub = np.array(g.published()["state"])
    print("compass 3 deg post-impact", pub, "period", g.period, "eig", g.eigenvalues)
    assert np.abs(pub - [-0.3234, 0.2187, -0.3772, -1.0918]).max() < 1e-4
    assert g.stable
    ph = compass.phases[0]
    x_pre = g.pre_impact[0]
    T_pre, _ = ph.energy(x_pre, gam)
    T_post, _ = ph.energy(ph.impact(x_pre, gam), gam)
    lost = float(T_pre - T_post)
    gained = compass.total_mass * compass.g * g.step_length * np.sin(gam)
    print(f"KE lost at impact {lost:.12f} J, PE gained per step {gained:.12f} J")
    assert lost == pytest.approx(gained, abs=1e-9)


def test_kneed_walker_stable_with_knee_strike_first():
    w = kneed_walker()
    g = find_gait(w, 0.05036852)
    print("kneed", g.published()["state"], "phases", g.phase_times, "eig", g.eigenvalues[:3])
    assert g.stable
    assert g.phase_times[0] > 0 and g.phase_times[1] > 0  # knee strike ends phase 1, before heel strike
    c = swing_clearance(g)
    print(f"kneed min clearance after knee strike {c.min_after_knee_strike:.5f} m")
    assert c.positive_after_knee_strike and c.min_after_knee_strike > 0
    traj = walk(g, 2)
    assert traj.q.shape[1] == 7 and traj.slope == pytest.approx(0.05036852)


def test_no_gait_is_a_clear_error(simplest, compass):
    with pytest.raises(ConvergenceError, match="no periodic gait found near this guess.*last residual"):
        find_gait(simplest, 0.05)
    with pytest.raises(ConvergenceError, match="no periodic gait found near this guess"):
        find_gait(compass, np.deg2rad(30))


def test_walker_without_replay_model_is_refused(compass):
    import dataclasses

    from gaitdyn.errors import ModelError

    bare = dataclasses.replace(compass, floating_model=None)
    with pytest.raises(ModelError, match="the compass walker has no replay model"):
        walk(find_gait(bare, 0.05), 1)
