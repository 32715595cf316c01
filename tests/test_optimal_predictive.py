"""The predictive (minimum-effort) gait of gaitdyn.optimal at 1.3 m/s: what issue 14 asks of it.

The generic guess is solved once for the 1.80 m, 72.6 kg male (``reference_start``: 40 nodes, the
weights continued) and shared by the module's gaits, which continue it (his at 1.3 m/s refined to
80 and 100 nodes); no normative data (no file from ``../shared`` is needed).
"""

import dataclasses

import numpy as np
import pytest
from scipy.signal import find_peaks

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.errors import ModelError
from gaitdyn.optimal.figures import _stride_from_strike, gait_figures
from gaitdyn.optimal.predictive import REGULARISATION, reference_start, solve_predictive
from gaitdyn.optimal.solving import solve_chain
from gaitdyn.optimal.verify import forward_simulation, rnea_check


@pytest.fixture(scope="module")
def start():
    return reference_start()


@pytest.fixture(scope="module")
def predicted(start):
    return solve_predictive(segment_parameters(1.80, 72.6, "male"), 1.3, start=start)


@pytest.fixture(scope="module")
def slow_and_fast(start):
    params = segment_parameters(1.80, 72.6, "male")
    return solve_predictive(params, 1.0, start=start), solve_predictive(params, 1.6, start=start)


def _solves(sol) -> list[tuple[int, float, float]]:
    """(nodes, speed, slip weight) of every solve that led to ``sol``, first to last."""
    return [(s.get("n_nodes", sol.problem.n_nodes), round(s["speed"], 3), round(s["regularisation"]["slipping"], 4))
            for s in solve_chain(sol.stats)]


def test_the_predictive_gait_converges_at_1_0_and_1_6_m_s_and_strides_lengthen_with_speed(predicted, slow_and_fast):
    """Issue 14: 1.0, 1.3 and 1.6 m/s from the same generic guess (solved at 1.3 m/s, continued in
    the regularisers' weights and then in speed on 40 nodes, and refined to 80 and 100), each
    dynamically consistent (RNEA at the nodes, ABA over 0.2 s); as in human walking (Winter 2009,
    ch. 5), a faster gait takes longer strides and spends a smaller share of its cycle in stance."""
    slow, fast = slow_and_fast
    start = [(40, 1.3, 1.0), (40, 1.3, 0.1), (40, 1.3, 0.01)]
    assert _solves(slow) == [*start, (40, 1.2, 0.01), (40, 1.1, 0.01), (40, 1.0, 0.01), (80, 1.0, 0.01),
                             (100, 1.0, 0.01)]
    assert _solves(fast) == [*start, (40, 1.4, 0.01), (40, 1.5, 0.01), (40, 1.6, 0.01), (80, 1.6, 0.01),
                             (100, 1.6, 0.01)]
    assert _solves(predicted) == [*start, (80, 1.3, 0.01), (100, 1.3, 0.01)]
    gaits = (slow, predicted, fast)
    strides = [g.stride_length for g in gaits]
    stances = [gait_figures(g)["stance_percent"] for g in gaits]
    print(f"\nstrides {np.round(strides, 3)} m, stance {np.round(stances, 1)} % at 1.0, 1.3, 1.6 m/s")
    assert strides[0] < strides[1] < strides[2]
    assert stances[0] > stances[1] > stances[2]
    for g in (slow, fast):
        assert g.stats["status"] == "Solve_Succeeded"
        assert rnea_check(g)["tau_max_abs_Nm"] < 1e-6
        assert forward_simulation(g, 0.2)["max_angle_error_deg"] < 1.0


def test_the_predictive_gait_converges_for_a_1_65_m_60_kg_female_at_1_1_m_s(start):
    """Another subject's gait is continued from the reference subject's (issue 14's 1.80 m, 72.6 kg
    male, the one the generic guess is solved for) in four equal steps of the body parameters at
    1.3 m/s, then in speed: from the guess directly her solve stopped at an "acceptable" point after
    563 iterations. Her gait is dynamically consistent (RNEA at the nodes, ABA over 0.2 s) and
    spends a normal share of its cycle in stance (Winter 2009: about 60-64 % at 1.1 m/s)."""
    female = solve_predictive(segment_parameters(1.65, 60.0, "female"), 1.1, start=start)
    chain = [(s.get("n_nodes", 100), round(s["speed"], 3), s["subject_fraction"]) for s in solve_chain(female.stats)]
    assert chain == [(40, 1.3, 0.0), (40, 1.3, 0.0), (40, 1.3, 0.0), (40, 1.3, 0.25), (40, 1.3, 0.5), (40, 1.3, 0.75),
                     (40, 1.3, 1.0), (40, 1.2, 1.0), (40, 1.1, 1.0), (80, 1.1, 1.0), (100, 1.1, 1.0)]
    assert female.problem.mass == pytest.approx(60.0, rel=1e-9)
    assert rnea_check(female)["tau_max_abs_Nm"] < 1e-6
    assert forward_simulation(female, 0.2)["max_angle_error_deg"] < 1.0
    assert 58.0 <= gait_figures(female)["stance_percent"] <= 66.0


