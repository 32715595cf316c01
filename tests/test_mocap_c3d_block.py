"""The numpy reader of the C3D header, parameters and data section against ezc3d, and trials past 65,535 frames."""

import ezc3d
import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.c3d_block import frame_count, read_block, read_header, read_parameters

FILES = ["c3dorg_sample00_MotionAnalysis_Walk1.c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d",
         "c3dorg_sample10_TYPE-2a.c3d", "c3dorg_sample10_TYPE-4a.c3d", "c3dorg_sample26_Capture0002.c3d",
         "c3dorg_sample26_Walking_Hybrid_2.c3d", "demotuBMC_Gait.c3d", "ezc3dTestFiles_BTS.c3d",
         "ezc3dTestFiles_FP_Type1.c3d"]  # Intel and DEC processors, float and integer storage


@pytest.mark.parametrize("name", FILES)
def test_block_equals_ezc3d(name):
    path = shared_path("data", "c3d", name)
    c = ezc3d.c3d(str(path))
    xyz, analogs, first = read_block(path, c["parameters"])
    ref = c["data"]["points"][:3].transpose(2, 1, 0)
    ref = np.where((ref == 0).all(axis=2)[..., None], np.nan, ref)  # (0, 0, 0): an unseen marker
    assert xyz.shape == ref.shape and first == c["header"]["points"]["first_frame"] + 1
    assert np.allclose(xyz, ref, rtol=1e-6, atol=1e-9, equal_nan=True)
    assert np.allclose(analogs, c["data"]["analogs"][0], rtol=1e-6, atol=1e-9)


def write_long(path, n):
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c["parameters"]["POINT"]["LABELS"]["value"] = ("A", "B")
    pts = np.ones((4, 2, n))
    pts[0, 0] = np.arange(n)
    pts[3] = 0.0
    c["data"]["points"] = pts
    c.add_parameter("TRIAL", "ACTUAL_START_FIELD", [1, 0])
    c.add_parameter("TRIAL", "ACTUAL_END_FIELD", [n & 0xFFFF, n >> 16])
    c.write(str(path))


def test_a_70000_frame_trial_is_read_whole(tmp_path):
    path = tmp_path / "long.c3d"
    write_long(path, 70_000)
    c = ezc3d.c3d(str(path))
    assert c["data"]["points"].shape[2] == 65_535  # ezc3d stops at the 16-bit header count
    assert frame_count(path, c["parameters"]) == (1, 70_000)
    xyz, _, _ = read_block(path, c["parameters"])
    assert xyz.shape == (70_000, 2, 3)
    assert np.array_equal(xyz[:, 0, 0], np.arange(70_000.0))
    # a copy cut short is refused, not read as a shorter trial
    short = tmp_path / "short.c3d"
    short.write_bytes(path.read_bytes()[:-4000])
    with pytest.raises(FileFormatError, match="truncated"):
        read_block(short, c["parameters"])


@pytest.mark.parametrize("name", FILES)
def test_parameters_equal_ezc3d(name):
    path = shared_path("data", "c3d", name)
    ref = ezc3d.c3d(str(path))["parameters"]
    ours = read_parameters(path)
    compared = 0
    for group, params in ref.items():
        if not isinstance(params, dict):
            continue
        for key, entry in params.items():
            if not isinstance(entry, dict) or "value" not in entry or key == "__METADATA__":
                continue
            value = entry["value"]
            if key not in ours.get(group, {}):  # ezc3d adds empty defaults (ANALOG:FORMAT, BITS, ...)
                assert np.size(value) == 0, (group, key)
                continue
            mine = ours[group][key]["value"]
            if isinstance(value, list):
                assert mine == [str(s) for s in value], (group, key)
            else:
                assert np.shape(mine) == np.shape(value) and np.allclose(mine, value, equal_nan=True), (group, key)
            compared += 1
    assert compared > 20
    xyz, analogs, _ = read_block(path, ours)  # the block read from our own parameters
    assert xyz.shape[0] == ezc3d.c3d(str(path))["data"]["points"].shape[2]


@pytest.mark.parametrize("name", FILES)
def test_header_equals_ezc3d(name):
    path = shared_path("data", "c3d", name)
    ref, ours = ezc3d.c3d(str(path))["header"], read_header(path)
    assert ours == {group: {key: ref[group][key] for key in keys} for group, keys in ours.items()}
    assert set(ours["points"]) == {"size", "frame_rate", "first_frame", "last_frame"}
    assert ours["points"]["frame_rate"] > 0
