"""Events, marker sets, hip regression, lab→ISB frames and Winter's planar kinematics."""

import shlex

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.errors import InputShapeError, MissingMarkerError, NoGaitCycleError
from gaitdyn.mocap.events import cycles_mean_sd, gait_cycles, plate_events, zeni_events
from gaitdyn.mocap.frames import lab_to_isb, parse_mapping
from gaitdyn.mocap.kinematics import (
    clinical_from_pinocchio,
    joint_angles,
    pinocchio_q,
    segment_angles,
    segment_lengths,
)
from gaitdyn.mocap.markersets import detect_markerset, hip_joint_centre, landmarks
from gaitdyn.mocap.readers import read_trial
from gaitdyn.processing.filters import butter

VICON = "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"


@pytest.fixture(scope="module")
def vicon():
    return read_trial(shared_path("data", "c3d", VICON)).to_isb()


def winter_markers():
    lines = shared_path("data", "winter", "WinterTableA1.txt").read_text().splitlines()
    names = shlex.split(lines[0])
    assert shlex.split(lines[1])[:2] == ["N", "S"]
    data = np.loadtxt(lines[2:])
    assert data.shape == (106, 18)
    mk = {n: np.column_stack([data[:, 2 + 2 * i], data[:, 3 + 2 * i], np.zeros(len(data))])
          / 100.0 for i, n in enumerate(names[2:])}  # cm -> m
    return data[:, 1], mk


def test_plate_events_match_the_files_own_events(vicon):
    rate = vicon.point_rate
    found = plate_events(vicon)
    assert [(e.label, e.context) for e in found] == [("Foot Strike", "Left"), ("Foot Off", "Left")]
    for e in found:
        ref = vicon.event_times(e.label, e.context)
        assert np.min(np.abs(ref - e.time)) < 2 / rate


def test_zeni_events_agree_with_the_file(vicon):
    pel = landmarks(vicon)  # detected cgm2
    sacr = 0.5 * (vicon.markers["LPSI"] + vicon.markers["RPSI"])
    for side in ("Left", "Right"):
        ev = zeni_events(vicon.time, pel[side]["heel"], pel[side]["toe"], sacr, side=side)
        labelled = [e.time for e in vicon.events if e.context == side]
        inside = [e for e in ev if min(labelled) - 0.05 <= e.time <= max(labelled) + 0.05]
        errs = [np.min(np.abs(vicon.event_times(e.label, side) - e.time)) for e in inside]
        assert len(inside) >= 6
        # measured: foot offs within 0.05 s; right heel strikes up to 0.11 s early (Zeni's
        # coordinate method anticipates heel strike); a sign or axis error gives ~0.5 s
        assert max(errs) < 0.12
        assert np.median(errs) < 0.06


def test_cycles_and_normalisation(vicon):
    cycles = gait_cycles(vicon.events, "Left")
    assert len(cycles) == 3
    lm = landmarks(vicon)
    knee = joint_angles(segment_angles(lm, side="Left"), reference=0.0)["knee_flexion"]
    mean, sd, stack = cycles_mean_sd(vicon.time, np.rad2deg(knee), cycles)
    assert mean.shape == (101,) and stack.shape == (3, 101)
    assert 50 < mean.max() < 75 and np.argmax(mean) > 60  # peak in swing
    assert sd.max() < 10
    with pytest.raises(NoGaitCycleError):
        gait_cycles(vicon.events, "Middle")


def test_hjc_regressions_near_cgm2_hip_centre(vicon):
    for s in ("Left", "Right"):
        ref = vicon.markers[f"{s[0]}HJC_CGM_2.4"]
        h = hip_joint_centre(vicon.markers, s)
        assert np.nanmax(np.linalg.norm(h - ref, axis=1)) < 0.03
        d = hip_joint_centre(vicon.markers, s, method="davis",
                             leg_length=vicon.parameters[f"{s[0]}LegLength"] / 1000)
        assert np.nanmean(np.linalg.norm(d - ref, axis=1)) < 0.03
        # on the correct side of the pelvis
        assert np.sign(np.nanmean(h[:, 2] - 0.5 * (vicon.markers["LASI"][:, 2]
                                                   + vicon.markers["RASI"][:, 2]))) == (
            1 if s == "Right" else -1)


