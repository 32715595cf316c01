"""OpenSim TRC + ground-reaction files, at their own rates, read into one trial."""

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.errors import FileFormatError, InputShapeError
from gaitdyn.mocap.opensim import read_sto
from gaitdyn.mocap.trc_trial import external_loads, ground_forces, read_trc_grf


def files():
    d = ("data", "opensim_rajagopal")
    return (shared_path(*d, "motion_capture_walk.trc"), shared_path(*d, "grf_walk.mot"),
            shared_path(*d, "grf_walk.xml"))


def test_external_loads_and_column_names_agree_on_the_feet():
    trc, grf, xml = files()
    assert [(d["body"], d["side"]) for d in external_loads(xml)] == [("calcn_r", "Right"), ("calcn_l", "Left")]
    by_xml = ground_forces(grf, loads=xml)
    by_name = ground_forces(grf)
    assert [g.side for g in by_xml] == [g.side for g in by_name] == ["Right", "Left"]
    for a, b in zip(by_xml, by_name, strict=True):
        assert np.array_equal(a.force, b.force) and np.array_equal(a.torque, b.torque)


def test_unfiltered_forces_are_the_file_samples_at_the_marker_times():
    trc, grf, xml = files()
    trial = read_trc_grf(trc, grf, loads=xml)
    sides = [p.side for p in trial.forceplates]
    table = read_sto(grf)
    assert trial.n_frames == 238 and len(table.time) == 4778  # 100 Hz markers, 2000 Hz forces
    idx = np.searchsorted(table.time, trial.time - 1e-9)
    assert np.allclose(table.time[idx], trial.time, atol=1e-9)
    for plate, side in zip(trial.forceplates, sides, strict=True):
        s = side[0].lower()
        raw = np.column_stack([table.column(f"ground_force_{s}_v{a}") for a in "xyz"])[idx]
        assert np.allclose(plate.force, raw, atol=1e-9)


def test_centre_of_pressure_lies_under_its_foot_and_the_filter_keeps_the_impulse():
    trc, grf, xml = files()
    trial = read_trc_grf(trc, grf, loads=xml, cutoff=6.0)
    raw = read_trc_grf(trc, grf, loads=xml)
    sides = [p.side for p in trial.forceplates]
    for plate, rawp, side in zip(trial.forceplates, raw.forceplates, sides, strict=True):
        stance = plate.loaded & (plate.vertical_force > 200)
        heel, toe = (trial.markers[f"{side[0]}.{m}"][stance] for m in ("Heel", "Toe"))
        x = plate.cop[stance, 0]
        assert np.mean((x > heel[:, 0] - 0.03) & (x < toe[:, 0] + 0.03)) > 0.95
        # a zero-lag low-pass filter keeps the vertical impulse (Newton: the momentum change)
        dt = 1 / trial.point_rate
        assert np.sum(plate.vertical_force) * dt == pytest.approx(np.sum(rawp.vertical_force) * dt, rel=0.01)


def test_refusals_name_the_problem(tmp_path):
    trc, grf, xml = files()
    bad = tmp_path / "bad.xml"
    bad.write_text('<!DOCTYPE x [<!ENTITY e SYSTEM "file:///etc/passwd">]><OpenSimDocument>&e;</OpenSimDocument>')
    with pytest.raises(FileFormatError, match="DOCTYPE"):
        external_loads(bad)
    wrong = tmp_path / "wrong.xml"
    wrong.write_text(xml.read_text().replace("ground_force_r_v", "force_right_v"))
    with pytest.raises(FileFormatError, match="force_right_vx"):
        ground_forces(grf, loads=wrong)
    short = tmp_path / "short.mot"
    lines = grf.read_text().splitlines()
    short.write_text("\n".join(lines[:2000]).replace("nRows=4778", "nRows=1993") + "\n")
    with pytest.raises(InputShapeError, match="same trial"):
        read_trc_grf(trc, short)


