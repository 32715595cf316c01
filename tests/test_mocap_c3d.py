"""C3D reading against the data README's figures, physics, and the independent `c3d` reader."""

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.c3d import unique_labels
from gaitdyn.mocap.readers import read_trial

VICON = "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"
MA = "c3dorg_sample00_MotionAnalysis_Walk1.c3d"
FILES = [VICON, MA, "demotuBMC_Gait.c3d", "c3dorg_sample10_TYPE-2a.c3d",
         "c3dorg_sample10_TYPE-4a.c3d"]
_CACHE = {}


def load(name):
    if name not in _CACHE:
        _CACHE[name] = read_trial(shared_path("data", "c3d", name))
    return _CACHE[name]


@pytest.mark.parametrize("name", FILES)
def test_every_file_loads_with_consistent_shapes(name):
    t = load(name)
    assert t.markers and len(t.time) == t.n_frames
    assert all(v.shape == (t.n_frames, 3) for v in t.markers.values())
    assert len(set(t.markers)) == len(t.markers)
    assert np.allclose(np.diff(t.time), 1 / t.point_rate)
    for p in t.forceplates:
        assert p.force.shape == p.cop.shape == (t.n_frames, 3)
        # markers are above the plate and the force on the subject points up
        assert p.vertical_force.max() > 300
        assert np.all(np.isnan(p.cop[~p.loaded]))


def test_vicon_subject_time_and_events():
    t = load(VICON)
    assert t.subject_mass == pytest.approx(77.625)
    assert t.subject_height == pytest.approx(1.700)
    assert t.time[0] == pytest.approx(62 / 100)
    assert t.n_frames == 493
    assert len(t.events) == 18
    assert sum(e.label == "Foot Strike" for e in t.events) == 9
    # model outputs stored as points are kept apart from the markers
    assert "LHipAngles" not in t.markers or "LHipAngles" in t.model_outputs
    assert any(k.endswith("Angles") for k in t.model_outputs)
    assert "LHJC_CGM_2.4" in t.markers


def test_vicon_plate_peak_and_body_weight():
    t = load(VICON)
    raw_peak = np.abs(t.analogs["Force.Fz1"]).max()
    assert raw_peak == pytest.approx(1035, abs=2)
    p = t.forceplates[0]
    # point-rate (boxcar-averaged) peak stays within 1.5 % of the 1000 Hz peak
    assert p.vertical_force.max() == pytest.approx(raw_peak, rel=0.015)
    weight = t.subject_mass * 9.80665
    stance = p.loaded
    assert p.vertical_force[stance].mean() == pytest.approx(weight, rel=0.15)


def test_vicon_braking_then_propulsion_in_isb_axes():
    t = load(VICON).to_isb()
    p = t.forceplates[0]
    idx = np.flatnonzero(p.loaded)
    n = len(idx)
    early, late = idx[: n // 4], idx[-n // 4:]
    assert p.force[early, 0].mean() < 0 < p.force[late, 0].mean()
    # right ASIS is on the +Z side, pelvis above heels
    assert np.nanmean(t.markers["RASI"][:, 2] - t.markers["LASI"][:, 2]) > 0.15
    assert np.nanmean(t.markers["RASI"][:, 1] - t.markers["RHEE"][:, 1]) > 0.7


@pytest.mark.parametrize("name", FILES)
def test_cop_inside_plate_and_moment_consistent(name):
    t = load(name)
    for p in t.forceplates:
        sel = p.vertical_force > 100
        lo, hi = p.corners.min(axis=0) - 1e-6, p.corners.max(axis=0) + 1e-6
        assert np.all((p.cop[sel] >= lo) & (p.cop[sel] <= hi))
        resid = p.moment[sel] - np.cross(p.cop[sel], p.force[sel]) - p.free_moment[sel]
        assert np.abs(resid).max() < 1e-9


def test_cop_matches_ezc3d_at_frame_instants():
    import ezc3d

    path = shared_path("data", "c3d", MA)
    raw = ezc3d.c3d(str(path), extract_forceplat_data=True)["data"]["platform"][0]
    t = load(MA)
    p = t.forceplates[0]
    ratio = int(t.analog_rate / t.point_rate)
    ez_cop = raw["center_of_pressure"].T[::ratio] / 1000
    sel = p.vertical_force > 200
    # the reader averages F and M over one frame before dividing; ezc3d divides per sample
    assert np.abs(p.cop[sel] - ez_cop[sel])[:, :2].max() < 0.01


def test_type2_and_type4_copies_agree():
    a, b = load("c3dorg_sample10_TYPE-2a.c3d"), load("c3dorg_sample10_TYPE-4a.c3d")
    for pa, pb, peaks in zip(a.forceplates, b.forceplates, [(521.6, 520.7), (582.8, 583.2)],
                             strict=True):
        fa, fb = pa.vertical_force, pb.vertical_force
        peak = max(fa.max(), fb.max())
        assert np.abs(fa - fb).max() < 0.01 * peak
        ra = np.abs(a.analogs["F1Z" if pa is a.forceplates[0] else "F2Z"]).max()
        assert ra == pytest.approx(peaks[0], abs=0.5)


def test_motion_analysis_duplicates_and_events():
    t = load(MA)
    assert "RKNE" in t.markers and "RKNE_2" in t.markers and "VMID_3" in t.markers
    assert len(t.markers) == 49
    ctx = sorted({(e.label, e.context) for e in t.events})
    assert ctx == [("Foot Off", "Left"), ("Foot Off", "Right"), ("Foot Strike", "Left"),
                   ("Foot Strike", "Right")]
    assert len(t.events) == 8


def test_unique_labels():
    assert unique_labels(["A", "A", "", "A_2", "A"]) == ["A", "A_2", "POINT3", "A_2_2", "A_3"]


def test_markers_match_the_independent_c3d_reader():
    import c3d as c3dlib

    path = shared_path("data", "c3d", MA)
    t = load(MA)
    with open(path, "rb") as fh:
        reader = c3dlib.Reader(fh)
        frames = [pts for _, pts, _ in reader.read_frames()]
    pts = np.stack(frames)  # (N, labels, 5): x, y, z, residual, cameras
    assert pts.shape[0] == t.n_frames
    labels = list(t.markers)
    for i in (0, 10, 16, 24):
        ours = t.markers[labels[i]]
        theirs = pts[:, i, :3] / 1000
        valid = pts[:, i, 3] >= 0
        assert valid.sum() > 50
        assert np.allclose(ours[valid], theirs[valid], atol=1e-6)
        assert np.isnan(ours[~valid]).all()


def test_not_a_c3d_and_truncated(tmp_path):
    bad = tmp_path / "notes.c3d"
    bad.write_text("this is not a c3d file\n" * 50)
    with pytest.raises(FileFormatError, match="notes.c3d"):
        read_trial(bad)
    src = shared_path("data", "c3d", "demotuBMC_Gait.c3d").read_bytes()
    for n in (300, 700, len(src) // 2):
        cut = tmp_path / f"cut{n}.c3d"
        cut.write_bytes(src[:n])
        with pytest.raises(FileFormatError, match=f"cut{n}.c3d"):
            read_trial(cut)
    with pytest.raises(FileFormatError):
        read_trial(tmp_path / "missing.c3d")
