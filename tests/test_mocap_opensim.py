"""TRC and MOT/STO round trips (exact) and the OpenSim ↔ clinical mapping."""

import re

import numpy as np
import pytest

from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.opensim import (
    Table,
    clinical_from_opensim,
    grf_from_table,
    grf_to_table,
    moment_columns,
    read_sto,
    read_trc,
    write_sto,
    write_trc,
)
from gaitdyn.mocap.readers import read_trial
from gaitdyn.mocap.trial import ForcePlate

RNG = np.random.default_rng(7)


def test_trc_round_trip_is_exact(tmp_path):
    n = 57
    time = 0.62 + np.arange(n) / 100
    markers = {"RHEE": RNG.normal(size=(n, 3)), "RIGHT HIP": RNG.normal(size=(n, 3)) * 1e-3,
               "LTOE": RNG.normal(size=(n, 3))}
    markers["LTOE"][10:13] = np.nan
    path = tmp_path / "walk.trc"
    write_trc(path, markers, time, rate=100.0)
    back, t2, header = read_trc(path)
    assert list(back) == list(markers)
    assert np.array_equal(t2, time)
    for k in markers:
        assert np.array_equal(back[k], markers[k], equal_nan=True)
    assert header["DataRate"] == 100.0 and header["Units"] == "m"
    trial = read_trial(path)
    assert trial.point_rate == 100.0 and trial.n_frames == n


def test_trc_in_mm_is_converted(tmp_path):
    path = tmp_path / "mm.trc"
    write_trc(path, {"A": np.array([[0.5, 1.0, 1.5]])}, np.zeros(1), rate=60.0, units="mm")
    assert "500" in path.read_text()
    assert np.allclose(read_trc(path)[0]["A"], [[0.5, 1.0, 1.5]], rtol=1e-15)


