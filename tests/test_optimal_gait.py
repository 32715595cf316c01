"""Tracking gait of gaitdyn.optimal: dynamic consistency against Pinocchio, periodicity, figures, CLI.

One tracking solve (1.80 m, 72.6 kg male at 1.3 m/s, Winter's stride) is shared by the module.
"""

import json
import re

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.cli import main
from gaitdyn.optimal.figures import gait_figures
from gaitdyn.optimal.tracking import solve_tracking, winter_reference
from gaitdyn.optimal.verify import consistency, forward_simulation, rnea_check
from gaitdyn.trajectory import Trajectory


@pytest.fixture(scope="session")
def reference():
    return winter_reference(shared_path("data", "winter", "WinterTableA1.txt"))


@pytest.fixture(scope="session")
def tracking(reference):
    return solve_tracking(segment_parameters(1.80, 72.6, "male"), 1.3, reference=reference)


@pytest.fixture(scope="session")
def figures(tracking, reference):
    return gait_figures(tracking, reference)


def test_winter_reference_is_the_tables_stride(reference):
    # Winter (2009) Table A.1: heel strikes at frames 28 and 97 at 69.9 Hz, toe-off at frame 70
    assert reference.stride_time == pytest.approx(69 / 69.953, abs=2e-3)
    assert reference.stance == pytest.approx(42 / 69)
    knee = -np.rad2deg(reference.angles["knee"])
    assert 55 < knee.max() < 70 and 65 < reference.percent[np.argmax(knee)] < 80  # swing peak ~ 72 %


def test_rnea_reproduces_the_solution_torques_at_the_nodes(tracking):
    err = rnea_check(tracking)
    assert err["tau_max_abs_Nm"] < 1e-6
    assert err["root_max_abs"] < 1e-6  # no residual force or moment on the pelvis


def test_aba_forward_simulation_follows_the_solution_for_0_2_s(tracking):
    sim = forward_simulation(tracking, 0.2)
    print(f"ABA driven by the solution's torques: max angle error {sim['max_angle_error_deg']:.2f} deg over 0.2 s")
    assert sim["max_angle_error_deg"] < 1.0
    assert consistency(tracking)["consistent"]  # what gaitdyn simulate reports: no warning at the default mesh


def test_resampled_gait_is_periodic_and_left_right_symmetric(tracking):
    rate = 200.0
    T, L = tracking.stride_time, tracking.stride_length
    first = tracking.resample(1, rate)
    # one stride later everything repeats, the pelvis one stride length ahead
    later = tracking.resample(1, rate, start=T)
    assert np.abs(later.s[:, 2:] - first.s[:, 2:]).max() < 1e-9
    assert np.abs(later.s[:, 0] - first.s[:, 0] - L).max() < 1e-9
    assert np.abs(later.tau - first.tau).max() < 1e-9
    # half a stride later the right leg does what the left did, and the right foot carries the left's load
    half = tracking.resample(1, rate, start=T / 2)
    tree = tracking.problem.tree
    for joint in ("hip", "knee", "ankle"):
        r, left = tree.segment_index(f"{joint}_r"), tree.segment_index(f"{joint}_l")
        assert np.abs(half.s[:, r] - first.s[:, left]).max() < 1e-9
    assert np.abs(half.foot_loads().force["r"] - first.foot_loads().force["l"]).max() < 1e-6


def test_fore_aft_zero_crossings_count_phases_beyond_the_floor():
    """A sign change counts only between excursions beyond ±floor (BW): a touchdown blip is no phase."""
    from gaitdyn.optimal.figures import _zero_crossings

    t = np.linspace(0.001, 0.999, 500)  # no sample exactly at zero force
    fx = -0.15 * np.sin(2 * np.pi * t)  # braking, then propulsion: one crossing at mid-stance
    assert _zero_crossings(fx, 0.01) == 1
    blip = fx.copy()
    blip[:6] = 0.003  # +0.3 % BW for the first samples at the heel's touchdown
    assert _zero_crossings(blip, 0.0) == 2 and _zero_crossings(blip, 0.01) == 1
    dip = fx.copy()
    dip[350:360] = -0.004  # propulsion that dips just below zero and rises again: within the floor
    assert _zero_crossings(dip, 0.0) == 3 and _zero_crossings(dip, 0.01) == 1
    three = fx.copy()
    three[350:360] = -0.05  # a braking spike within propulsion: two more crossings
    assert _zero_crossings(three, 0.01) == 3


