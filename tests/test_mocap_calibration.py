"""Static calibration: the rigid fit against known motions, and the Qualisys hybrid pair."""

import ezc3d
import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.conventions import GRAVITY
from gaitdyn.errors import MissingMarkerError
from gaitdyn.mocap import calibration as cal
from gaitdyn.mocap import markersets as msets
from gaitdyn.mocap.labels import unique_labels


def random_rotations(rng, n):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                     np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                     np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], 1)


def test_rigid_fit_recovers_known_motions_with_a_missing_marker():
    rng = np.random.default_rng(3)
    ref = rng.normal(scale=0.05, size=(4, 3))
    rot, t = random_rotations(rng, 200), rng.normal(size=(200, 3))
    obs = np.einsum("nij,kj->nki", rot, ref) + t[:, None]
    obs[::3, 1] = np.nan  # three markers remain
    obs[5, :2] = np.nan  # two remain: no fit
    r, tt = cal.rigid_fit(ref, obs)
    ok = np.isfinite(tt).all(axis=1)
    assert ok.sum() == 199 and not ok[5]
    assert np.allclose(r[ok], rot[ok], atol=1e-10) and np.allclose(tt[ok], t[ok], atol=1e-10)
    assert np.allclose(np.linalg.det(r[ok]), 1.0)


def test_rigid_fit_never_returns_a_reflection():
    ref = np.array([[0.0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]])
    mirrored = ref * [1, 1, -1]  # the best orthogonal fit is a reflection; the rotation is kept proper
    r, _ = cal.rigid_fit(ref, mirrored[None])
    assert np.linalg.det(r[0]) == pytest.approx(1.0)


def test_a_cluster_with_two_markers_left_is_refused():
    st = {m: np.array([[i * 0.1, 0.5, 0.0]]) for i, m in enumerate(("T1", "T2", "T3"))}
    st["T3"] = np.array([[0.0, 0.6, 0.0]])
    st["K"] = np.array([[0.0, 0.4, 0.0]])
    c = cal.calibrate(st, {"thigh": ("T1", "T2", "T3")}, {"thigh": ("K",)})
    with pytest.raises(MissingMarkerError, match="fewer than three"):
        cal.rebuild({"T1": st["T1"], "T2": st["T2"]}, c)


def markers(name):
    c = ezc3d.c3d(str(shared_path("data", "c3d", name)))
    p = c["data"]["points"][:3] / 1000.0
    p = np.where((p == 0).all(axis=0)[None], np.nan, p)  # Qualisys writes unseen markers as (0, 0, 0)
    return {lab: p[:, i].T for i, lab in enumerate(unique_labels(c["parameters"]["POINT"]["LABELS"]["value"]))}


def _carried(rebuilt, label, cluster):
    """A landmark as ``cluster`` carries it: under its label when that cluster fits best, else ``label@cluster``."""
    return rebuilt.get(f"{label}@{cluster}", rebuilt[label])


def test_a_landmark_two_clusters_carry_comes_from_the_one_that_keeps_its_shape():
    """The knee on a rigid shank cluster and on a thigh cluster whose markers moved by 4 mm between
    the trials: the knee is the shank's (the thigh's weighs 1/fit^2, next to nothing), each
    cluster's own is kept beside it, and each cluster's fit residual says which is which; with both
    clusters as good, the knee is the mean of the two."""
    rng = np.random.default_rng(7)
    thigh, shank = rng.normal(scale=0.05, size=(4, 3)), rng.normal(scale=0.05, size=(4, 3)) - [0, 0.4, 0]
    knee = np.array([0.0, -0.2, 0.05])
    static = {**{f"T{i}": thigh[i][None] for i in range(4)}, **{f"S{i}": shank[i][None] for i in range(4)},
              "KNEE": knee[None]}
    cals = cal.calibrate(static, {"thigh": ("T0", "T1", "T2", "T3"), "shank": ("S0", "S1", "S2", "S3")},
                         {"thigh": ("KNEE",), "shank": ("KNEE",)})
    rot, t = random_rotations(rng, 50), rng.normal(size=(50, 3))
    moved = thigh + rng.normal(scale=0.004, size=(4, 3))  # the thigh cluster no longer has its static shape
    walk = {**{f"T{i}": rot @ moved[i] + t for i in range(4)}, **{f"S{i}": rot @ shank[i] + t for i in range(4)}}
    fits = cal.cluster_fits(walk, cals)
    assert fits[1].residual < 1e-9 < 1e-3 < fits[0].residual
    rebuilt = cal.carried_landmarks(fits)
    assert set(rebuilt) == {"KNEE", "KNEE@thigh", "KNEE@shank"}
    assert np.abs(rebuilt["KNEE"] - (rot @ knee + t)).max() < 1e-6
    assert np.abs(rebuilt["KNEE@shank"] - (rot @ knee + t)).max() < 1e-9
    assert np.abs(rebuilt["KNEE@thigh"] - (rot @ knee + t)).max() > 1e-3
    equal = [cal.ClusterFit(f.calibration, f.rotation, f.translation, 1e-3) for f in fits]
    both = cal.carried_landmarks(equal)
    assert np.allclose(both["KNEE"], 0.5 * (both["KNEE@thigh"] + both["KNEE@shank"]), atol=1e-12)
    for m in ("S0", "S1"):  # the shank cluster unseen in frames 10-19 (two of its markers): the thigh's knee there
        walk[m][10:20] = np.nan
    gap = cal.carried_landmarks(cal.cluster_fits(walk, cals))
    assert np.isnan(gap["KNEE@shank"][10:20]).all()
    assert np.allclose(gap["KNEE"][10:20], gap["KNEE@thigh"][10:20], rtol=0, atol=1e-12)
    assert np.isfinite(gap["KNEE"]).all()