def test_sto_round_trip_is_exact_and_header_keys(tmp_path):
    cols = ["pelvis_tilt", "pelvis_tx", "hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
    data = RNG.normal(size=(40, 5)) * [10, 1, 30, 40, 10]
    data[:, 3] = -np.abs(data[:, 3])  # gait2392's knee_angle: negative in flexion, at most +10°
    table = Table(cols, np.arange(40) / 100, data, {"inDegrees": "yes"}, "ik")
    path = tmp_path / "ik.mot"
    write_sto(path, table)
    text = path.read_text()
    for key in ("nRows=40", "nColumns=6", "inDegrees=yes", "endheader"):
        assert key in text
    back = read_sto(path)
    assert back.columns == cols and back.in_degrees
    assert np.array_equal(back.data, data) and np.array_equal(back.time, table.time)
    clin = clinical_from_opensim(back)
    assert np.allclose(clin["knee_flexion_r"], -np.deg2rad(data[:, 3]))
    assert np.allclose(clin["ankle_dorsiflexion_r"], np.deg2rad(data[:, 4]))
    assert np.allclose(clin["pelvis_forward"], data[:, 1])  # translations not converted


def test_a_rajagopal_coordinates_table_is_refused_not_read_with_gait2392_knee_signs():
    """Rajagopal 2015's knee_angle is positive in flexion (its knee carries knee_angle_r_beta): read
    with gait2392's signs, a 60° flexed knee would come out as 60° hyperextended."""
    from gaitdyn.errors import FileFormatError

    t = Table(["knee_angle_r", "knee_angle_r_beta"], np.zeros(1), np.array([[60.0, 1.0]]), {"inDegrees": "yes"},
              "opensim_ik")
    with pytest.raises(FileFormatError, match="knee_angle_r_beta.*positive in flexion"):
        clinical_from_opensim(t)


def test_a_knee_angle_beyond_gait2392s_range_is_refused_without_a_beta_column():
    """A Rajagopal-family table stripped of knee_angle_r_beta: its swing knee (+62°, positive in
    flexion) lies beyond gait2392's +10° and is refused, not read as 62° of hyperextension. A
    gait2392 knee at its own bound (+10°) is read."""
    from gaitdyn.errors import FileFormatError

    time = np.arange(5) / 100
    swing = np.array([[5.0], [30.0], [62.0], [40.0], [8.0]])
    with pytest.raises(FileFormatError, match=r"knee_angle_r reaches \+62\.0° at t = 0\.020 s.*gait2392"):
        clinical_from_opensim(Table(["knee_angle_r"], time, swing, {"inDegrees": "yes"}, "ik"))
    at_bound = clinical_from_opensim(Table(["knee_angle_l"], time, -swing + 15.0, {"inDegrees": "yes"}, "ik"))
    assert np.rad2deg(at_bound["knee_flexion_l"]).min() == pytest.approx(-10.0)


def test_grf_round_trip_and_moments(tmp_path):
    n = 30
    plates = []
    for _ in range(2):
        f = RNG.normal(size=(n, 3)) + [0, 700, 0]
        cop = RNG.normal(size=(n, 3)) * 0.1
        cop[:, 1] = 0
        tq = np.zeros((n, 3))
        tq[:, 1] = RNG.normal(size=n)
        plates.append(ForcePlate(f, np.cross(cop, f) + tq, tq, cop, np.full((4, 3), np.nan),
                                 np.zeros(3), 0))
    table = grf_to_table(plates, np.arange(n) / 100)
    assert "1_ground_force_vy" in table.columns and "1_ground_torque_y" in table.columns
    path = tmp_path / "grf.mot"
    write_sto(path, table)
    back = grf_from_table(read_sto(path))
    for a, b in zip(plates, back, strict=True):
        assert np.array_equal(a.force, b.force) and np.array_equal(a.cop, b.cop)
        assert np.allclose(a.moment, b.moment, atol=1e-12)


def test_inverse_dynamics_moment_columns():
    t = Table(["hip_flexion_r_moment", "knee_angle_r_moment", "pelvis_tx_force"], np.zeros(2),
              np.ones((2, 3)))
    assert list(moment_columns(t)) == ["hip_flexion_r_moment", "knee_angle_r_moment"]


@pytest.mark.parametrize("edit, words", [
    (lambda lines: lines[:5] + lines[5:-3], "NumFrames is 6 but the file has 3 data rows (truncated?)"),
    (lambda lines: [lines[0], lines[1], lines[2].replace("100", "120", 1), *lines[3:]], "DataRate 120 Hz"),
    (lambda lines: [lines[0], lines[1], lines[2].replace("\tm\t", "\t\t"), *lines[3:]], "line 3 has"),
    (lambda lines: [*lines[:6], lines[6].replace("\t", "\tx", 1), *lines[7:]], "'x"),
    (lambda lines: [*lines[:6], "1\t0.0\t1", *lines[7:]], "line 7 has 3 fields, expected 8"),
])
def test_trc_that_cannot_be_read_right_is_refused(tmp_path, edit, words):
    """A truncated file, a rate the time column contradicts, a missing unit, a non-number, a short row."""
    path = tmp_path / "walk.trc"
    write_trc(path, {"A": np.ones((6, 3)), "B": np.zeros((6, 3))}, np.arange(6) / 100, rate=100.0)
    path.write_text("\n".join(edit(path.read_text().splitlines())) + "\n")
    with pytest.raises(FileFormatError, match=re.escape(words)):
        read_trc(path)


def test_trc_damaged_samples_are_missing(tmp_path):
    path = tmp_path / "walk.trc"
    xyz = np.ones((4, 3))
    xyz[2, 1] = 1e300
    write_trc(path, {"A": xyz}, np.arange(4) / 100, rate=100.0)
    got = read_trc(path)[0]["A"]
    assert np.isnan(got[2]).all() and np.array_equal(got[[0, 1, 3]], xyz[[0, 1, 3]])