def test_solution_stays_within_joint_limits_and_the_contact_deformation(figures):
    assert figures["within_limits"]
    assert figures["max_penetration_m"] <= 0.0105


def test_tracking_gait_figures_within_the_normative_ranges(figures):
    """The figures of issue 14 that the tracking gait meets (ranges from Winter 2009 and the issue)."""
    assert figures["rms_deg"]["hip"] <= 5.0 and figures["rms_deg"]["ankle"] <= 5.0
    assert figures["r"]["hip"] >= 0.9 and figures["r"]["knee"] >= 0.9
    p1, p2 = figures["vgrf_peaks_bw"]
    assert 1.05 <= p1 <= 1.3 and 1.05 <= p2 <= 1.3 and figures["vgrf_valley_bw"] <= 0.85
    m = figures["moment_peaks"]
    assert 0.3 <= m["knee_extensor"] <= 1.0 and 1.2 <= m["ankle_plantarflexor"] <= 1.8
    assert 55 <= figures["swing_knee_flexion_deg"] <= 70
    assert 0.1 <= figures["braking_bw"] <= 0.3 and 0.1 <= figures["propulsion_bw"] <= 0.3


def test_fore_aft_force_brakes_then_propels_with_one_zero_crossing(figures):
    """Braking, then propulsion (1 % BW floor). Without the heel points' braking constraint
    (``heel_brakes=False``) the heel lands with its forward velocity spent and slides back as it
    loads: a propulsive blip of 3 % BW for about 8 ms at touchdown, 2 zero crossings."""
    assert figures["fore_aft_zero_crossings"] == 1


@pytest.mark.xfail(strict=True, reason="measured: -0.64 N m/kg at 10 % (the band's floor there -0.29): the load "
                   "reaches 1.0 BW by 8 % while the forefoot is still off the ground (it lands at 12.7 %; Winter's "
                   "foot is flat from 14 %), on the heel point, which lies 6 cm behind the ankle with the sole flat; "
                   "a third contact point on the heel pad gave -0.54 to -0.67 (40 nodes)")
def test_the_ankle_dorsiflexor_moment_of_the_loading_response_is_in_the_normative_band(figures):
    """The ankle moment over 0-15 % of the cycle no more dorsiflexor than the mean - 2 SD of
    Schwartz et al. (2008, the band gaitdyn's plots draw; independent of Winter's tracked angles):
    normal loading responses have a brief dorsiflexor moment of about -0.1 N m/kg (Winter 2009)."""
    from gaitdyn.viz.normative import shipped
    from gaitdyn.viz.plots import read_normative

    band_pct, mean, sd = read_normative(shipped()["ankle plantarflexion"][0])
    pct = np.asarray(figures["percent"])
    early = pct <= 15.0
    ankle = np.asarray(figures["moment_curves"]["ankle_plantarflexion"])[early]
    floor = np.interp(pct[early], band_pct, mean - 2 * sd)
    worst = np.argmin(ankle - floor)
    print(f"\nankle moment in 0-15 %: {ankle.min():.2f} N m/kg; worst against the band at {pct[early][worst]:.1f} %: "
          f"{ankle[worst]:.2f} against a floor of {floor[worst]:.2f}")
    assert np.all(ankle >= floor)


