"""Gaps, filters, derivatives and resampling against analytic truths and the real files."""

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.errors import GapTooLongError, InputShapeError
from gaitdyn.mocap.gaps import fill_gaps, fill_trial_gaps, find_gaps, trim_to_valid
from gaitdyn.mocap.readers import read_trial
from gaitdyn.processing.filters import butter, butter_gain, derivative, resample, resample_to_points


def test_butter_keeps_low_kills_high_with_analytic_gains():
    rate = 200.0
    t = np.arange(0, 10, 1 / rate)
    x = 2.0 * np.sin(2 * np.pi * 1.5 * t) + 1.0 * np.sin(2 * np.pi * 40 * t)
    y = butter(np.column_stack([x, -x]), rate, cutoff=6.0, order=2)
    mid = slice(400, -400)
    g_low, g_high = butter_gain([1.5, 40.0], rate, cutoff=6.0, order=2)
    expect = 2 * g_low * np.sin(2 * np.pi * 1.5 * t) + g_high * np.sin(2 * np.pi * 40 * t)
    assert np.abs(y[mid, 0] - expect[mid]).max() < 1e-3
    assert g_low > 0.998 and g_high < 1e-3
    assert np.allclose(y[:, 1], -y[:, 0])


def test_butter_cutoff_is_minus_3db_after_double_pass():
    rate = 100.0
    t = np.arange(0, 20, 1 / rate)
    y = butter(np.sin(2 * np.pi * 6.0 * t), rate, cutoff=6.0)
    amp = np.abs(y[500:-500]).max()
    assert amp == pytest.approx(1 / np.sqrt(2), abs=0.01)
    y_nc = butter(np.sin(2 * np.pi * 6.0 * t), rate, cutoff=6.0, correct=False)
    assert np.abs(y_nc[500:-500]).max() == pytest.approx(0.5, abs=0.01)  # |H|^2 at fc


def test_butter_nan_policy():
    x = np.sin(np.linspace(0, 10, 300))
    x[100:110] = np.nan
    with pytest.raises(InputShapeError, match="NaN"):
        butter(x, 100.0)
    y = butter(x, 100.0, nan_policy="omit")
    assert np.isnan(y[100:110]).all() and np.isfinite(y[:100]).all()


def test_derivatives_of_t_squared():
    t = np.linspace(0, 2, 201)
    rate = 100.0
    assert np.allclose(derivative(t**2, rate), 2 * t, atol=1e-10)
    assert np.allclose(derivative(t**2, rate, order=2), 2.0, atol=1e-8)
    assert np.allclose(derivative(t**2, rate, method="spline"), 2 * t, atol=1e-8)
    assert np.allclose(derivative(np.column_stack([t**2, t**3]), rate, method="spline",
                                  order=2), np.column_stack([2 + 0 * t, 6 * t]), atol=1e-6)


def test_resample_to_points_is_centred_and_exact_on_linear_ramps():
    ramp = np.arange(100.0)  # 10 analog samples per frame
    out = resample_to_points(ramp, 10)
    assert np.allclose(out[1:-1], np.arange(10, 100, 10)[: len(out) - 2])
    assert resample_to_points(np.arange(48.0), 16).shape == (3,)
    assert np.allclose(resample(np.arange(5.0), 1.0, new_rate=2.0), np.arange(0, 4.5, 0.5))


def test_spline_fill_recovers_a_smooth_function():
    rate = 100.0
    t = np.arange(200) / rate
    truth = np.column_stack([np.sin(2 * t), np.cos(3 * t), 0.5 * t**2])
    x = truth.copy()
    x[50:58] = np.nan
    filled, report = fill_gaps({"M": x}, rate)
    assert report == []
    assert np.abs(filled["M"][50:58] - truth[50:58]).max() < 1e-5


def test_long_gap_raises_or_reports():
    x = np.ones((100, 3))
    x[20:40] = np.nan
    with pytest.raises(GapTooLongError, match=r"M: frames 20-39, 0\.200 s"):
        fill_gaps({"M": x}, 100.0)
    filled, report = fill_gaps({"M": x}, 100.0, on_long="report")
    assert np.isnan(filled["M"][20:40]).all() and report[0].length == pytest.approx(0.2)
    assert [g.first for g in find_gaps(x, 100.0)] == [20]


def test_demotu_gaps_raise_by_default_and_pass_with_larger_max_gap():
    t = read_trial(shared_path("data", "c3d", "demotuBMC_Gait.c3d"))
    with pytest.raises(GapTooLongError) as err:
        fill_trial_gaps(t)
    msg = str(err.value)
    assert "RHEE" in msg and "frames 0-132" in msg and "1.330 s" in msg
    filled, report = fill_trial_gaps(t, max_gap=2.0)
    assert all(g.edge for g in report)  # missing data in this file are leading/trailing runs
    # an interior gap inside the visible window is filled close to the recorded trajectory
    crop = trim_to_valid(t, ["RHEE", "RTOE", "RANK"])
    assert crop.n_frames == 194
    truth = crop.markers["RANK"].copy()
    holed = dict(crop.markers)
    holed["RANK"] = truth.copy()
    holed["RANK"][100:106] = np.nan
    out, _ = fill_gaps(holed, crop.point_rate, labels=["RANK"])
    assert np.abs(out["RANK"][100:106] - truth[100:106]).max() < 0.005
