"""Marker-set presets, label normalisation and the `gaitdyn markers` command."""

import json

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.cli import main
from gaitdyn.commands.markers import file_labels
from gaitdyn.errors import MissingMarkerError
from gaitdyn.mocap import markersets as msets

# file -> preset that must match it with every landmark (None: no preset, the nearest is given)
EXPECTED = {
    "c3d/c3dorg_sample00_MotionAnalysis_Walk1.c3d": "plug-in-gait",
    "c3d/c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d": "cgm2",
    "c3d/c3dorg_sample10_TYPE-2a.c3d": "plug-in-gait",
    "c3d/demotuBMC_Gait.c3d": "plug-in-gait",
    "c3d/c3dorg_sample26_Capture0002.c3d": "qualisys",
    "c3d/c3dorg_sample26_Standing_Hybrid_2.c3d": "clusters",
    "c3d/ezc3dTestFiles_FP_Type1.c3d": "davis",
    "opensim_rajagopal/motion_capture_walk.trc": "opensim",
    "opensim_rajagopal/static_walk_1.trc": "opensim",
}

ISB_FULL_BODY = ["CV7", "L_SAE", "R_SAE"] + [f"{s}_{m}" for s in "LR" for m in (
    "IAS", "IPS", "FTC", "FLE", "FME", "TTC", "FAL", "TAM", "FCC", "FM1", "FM2", "FM5")]


def test_normalised_labels_find_the_markers_of_any_spelling():
    rng = np.random.default_rng(0)
    canonical = ["LASI", "RASI", "LPSI", "RPSI", "RKNE", "RANK", "RHEE", "RTOE", "LKNE", "LANK", "LHEE", "LTOE"]
    spelled = {f"Pat01:{lab[0].lower()} {lab[1:].lower()}": rng.normal(size=(4, 3)) for lab in canonical}
    lm = msets.landmarks(spelled, "plug-in-gait")
    assert np.array_equal(lm["Right"]["knee"], spelled["Pat01:r kne"])
    assert np.array_equal(lm["Left"]["toe"], spelled["Pat01:l toe"])
    # the hip regression resolves the pelvis markers through the same matching
    ref = msets.hip_joint_centre({k: spelled[f"Pat01:{k[0].lower()} {k[1:].lower()}"] for k in
                                  ("LASI", "RASI", "LPSI", "RPSI")}, "Right")
    assert np.allclose(lm["Right"]["hip"], ref)


@pytest.mark.parametrize("rel, preset", EXPECTED.items())
def test_every_shared_file_matches_its_family(rel, preset):
    labels = file_labels(shared_path("data", *rel.split("/")))
    best, lacking = msets.match_presets(labels)[0]
    assert (best.name, lacking) == (preset, [])


def test_cluster_walk_needs_its_static_trial_and_bts_lacks_the_ankle():
    walk = file_labels(shared_path("data", "c3d", "c3dorg_sample26_Walking_Hybrid_2.c3d"))
    static = file_labels(shared_path("data", "c3d", "c3dorg_sample26_Standing_Hybrid_2.c3d"))
    best, lacking = msets.match_presets(walk)[0]
    assert best.name == "clusters" and set(lacking) == {f"{s} {m}" for s in ("Right", "Left")
                                                        for m in ("knee", "ankle")}
    assert msets.match_presets(walk, static)[0] == (msets.PRESETS["clusters"], [])
    bts = file_labels(shared_path("data", "c3d", "ezc3dTestFiles_BTS.c3d"))
    assert msets.match_presets(bts)[0][0].name == "davis"
    assert msets.match_presets(bts)[0][1] == ["Right ankle", "Left ankle"]


def test_isb_landmark_names_with_side_prefixes():
    rng = np.random.default_rng(1)
    mk = {f"S3:{lab}": rng.normal(size=(5, 3)) for lab in ISB_FULL_BODY}
    assert msets.detect_markerset(mk).name == "isb"
    lm = msets.landmarks(mk)
    assert np.allclose(lm["Left"]["knee"], 0.5 * (mk["S3:L_FLE"] + mk["S3:L_FME"]))
    assert np.allclose(lm["Right"]["toe"], 0.5 * (mk["S3:R_FM1"] + mk["S3:R_FM5"]))
    assert msets.foot_labels("isb", mk) == {"Right": "S3:R_FCC", "Left": "S3:L_FCC"}


def test_no_preset_is_an_error_that_points_to_the_markers_command():
    with pytest.raises(MissingMarkerError, match="gaitdyn markers"):
        msets.detect_markerset(["A", "B", "C"])


def test_markers_command_prints_the_preset_and_writes_a_map_that_loads(tmp_path, capsys):
    path = shared_path("data", "c3d", "c3dorg_sample26_Capture0002.c3d")
    out = tmp_path / "map.json"
    assert main(["markers", str(path), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "marker set: qualisys (every landmark found)" in text and "r_knjntln" in text
    ms = msets.load_markerset(out)
    labels = file_labels(path)
    assert msets.used_labels(ms, labels) == msets.used_labels("qualisys", labels)


def test_markers_command_names_what_the_nearest_preset_lacks(tmp_path, capsys):
    path = shared_path("data", "c3d", "ezc3dTestFiles_BTS.c3d")
    out = tmp_path / "bts.json"
    assert main(["markers", str(path), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "nearest: davis, which lacks: Right ankle; Left ankle" in text
    template = json.loads(out.read_text())
    assert template["sides"]["Right"]["knee"] == "r knee 1"  # found labels are filled in
    assert isinstance(template["sides"]["Right"]["ankle"], list)  # lacking ones keep the candidates
    assert main(["markers", str(tmp_path / "none.c3d")]) == 2
