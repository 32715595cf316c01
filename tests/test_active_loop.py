"""Closing the loop on a real trial: ID torques drive body5 and body7 back along the record."""

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.active.recorded import recorded_cycle
from gaitdyn.active.simulate import body7_torques, simulate_body5, simulate_body7
from gaitdyn.dynamics import forward_dynamics

TRIAL = ("data", "c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d")


@pytest.fixture(scope="module")
def gait():
    return recorded_cycle(shared_path(*TRIAL))


def test_body7_inputs_reproduce_the_record(gait):
    t = np.linspace(gait.t_start, gait.t_end, 9)
    q, v, a, tau = body7_torques(gait, t)
    assert np.abs(forward_dynamics(gait.model, q, v, tau, gait.contacts(t)) - a).max() < 1e-8


@pytest.mark.parametrize("simulate", [simulate_body5, simulate_body7])
def test_open_loop_tracks_first_200_ms(gait, simulate):
    tr = simulate(gait, t_end=gait.t_start + 0.2)
    print(f"{simulate.__name__} open loop, first 0.2 s: RMS {tr.rms_deg():.2e} deg, max {tr.max_deg():.2e} deg")
    assert tr.rms_deg() < 1.0


@pytest.mark.parametrize("simulate", [simulate_body5, simulate_body7])
def test_closed_loop_tracks_whole_cycle(gait, simulate):
    open_loop = simulate(gait)
    tr = simulate(gait, feedback=(5.0, 1.0))
    print(f"{simulate.__name__} over the cycle ({gait.t_end - gait.t_start:.3f} s): open loop RMS "
          f"{open_loop.rms_deg():.3g} deg (max {open_loop.max_deg():.3g}, error > 1 deg after "
          f"{open_loop.time_to(1.0):.3f} s); closed loop RMS {tr.rms_deg():.2e} deg "
          f"(max {tr.max_deg():.2e}), feedback/ID torque RMS {tr.feedback_ratio:.1e}")
    assert tr.rms_deg() < 2.0
    assert tr.feedback_ratio < 0.05  # a small term
