"""Issue 9's acceptance: the moments pipeline recovers the synthetic trial's true moments."""

import pytest

import gaitdyn as gd
from gaitdyn.datasets import generate_trial, read_truth, recovery_errors, write_trial


@pytest.fixture
def written(synthetic_files):
    return synthetic_files


@pytest.mark.xfail(strict=True, reason="measured (noise-free, unfiltered): hip 5.4, knee 4.8, ankle 0.8 % RMS of peak, "
                   "the error at heel strike: the trial's 40-node solution has node accelerations that its positions "
                   "do not carry (test_datasets_synthetic's momentum xfail)")
def test_unfiltered_pipeline_recovers_the_noise_free_truth(tmp_path):
    """Without marker noise or filter the pipeline is exact up to the plates' resampling to the marker rate."""
    files = write_trial(generate_trial(1.80, 72.6, "male", noise_mm=0.0), tmp_path / "trial")
    errors = recovery_errors(gd.compute_moments(files["c3d"], options=gd.MomentsOptions(cutoff=None)),
                             read_truth(files["truth"]))
    print("unfiltered recovery, RMS % of peak:", {k: round(v, 2) for k, v in errors.items()})
    assert len(errors) == 6 and max(errors.values()) < 1.5


@pytest.mark.xfail(strict=True, reason="measured at 6 Hz: hip 4.4, knee 7.4, ankle 2.3 % RMS of peak, at heel strike "
                   "and toe-off, where the trial's truth has the sharp transients of its 40-node solution")
def test_default_filtering_recovers_the_truth_to_3_percent(written):
    errors = recovery_errors(gd.compute_moments(written["c3d"]), read_truth(written["truth"]))
    print("6 Hz recovery, RMS % of peak:", {k: round(v, 2) for k, v in errors.items()})
    assert max(errors.values()) <= 3.0


def test_left_and_right_sd_bands_agree_and_on_plate_cycles_are_on_plates(synthetic_trial, written):
    """Issue 15: the demo trial's left and right SD bands within a factor of 2, and every cycle called
    "on a plate" has its stance (strike to foot off) on one of the trial's plates, by the gait lab's truth."""
    import numpy as np

    from gaitdyn.moments.outputs import cycle_curves

    result = gd.compute_moments(written["c3d"])
    sd = {}
    for name, sides in cycle_curves(result).items():
        if name.endswith(("_deg", "_moment_Nm_per_kg")):
            for side, rows in sides.items():
                sd.setdefault(name.replace(f"_{side.code}_", "_"), {})[side.code] = np.std(rows, axis=0, ddof=1).mean()
    ratios = {k: max(v.values()) / min(v.values()) for k, v in sd.items()}
    print("left/right SD ratios:", {k: round(v, 2) for k, v in ratios.items()})
    assert len(ratios) == 6 and max(ratios.values()) <= 2.0
    plates = [(p["side"], p["strike_time"], p["off_time"]) for p in synthetic_trial.plates]
    called = [c for c in result.cycles if c.on_plate]
    assert len(called) >= 4
    for c in called:
        assert any(s == c.side.code and abs(c.start - t0) < 0.03 and abs(c.foot_off - t1) < 0.03
                   for s, t0, t1 in plates), c