def test_the_forefoot_lands_in_the_loading_response_and_the_heel_rises_in_terminal_stance(tracking):
    """Foot flat and heel off at normal times (Perry & Burnfield 2010: forefoot contact at about 8 %
    of the stride, heel rise at 30-40 %): the right forefoot carries 5 % of body weight by 15 % of
    the stride, and the heel keeps 5 % until at least 30 %."""
    from gaitdyn.optimal.figures import _stride_from_strike

    smp, _, win = _stride_from_strike(tracking, 500.0, 20.0)
    heel, forefoot = (smp.point_forces[win, tracking.nodes.frames.index(f), 1] / tracking.problem.weight
                      for f in ("heel_r", "mth_r"))
    pct = np.arange(heel.size) / heel.size * 100.0
    landed = pct[np.argmax(forefoot >= 0.05)]
    rise = pct[np.argmax((pct > 5) & (heel < 0.05))]
    print(f"\nforefoot loaded from {landed:.1f} %, heel unloaded from {rise:.1f} % of the stride")
    assert landed <= 15.0 and 30.0 <= rise <= 45.0


def test_tracking_gait_meets_the_remaining_figures(figures):
    """Stance, knee tracking, ankle shape and the hip extensor peak (issue 14's figures)."""
    print(f"\nstance {figures['stance_percent']:.1f} %, knee RMS {figures['rms_deg']['knee']:.1f} deg, ankle r "
          f"{figures['r']['ankle']:.3f}, hip extensor {figures['moment_peaks']['hip_extensor']:.2f} N m/kg")
    assert figures["rms_deg"]["knee"] <= 5.0 and figures["r"]["ankle"] >= 0.9
    assert 58 <= figures["stance_percent"] <= 64
    assert figures["moment_peaks"]["hip_extensor"] <= 1.2


def test_the_shipped_builtin_solution_is_what_the_code_solves(tracking):
    """gaitdyn/datasets/data holds the built-in subject's gait solved: solving again gives it back."""
    from gaitdyn.datasets.walking import BUILTIN, BUILTIN_KEY
    from gaitdyn.optimal.solution import WalkingSolution

    assert BUILTIN_KEY == (1.80, 72.6, "male", 1.3)  # the subject and speed of the ``tracking`` fixture
    shipped = WalkingSolution.load(BUILTIN)
    assert shipped.urdf == tracking.urdf
    assert shipped.stride_time == pytest.approx(tracking.stride_time, abs=1e-6)
    assert np.abs(shipped.nodes.s - tracking.nodes.s).max() < 1e-6
    assert np.abs(shipped.nodes.tau - tracking.nodes.tau).max() < 1e-3  # N m