def test_markerset_detection_and_missing_markers(vicon):
    assert detect_markerset(vicon.markers).name == "cgm2"
    ma = read_trial(shared_path("data", "c3d", "c3dorg_sample00_MotionAnalysis_Walk1.c3d"))
    lm = landmarks(ma)
    assert lm["markerset"] == "plug-in-gait" and lm["trunk"] is not None
    assert np.array_equal(lm["Right"]["toe"], ma.markers["R.TO"], equal_nan=True)
    partial = {k: v for k, v in vicon.markers.items() if k != "RKNE"}
    with pytest.raises(MissingMarkerError, match=r"RKNE.*cgm2|cgm2.*RKNE"):
        landmarks(partial, "cgm2")


def test_frames_mapping_and_right_handedness(vicon):
    R = parse_mapping("-y->X, z->Y")
    assert np.allclose(R, vicon.lab_to_isb) and np.linalg.det(R) == pytest.approx(1)
    with pytest.raises(InputShapeError):
        parse_mapping(np.diag([1.0, 1.0, -1.0]))
    raw = read_trial(shared_path("data", "c3d", "demotuBMC_Gait.c3d"))
    rot, report = lab_to_isb(raw)
    assert "vertical: lab +z" in report and "forward: lab -x" in report
    isb = raw.to_isb()
    v = np.nanmean(np.diff(isb.markers["VSAC"][:, 0])) * isb.point_rate
    assert v > 0.5  # walking along +X
    assert np.nanmean(isb.markers["RASI"][:, 2] - isb.markers["LASI"][:, 2]) > 0.1


def test_winter_segment_and_joint_angles():
    time, mk = winter_markers()
    rate = 1 / np.median(np.diff(time))
    mk = {k: butter(v, rate, cutoff=6.0) for k, v in mk.items()}
    lm = landmarks(mk)
    assert lm["markerset"] == "winter"
    seg = segment_angles(lm)
    j = joint_angles(seg, reference=0.0)
    stride = slice(0, 70)  # right toe-off to right toe-off
    knee = np.rad2deg(j["knee_flexion"][stride])
    assert 58 < knee.max() < 70  # swing peak
    assert np.argmax(knee) < 20  # early in the stride, i.e. in swing after toe-off
    thigh = np.rad2deg(seg["thigh"][stride])
    assert 15 < thigh.max() < 35 and -25 < thigh.min() < -5
    lengths = segment_lengths(lm)
    assert lengths["thigh"].std() < 0.005
    foot = np.linalg.norm(mk["RIGHT HEEL"][:, :2] - mk["RIGHT MT5"][:, :2], axis=1)
    assert foot.std() < 0.005
    assert lengths["shank"].std() < 0.012  # knee skin marker: the largest artefact
    q = pinocchio_q(j)
    assert np.allclose(q["q_knee"], -j["knee_flexion"])
    back = clinical_from_pinocchio(q)
    assert np.allclose(back["ankle_dorsiflexion"], j["ankle_dorsiflexion"])


def test_angle_signs_on_a_constructed_pose():
    hip, knee = np.array([[0, 0.9, 0]]), np.array([[0.2, 0.55, 0]])  # thigh swung forward
    ankle = np.array([[0.1, 0.2, 0]])
    lm = {"hip": hip, "knee": knee, "ankle": ankle, "heel": ankle + [-0.05, -0.05, 0],
          "toe": ankle + [0.15, 0.0, 0]}
    seg = segment_angles(lm)
    j = joint_angles(seg, reference=0.0)
    assert seg["thigh"][0] > 0 and j["hip_flexion"][0] > 0 and j["knee_flexion"][0] > 0
    assert seg["foot"][0] > 0
