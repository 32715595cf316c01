"""The pinned 5-DOF body: D, H, G in absolute angles against an independent evaluation."""

import numpy as np
import pytest

from gaitdyn.active.body5 import PinnedBody5, absolute_matrix, projected_dynamics, switch_support
from gaitdyn.anthropometry import segment_parameters
from gaitdyn.models import body5, load


@pytest.fixture(scope="module")
def body5_model():
    return load(body5(segment_parameters(1.75, 72.0))).model


@pytest.mark.parametrize("stance", ["r", "l"])
def test_dhg_match_floating_body5_with_pinned_ankle(body5_model, stance):
    sys5 = PinnedBody5(body5_model, stance)
    rng = np.random.default_rng(7)
    for _ in range(10):
        phi, w = rng.uniform(-1.2, 1.2, 5), rng.uniform(-4, 4, 5)
        D, H, G = sys5.dynamics(phi, w)
        D2, H2, G2 = projected_dynamics(sys5, phi, w)
        assert np.abs(D - D2).max() < 1e-10
        assert np.abs(H - H2).max() < 1e-10
        assert np.abs(G - G2).max() < 1e-10
        assert np.array_equal(D, D.T)
        assert np.linalg.eigvalsh(D).min() > 0


def test_mapping_and_equations_close(body5_model):
    sys5 = PinnedBody5(body5_model, "r")
    A = absolute_matrix()
    assert np.allclose(np.linalg.inv(A), np.eye(5) - np.eye(5, k=-1))
    rng = np.random.default_rng(1)
    phi, w, al = rng.normal(size=(3, 5))
    T = sys5.inverse(phi, w, al)[0]
    D, H, G = sys5.dynamics(phi, w)
    assert np.allclose(D @ al + H + G, T, atol=1e-10)  # eq. 11
    assert np.allclose(sys5.forward(phi, w, T), al, atol=1e-9)  # ABA inverts RNEA
    # the pinned chain's link frames turn by the absolute angles
    assert np.allclose(sys5.to_absolute(sys5.to_relative(phi)), phi)


def test_support_switch_relabels_the_same_posture(body5_model):
    right, left = PinnedBody5(body5_model, "r"), PinnedBody5(body5_model, "l")
    angles = np.array([[0.05, 0.4, -0.2, -0.3, -0.35]])  # hat, thigh_l, shank_l, thigh_r, shank_r
    pr = right.positions(right.phi_from_body5(angles))
    new_pivot = pr["swing_ankle"]
    phi_l = switch_support(right.phi_from_body5(angles))
    assert np.allclose(phi_l, left.phi_from_body5(angles))
    pl = left.positions(phi_l, pivot=new_pivot[0])
    assert np.allclose(pl["mid_hip"], pr["mid_hip"], atol=1e-12)
    assert np.allclose(pl["swing_ankle"], pr["stance_ankle"], atol=1e-12)