def _constant_force(tmp_path, point, marker=None):
    """A TRC (one marker, 100 Hz, 1 s) and a 2000 Hz MOT of a constant right-foot force
    (100, 700, 0) N at ``point``."""
    from gaitdyn.mocap.opensim import Table, write_sto, write_trc

    t_force, t_mark = np.arange(2001) / 2000.0, np.arange(101) / 100.0
    cols = [f"ground_force_r_v{a}" for a in "xyz"] + [f"ground_force_r_p{a}" for a in "xyz"] + \
        [f"ground_torque_r_{a}" for a in "xyz"]
    data = np.tile(np.r_[100.0, 700.0, 0.0, point, 0.0, 0.0, 0.0], (len(t_force), 1))
    write_sto(tmp_path / "grf.mot", Table(cols, t_force, data))
    marker = np.tile([0.0, 1.0, 0.0], (len(t_mark), 1)) if marker is None else marker
    write_trc(tmp_path / "m.trc", {"M": marker}, t_mark, rate=100.0)
    return tmp_path / "m.trc", tmp_path / "grf.mot"


def test_a_force_on_a_raised_ground_has_its_centre_of_pressure_where_it_acts(tmp_path):
    """A constant force applied at a point 5 cm above the ground plane y = 0 (a raised walkway):
    the centre of pressure, filtered or not, is that point. Taking the moment about the origin
    for one about the ground's point would move it by 5 cm x Fx / Fy = 7.1 mm."""
    point = np.array([0.3, 0.05, 0.1])
    trc, grf = _constant_force(tmp_path, point)
    for cutoff in (None, 6.0):
        plate = read_trc_grf(trc, grf, cutoff=cutoff).forceplates[0]
        assert np.allclose(plate.cop, point, atol=1e-9), cutoff
        if cutoff is not None:
            assert np.allclose(plate.unfiltered.cop, point, atol=1e-9)
            assert np.allclose(plate.unfiltered.force, [100.0, 700.0, 0.0], atol=1e-9)


def test_a_filtered_force_keeps_its_unfiltered_load_as_frame_means_with_the_files_impulse():
    """The unfiltered load the moments pipeline filters joint by joint: each marker frame's mean of
    the 2000 Hz samples (a boxcar), so over the trial it has the file's own vertical impulse."""
    trc, grf, xml = files()
    trial = read_trc_grf(trc, grf, loads=xml, cutoff=6.0)
    table = read_sto(grf)
    half = 0.5 / trial.point_rate
    span = (table.time >= trial.time[0] - half) & (table.time <= trial.time[-1] + half)
    for plate in trial.forceplates:
        fy = table.column(f"ground_force_{plate.side[0].lower()}_vy")
        fy = np.where(fy > plate.unfiltered.cop_threshold, fy, 0.0)[span]
        impulse = np.trapezoid(fy, table.time[span])
        assert np.sum(plate.unfiltered.vertical_force) / trial.point_rate == pytest.approx(impulse, rel=2e-3)
        assert plate.unfiltered.filtered_hz is None and plate.unfiltered.side == plate.side


def test_trimming_the_frames_without_markers_trims_the_unfiltered_load_too(tmp_path):
    """Frames cut where a marker is missing at the trial's start go from the filtered load and
    from the unfiltered one kept beside it (their frames stay the markers')."""
    from gaitdyn.mocap.gaps import trim_to_valid

    marker = np.tile([0.0, 1.0, 0.0], (101, 1))
    marker[:7] = np.nan
    trc, grf = _constant_force(tmp_path, [0.3, 0.0, 0.1], marker)
    trial = read_trc_grf(trc, grf, cutoff=6.0)
    trimmed = trim_to_valid(trial, ["M"])
    plate, full = trimmed.forceplates[0], trial.forceplates[0]
    assert trimmed.n_frames == 94 and len(plate.unfiltered.force) == len(plate.force) == 94
    assert np.array_equal(plate.unfiltered.force, full.unfiltered.force[7:])