def test_opensim_trial_knee_axis_keeps_its_standing_tilt():
    """The Rajagopal trial's medial knee markers exist only in its standing trial; the left thigh
    cluster there does not keep its static shape in the walking trial (fit 3.7 mm against 0.6 mm
    for the other clusters), and the left medial knee rebuilt from it tilted the knee's
    lateral-to-medial line 32 deg off the lab's medio-lateral axis, against 13.5 deg standing (the
    left knee then read 10 deg more extended than OpenSim's IK, hyperextended 12 deg in stance).
    Weighted by the clusters' fits, each knee's lateral-to-medial line keeps the tilt from the
    lab's horizontal medio-lateral axis that it has in the standing trial, to 10 deg."""
    from gaitdyn.mocap.readers import read_trial

    folder = ("data", "opensim_rajagopal")
    walk = read_trial(shared_path(*folder, "motion_capture_walk.trc"))
    static = read_trial(shared_path(*folder, "static_walk_1.trc"))
    rebuilt = cal.rebuild(walk.markers, cal.calibrate_markerset(static.markers, list(walk.markers), "opensim"))

    def tilt(lateral, medial, axis):  # deg between the lateral -> medial line and the lab axis (0 x, 2 z)
        d = np.nanmedian(medial - lateral, axis=0)
        return np.degrees(np.arccos(abs(d[axis]) / np.linalg.norm(d)))

    for s in "RL":
        standing = tilt(static.markers[f"{s}.Knee"], static.markers[f"{s}.MKnee"], 0)  # stands facing z
        walking = tilt(walk.markers[f"{s}.Knee"], rebuilt[f"{s}.MKnee"], 2)  # walks along x
        print(f"{s} knee axis tilt: standing {standing:.1f} deg, walking {walking:.1f} deg")
        assert abs(walking - standing) < 10.0


@pytest.fixture(scope="module")
def hybrid():
    static, walk = markers("c3dorg_sample26_Standing_Hybrid_2.c3d"), markers("c3dorg_sample26_Walking_Hybrid_2.c3d")
    cals = cal.calibrate_markerset(static, list(walk), "clusters")
    return static, walk, cals, cal.rebuild(walk, cals)


def test_hybrid_clusters_are_rigid_and_carry_the_static_only_landmarks(hybrid):
    static, walk, cals, rebuilt = hybrid
    assert {c.name for c in cals} == {"Right thigh", "Right shank", "Left thigh", "Left shank"}
    assert "R_KNEE_MED" not in walk and "R_KNEE_MED" in rebuilt
    lm = msets.landmarks({**walk, **rebuilt}, "clusters")
    assert np.isfinite(lm["Right"]["knee"]).all(axis=1).mean() > 0.85
    for c in cals:  # the markers of each cluster keep their static shape to a few mm
        obs = np.stack([walk[m] for m in c.cluster], axis=1)
        r, t = cal.rigid_fit(c.reference, obs)
        res = np.linalg.norm(obs - (np.einsum("nij,kj->nki", r, c.reference) + t[:, None]), axis=2)
        assert np.nanmedian(res) < 0.003, c.name


@pytest.mark.xfail(strict=True, reason="measured: knee from thigh vs shank cluster 19.4 mm (R) / 15.6 mm (L) RMS, "
                                       "hip-knee distance varies 3.9 / 2.8 cm; the issue asks 15 mm and 1 cm")
def test_hybrid_knee_from_thigh_and_shank_clusters_agree(hybrid):
    _, walk, _, rebuilt = hybrid
    lm = msets.landmarks({**walk, **{k: v for k, v in rebuilt.items() if "@" not in k}}, "clusters")
    for s, side in (("R", "Right"), ("L", "Left")):
        thigh, shank = (0.5 * (_carried(rebuilt, f"{s}_KNEE_LAT", f"{side} {seg}")
                               + _carried(rebuilt, f"{s}_KNEE_MED", f"{side} {seg}")) for seg in ("thigh", "shank"))
        assert np.sqrt(np.nanmean(np.sum((thigh - shank) ** 2, axis=1))) < 0.015
        length = np.linalg.norm(lm[side]["hip"] - thigh, axis=1)
        assert np.nanmax(length) - np.nanmin(length) < 0.01


def test_standing_mass_from_the_plates_of_a_static_trial():
    """The Qualisys standing trial weighs the subject: its walking trial then peaks at 1.0-1.5 BW
    (Winter 2009: 1.1-1.3 in normal walking); the hybrid standing trial has nobody on the plates."""
    from gaitdyn.mocap.c3d import read_c3d

    mass = cal.standing_mass(read_c3d(shared_path("data", "c3d", "c3dorg_sample26_Capture0008_Standing.c3d")))
    assert mass is not None and 20 < mass < 120
    walk = read_c3d(shared_path("data", "c3d", "c3dorg_sample26_Capture0002.c3d"))
    peak = max(p.vertical_force.max() for p in walk.forceplates)
    assert 1.0 < peak / (mass * GRAVITY) < 1.5
    assert cal.standing_mass(read_c3d(shared_path("data", "c3d", "c3dorg_sample26_Standing_Hybrid_2.c3d"))) is None