def test_a_subject_step_that_does_not_converge_is_halved(start, capsys):
    """The 1.90 m, 85 kg male is two subject steps from the reference: the first (half way) does
    not converge, and is solved in two quarter steps instead; the failed attempt is announced,
    and the chain holds only the solves that converged (40 nodes only, at 1.3 m/s: no speed steps)."""
    sol = solve_predictive(segment_parameters(1.90, 85.0, "male"), 1.3, n_nodes=40, coarse=None, start=start,
                           verbose=True)
    out = capsys.readouterr().out
    assert [s["subject_fraction"] for s in solve_chain(sol.stats)] == [0.0, 0.0, 0.0, 0.25, 0.5, 0.75, 1.0]
    assert "predictive gait of a subject 50 % of the way from the 1.8 m, 72.6 kg male at 1.3 m/s" in out
    assert out.count("; halving the subject step\n") == 1
    assert sol.problem.mass == pytest.approx(85.0, rel=1e-9) and rnea_check(sol)["tau_max_abs_Nm"] < 1e-6


def test_a_start_that_is_not_the_continuations_is_refused(start):
    """A start on another mesh, or solved with other weights, would silently begin the continuation
    somewhere else: refused, naming what does not match, before anything is solved."""
    params = segment_parameters(1.65, 60.0, "female")
    with pytest.raises(ModelError, match="it lacks 60 nodes;"):
        solve_predictive(params, 1.1, n_nodes=60, coarse=None, start=start)
    other = dataclasses.replace(REGULARISATION, slipping=0.1)
    with pytest.raises(ModelError, match=r"it lacks the weights \(torque rate 0.1, force rate 0.04, slipping 0.1\)"):
        solve_predictive(params, 1.1, regularisation=other, start=start)


def test_rnea_reproduces_the_predicted_torques_at_the_nodes(predicted):
    err = rnea_check(predicted)
    assert err["tau_max_abs_Nm"] < 1e-6
    assert err["root_max_abs"] < 1e-6  # no residual force or moment on the pelvis


def _stance_vgrf(sol) -> np.ndarray:
    """The right foot's vertical GRF over its stance from heel strike, BW (500 Hz)."""
    _, loads, win = _stride_from_strike(sol, 500.0, 20.0)
    fy = loads.force["r"][win, 1] / sol.problem.weight
    return fy[:np.flatnonzero(fy < 20.0 / sol.problem.weight)[0]]


def _peaks(stance: np.ndarray) -> np.ndarray:
    """Local maxima that stand out 0.05 BW from the curve around them (scipy's prominence)."""
    peaks, props = find_peaks(stance, prominence=0.05)
    print(f"\nvGRF peaks {np.round(stance[peaks], 3)} BW at {np.round(100 * peaks / stance.size, 1)} % of stance, "
          f"prominences {np.round(props['prominences'], 3)}")
    return peaks


def test_the_swing_knee_flexes_at_least_40_degrees(predicted):
    figures = gait_figures(predicted)
    print(f"\nswing knee {figures['swing_knee_flexion_deg']:.1f} deg")
    assert figures["swing_knee_flexion_deg"] >= 40.0


def test_gait_figures_count_the_vgrf_peaks_that_find_peaks_finds(predicted):
    """gait_figures' peaks (each half of stance's largest value, NaN at the halves' boundary) against
    scipy's peak finder on the same curve: as many peaks, at the same heights."""
    peaks = _peaks(stance := _stance_vgrf(predicted))
    reported = [p for p in gait_figures(predicted)["vgrf_peaks_bw"] if np.isfinite(p)]
    assert len(reported) == len(peaks) >= 1
    assert np.allclose(sorted(reported), sorted(stance[peaks]), atol=1e-9)


def test_the_vertical_grf_has_two_peaks(predicted):
    """Issue 14 at 1.3 m/s: the right foot's vertical GRF has two peaks in stance, one in each half,
    with a valley between them lower than both (the loading-response and push-off peaks of normal
    walking, Winter 2009, ch. 5), and the stance is on the ground for a normal share of the cycle."""
    stance = _stance_vgrf(predicted)
    peaks = _peaks(stance)
    assert len(peaks) == 2
    assert peaks[0] < stance.size / 2 < peaks[1]
    assert stance[peaks[0]:peaks[1]].min() < min(stance[peaks]) - 0.05
    assert 58.0 <= gait_figures(predicted)["stance_percent"] <= 66.0


