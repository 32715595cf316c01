"""Issue 9's acceptance: the moments pipeline recovers the synthetic trial's true moments."""

import pytest

import gaitdyn as gd
from gaitdyn.datasets import generate_trial, read_truth, recovery_errors, write_trial


@pytest.fixture
def written(synthetic_files):
    return synthetic_files


def test_unfiltered_pipeline_recovers_the_noise_free_truth(tmp_path):
    """Without marker noise or filter the pipeline is exact up to the plates' resampling to the marker rate."""
    files = write_trial(generate_trial(1.80, 72.6, "male", noise_mm=0.0), tmp_path / "trial")
    errors = recovery_errors(gd.compute_moments(files["c3d"], options=gd.MomentsOptions(cutoff=None)),
                             read_truth(files["truth"]))
    print("unfiltered recovery, RMS % of peak:", {k: round(v, 2) for k, v in errors.items()})
    assert len(errors) == 6 and max(errors.values()) < 1.5


def test_default_filtering_recovers_the_truth_to_3_percent(written):
    errors = recovery_errors(gd.compute_moments(written["c3d"]), read_truth(written["truth"]))
    print("6 Hz recovery, RMS % of peak:", {k: round(v, 2) for k, v in errors.items()})
    assert max(errors.values()) <= 3.0