def test_simulate_refuses_a_csv_reference_without_timing(tmp_path, capsys):
    csv = tmp_path / "ref.csv"
    csv.write_text("percent,hip_flexion_deg,knee_flexion_deg,ankle_dorsiflexion_deg\n0,20,5,0\n50,-10,10,10\n"
                   "75,10,60,-10\n100,20,5,0\n")
    code = main(["simulate", "--height", "1.8", "--mass", "72.6", "--sex", "male", "--speed", "1.3",
                 "--track", str(csv), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--stride-time" in err[0]
    assert not (tmp_path / "out").exists()


def test_simulate_writes_the_solution(tmp_path, capsys, reference):
    out = tmp_path / "walk"
    code = main(["simulate", "--height", "1.8", "--mass", "72.6", "--sex", "male", "--speed", "1.3",
                 "--track", "winter", "--nodes", "40", "-o", str(out)])  # one 40-node solve: the outputs, quickly
    captured = capsys.readouterr()
    text = captured.out
    assert code == 0
    assert "iter" in text and "objective" in text  # IPOPT's progress was printed
    assert re.search(r"tracking gait: Solve_Succeeded in \d+ iterations on 40 nodes, [\d.]+ s;", text)
    # 40 nodes do not resolve the contact: the ABA simulation driven by their torques leaves them by
    # about 16 deg within 0.2 s (README), which the console and summary.json say instead of keeping silent
    line = re.search(r"dynamic consistency \(Pinocchio\): RNEA reproduces the torques to (\S+) N m; ABA, driven by "
                     r"them, follows the angles within ([\d.]+) deg over 0.2 s\n", text)
    assert line and float(line[1]) < 1e-6 and float(line[2]) > 5.0
    warning = [w for w in captured.err.splitlines() if w.startswith("warning:")]
    assert len(warning) == 1 and f"leaves the solution by {float(line[2]):.1f} deg" in warning[0]
    assert "solve on more --nodes" in warning[0]
    names = {p.name for p in out.iterdir()}
    assert {"trajectory.npz", "torques.csv", "grf.csv", "angles.png", "moments.png", "grf.png", "replay.html",
            "summary.json"} <= names
    traj = Trajectory.load(out / "trajectory.npz")
    assert traj.q.shape[1] == 10 and set(traj.forces) == {"sole_r", "sole_l"}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["solver"]["status"] == "Solve_Succeeded"
    check = summary["consistency"]
    assert check["consistent"] is False and check["aba_max_angle_error_deg"] == pytest.approx(float(line[2]), abs=0.006)
    assert check["rnea_torque_max_abs_Nm"] < 1e-6 and check["rnea_root_max_abs"] < 1e-6
    header = (out / "grf.csv").read_text().splitlines()[0].split(",")
    assert header == ["time_s", "Fx_r_N", "Fy_r_N", "cop_x_r_m", "Fx_l_N", "Fy_l_N", "cop_x_l_m"]


def test_tracking_gait_against_an_independent_normative_set(figures):
    """The tracked stride is Winter's; the shipped Schwartz (2008) bands are another population's. The knee
    lies within their 2 SD over the whole cycle with the same shape; the hip has the same shape, lower by
    the pelvic tilt their Plug-in-Gait hip angle includes (gaitdyn.viz.normative)."""
    from gaitdyn.viz.normative import shipped
    from gaitdyn.viz.plots import read_normative

    out = {}
    for joint, key in (("hip", "hip flexion"), ("knee", "knee flexion"), ("ankle", "ankle dorsiflexion")):
        pct, mean, sd = read_normative(shipped()[key][0])
        mine = np.interp(pct, figures["percent"], figures["angles_deg"][joint])
        out[joint] = (np.corrcoef(mine, mean)[0, 1], np.mean(mine - mean), np.abs(mine - mean) <= 2 * sd)
    print("\nvs Schwartz (2008): " + ", ".join(f"{j} r {r:.3f} offset {o:+.1f} deg, {100 * w.mean():.0f} % within 2 SD"
                                            for j, (r, o, w) in out.items()))
    assert out["knee"][0] >= 0.9 and out["knee"][2].all()
    assert out["hip"][0] >= 0.9 and -15.0 <= out["hip"][1] <= -5.0


def test_a_faster_tracking_gait_takes_longer_strides_and_a_shorter_stance(reference, tracking, figures):
    """At 1.6 m/s the same subject's tracking gait converges and walks as faster walking does (Winter
    2009: stride length grows and the stance's share of the cycle shrinks with speed): a longer
    stride and a shorter stance than at 1.3 m/s (measured: 1.41 against 1.37 m, 57.2 against
    58.4 %), one fore-aft zero crossing, braking and propulsion of 0.1-0.3 BW (0.16, 0.20)."""
    from gaitdyn.optimal.figures import gait_figures

    sol = solve_tracking(segment_parameters(1.80, 72.6, "male"), 1.6, reference=reference)
    assert sol.stats["status"] == "Solve_Succeeded"
    fast = gait_figures(sol, reference)
    print(f"\n1.6 m/s: stance {fast['stance_percent']:.1f} % (1.3 m/s: {figures['stance_percent']:.1f}), stride "
          f"{sol.stride_length:.3f} m (1.3 m/s: {tracking.stride_length:.3f}), braking {fast['braking_bw']:.2f}, "
          f"propulsion {fast['propulsion_bw']:.2f} BW")
    assert fast["fore_aft_zero_crossings"] == 1
    assert 0.1 <= fast["braking_bw"] <= 0.3 and 0.1 <= fast["propulsion_bw"] <= 0.3
    assert sol.stride_length > tracking.stride_length and fast["stance_percent"] < figures["stance_percent"]