def test_aba_forward_simulation_follows_the_predicted_gait_for_0_2_s(predicted):
    """Issue 14's dynamic consistency: the gait refined to 100 nodes (on its 80 nodes: 1.6 deg)."""
    error = forward_simulation(predicted, 0.2)["max_angle_error_deg"]
    print(f"\nABA driven by the predicted torques: max angle error {error:.2f} deg over 0.2 s")
    assert error < 1.0


def test_the_summary_is_strict_json_with_null_for_a_missing_peak(predicted, tmp_path):
    """JSON has no NaN: a vGRF peak that a gait lacks (NaN in its figures, as gait_figures gives for
    a half of stance without a peak) is written as null."""
    import json

    from gaitdyn.optimal.outputs import write_solution

    figures = gait_figures(predicted)
    figures["vgrf_peaks_bw"], figures["vgrf_valley_bw"] = (figures["vgrf_peaks_bw"][0], np.nan), np.nan
    write_solution(predicted, tmp_path, figures=figures)

    def refuse(name):
        raise ValueError(f"not JSON: {name}")

    summary = json.loads((tmp_path / "summary.json").read_text(), parse_constant=refuse)
    assert summary["vgrf_peaks_bw"][1] is None and summary["vgrf_valley_bw"] is None
    assert summary["vgrf_peaks_bw"][0] == pytest.approx(figures["vgrf_peaks_bw"][0], rel=1e-12)
    assert summary["kind"] == "predictive"


def test_the_gait_is_solved_on_40_80_then_100_nodes_and_the_console_says_so(predicted):
    from gaitdyn.commands.simulate import solve_summary

    assert predicted.stats["coarse"]["n_nodes"] == 80 and predicted.problem.n_nodes == 100
    assert all(s["status"] == "Solve_Succeeded" for s in solve_chain(predicted.stats))
    assert " iterations on 40, 80 and 100 nodes, " in solve_summary(predicted)


def test_the_grf_plot_is_labelled_in_the_body_weights_it_draws(predicted, tmp_path, monkeypatch):
    """grf.png of a solution: the curves are the figures' body weights, and the axes say BW (they
    said N); the angles' title mentions a tracked reference only where there is one."""
    import gaitdyn.viz.solution_plots as sp

    drawn = {}

    def keep(plot):
        def wrapper(*args, **kwargs):
            drawn[plot.__name__] = fig = plot(*args, **kwargs)
            return fig
        return wrapper

    monkeypatch.setattr(sp, "plot_grf", keep(sp.plot_grf))
    monkeypatch.setattr(sp, "plot_joint_angles", keep(sp.plot_joint_angles))
    figures = gait_figures(predicted)
    sp.plot_solution(predicted, figures, tmp_path)
    fore_aft, vertical = drawn["plot_grf"].axes[:2]
    assert "(BW)" in vertical.get_ylabel() and "(BW)" in fore_aft.get_ylabel()
    assert np.nanmax(vertical.lines[0].get_ydata()) == pytest.approx(np.max(figures["vgrf_bw"]), rel=1e-12)
    assert "tracked" not in drawn["plot_joint_angles"].get_suptitle()


def test_simulate_refuses_a_gait_whose_cadence_is_its_duration_bound(tmp_path, capsys):
    """At 0.5 m/s the minimum-effort half stride ends on its 0.8 s upper bound (measured 0.799998 s,
    cadence 75 steps/min; 0.736 s at 0.6 m/s): a stride set by the bound, not by the optimum, is
    refused, with the solve that met it named and no folder written; each solve of the continuation
    is announced on the terminal. The 40-node mesh only, to keep the test short."""
    from gaitdyn.cli import main

    out = tmp_path / "slow"
    code = main(["simulate", "--height", "1.8", "--mass", "72.6", "--sex", "male", "--speed", "0.5", "--nodes", "40",
                 "-o", str(out)])
    captured = capsys.readouterr()
    assert code != 0 and not out.exists()
    weights = "(torque rate 0.1, force rate 0.04, slipping 0.01)"
    assert f"predictive gait at 0.6 m/s on 40 nodes {weights}, from the 0.7 m/s gait on 40 nodes\n" in captured.out
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and f"predictive gait at 0.5 m/s on 40 nodes {weights}" in err[0]
    assert "half-stride duration is 0.800 s, on its bound (0.300-0.800 s allowed)" in err[0]
