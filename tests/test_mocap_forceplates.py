"""Force-platform wrenches computed with numpy against ezc3d's extraction and against physics."""

import ezc3d
import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.forceplates import force_unit, length_unit, moment_unit, plate_wrenches

FILES = ["c3dorg_sample00_MotionAnalysis_Walk1.c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d",
         "c3dorg_sample10_TYPE-2a.c3d", "c3dorg_sample10_TYPE-4a.c3d", "c3dorg_sample26_Capture0002.c3d",
         "c3dorg_sample26_Capture0008_Standing.c3d", "c3dorg_sample26_Standing_Hybrid_2.c3d",
         "c3dorg_sample26_Walking_Hybrid_2.c3d", "demotuBMC_Gait.c3d", "ezc3dTestFiles_BTS.c3d",
         "ezc3dTestFiles_FP_Type1.c3d"]
_CACHE = {}


def ezc(name_or_path):
    key = str(name_or_path)
    if key not in _CACHE:
        path = name_or_path if "/" in key else shared_path("data", "c3d", key)
        _CACHE[key] = ezc3d.c3d(str(path), extract_forceplat_data=True)
    return _CACHE[key]


def close(a, b, rel=1e-6):
    """Equal to ``rel`` of the larger signal's peak (a plate nobody stepped on compares at 1 unit)."""
    scale = max(np.abs(b).max(), 1.0)
    return np.abs(a - b).max() <= rel * scale


def plain(params):
    """The parameters as plain nested dicts (ezc3d's hold SWIG objects that cannot be copied)."""
    return {g: {k: {"value": np.copy(v["value"]) if not isinstance(v["value"], list) else list(v["value"])}
                for k, v in grp.items() if isinstance(v, dict) and "value" in v}
            for g, grp in params.items() if isinstance(grp, dict)}


def ezc3d_si(pl):
    return pl["force"].T * force_unit(pl["unit_force"]), pl["moment"].T * moment_unit(pl["unit_moment"])


@pytest.mark.parametrize("name", FILES)
def test_wrench_equals_ezc3d_extraction(name):
    c = ezc(name)
    ours = plate_wrenches(c["parameters"], c["data"]["analogs"][0], source=name)
    assert len(ours) == len(c["data"]["platform"]) > 0
    for w, pl in zip(ours, c["data"]["platform"], strict=True):
        force, moment = ezc3d_si(pl)
        assert close(w.force, force), (name, w.index)
        assert np.allclose(w.centre, pl["corners"].T.mean(axis=0) * length_unit(pl["unit_position"]))
        if w.type in (2, 4):
            assert close(w.moment, moment), (name, w.index)
        elif w.type == 1:
            # ezc3d's Type-1 moment is the negative of the one that gives its own CoP back
            assert close(w.moment, -moment), (name, w.index)
            fp, mp = w.force @ w.axes, w.moment @ w.axes
            loaded = np.abs(fp[:, 2]) > 0.5  # nobody steps on this file's plates: the signals are noise
            with np.errstate(divide="ignore", invalid="ignore"):
                cop = np.c_[-mp[:, 1] / fp[:, 2], mp[:, 0] / fp[:, 2], np.zeros(len(fp))] @ w.axes.T + w.centre
            ecop = pl["center_of_pressure"].T * length_unit(pl["unit_position"])
            assert loaded.any() and np.allclose(cop[loaded], ecop[loaded], atol=1e-9)


@pytest.mark.parametrize("name", ["c3dorg_sample26_Capture0002.c3d", "c3dorg_sample26_Walking_Hybrid_2.c3d"])
def test_type3_equals_ezc3d_where_origin_is_stored_below_the_surface(name, tmp_path):
    """With ORIGIN written as the standard has it (az0 < 0), ezc3d flips nothing and both agree."""
    c = ezc3d.c3d(str(shared_path("data", "c3d", name)))
    origin = np.asarray(c["parameters"]["FORCE_PLATFORM"]["ORIGIN"]["value"], float)
    assert (origin[2] > 0).all()  # as Qualisys stores it
    origin[2] = -origin[2]
    c["parameters"]["FORCE_PLATFORM"]["ORIGIN"]["value"] = origin
    c.write(str(tmp_path / "t.c3d"))
    c2 = ezc3d.c3d(str(tmp_path / "t.c3d"), extract_forceplat_data=True)
    ours = plate_wrenches(ezc(name)["parameters"], ezc(name)["data"]["analogs"][0])  # the original file
    for w, pl in zip(ours, c2["data"]["platform"], strict=True):
        force, moment = ezc3d_si(pl)
        assert close(w.force, force) and close(w.moment, moment)


def test_type3_centre_of_pressure_lies_under_the_stance_foot():
    """Physics: during stance the CoP is within a foot length of that foot's heel and toe markers."""
    c = ezc("c3dorg_sample26_Capture0002.c3d")
    labels = list(c["parameters"]["POINT"]["LABELS"]["value"])
    pts = c["data"]["points"][:3] / 1000.0
    for w in plate_wrenches(c["parameters"], c["data"]["analogs"][0]):
        fp, mp = w.force @ w.axes, w.moment @ w.axes
        stance = np.abs(fp[:, 2]) > 200  # analog rate = point rate (240 Hz) in this file
        cop = np.c_[-mp[:, 1] / fp[:, 2], mp[:, 0] / fp[:, 2], np.zeros(len(fp))] @ w.axes.T + w.centre
        dist = {}
        for side in "rl":
            heel, toe = (pts[:, labels.index(f"{side}_{m}"), :].T for m in ("heel", "toe"))
            mid = 0.5 * (heel + toe)
            dist[side] = np.nanmedian(np.linalg.norm((cop - mid)[stance, :2], axis=1))
        assert min(dist.values()) < 0.08, dist  # within 8 cm of the mid-foot (a foot is ~25 cm)
        assert max(dist.values()) > 0.25, dist  # and far from the other foot


def test_type2_and_type4_exports_of_one_recording_agree():
    """README: the same recording stored as Type 2 and as Type 4: peaks 521.6/582.8 vs 520.7/583.2 N."""
    peaks = {}
    for name in ("c3dorg_sample10_TYPE-2a.c3d", "c3dorg_sample10_TYPE-4a.c3d"):
        c = ezc(name)
        peaks[name] = [np.abs(w.force[:, 2]).max() for w in plate_wrenches(c["parameters"], c["data"]["analogs"][0])]
    assert peaks["c3dorg_sample10_TYPE-2a.c3d"] == pytest.approx([521.6, 582.8], abs=0.1)
    assert peaks["c3dorg_sample10_TYPE-4a.c3d"] == pytest.approx([520.7, 583.2], abs=0.1)


def test_unit_spellings_give_the_same_wrench():
    c = ezc("c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d")
    ref = plate_wrenches(c["parameters"], c["data"]["analogs"][0])[0]
    for f, m, mscale in (("nt", "ntmm", 1.0), ("N", "N.mm", 1.0), ("Newton", "N·mm", 1.0), ("N", "Nm", 1e-3)):
        params = plain(c["parameters"])
        params["ANALOG"]["UNITS"]["value"] = [f] * 3 + [m] * 3
        an = c["data"]["analogs"][0].copy()
        an[3:6] *= mscale
        w = plate_wrenches(params, an)[0]
        assert close(w.force, ref.force) and close(w.moment, ref.moment), (f, m)


def test_uncalibrated_volts_and_unknown_units_name_the_parameter():
    c = ezc("c3dorg_sample26_Capture0002.c3d")
    params = plain(c["parameters"])
    params["ANALOG"]["SCALE"]["value"] = np.ones_like(np.asarray(params["ANALOG"]["SCALE"]["value"]))
    with pytest.raises(FileFormatError, match="ANALOG:SCALE"):
        plate_wrenches(params, c["data"]["analogs"][0])
    c = ezc("c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d")
    for units in (["V"] * 6, ["N"] * 3 + ["furlong"] * 3):
        params = plain(c["parameters"])
        params["ANALOG"]["UNITS"]["value"] = units
        with pytest.raises(FileFormatError, match="ANALOG:UNITS"):
            plate_wrenches(params, c["data"]["analogs"][0])
    params = plain(c["parameters"])
    params["FORCE_PLATFORM"]["TYPE"]["value"] = np.array([5])
    with pytest.raises(FileFormatError, match="FORCE_PLATFORM:TYPE"):
        plate_wrenches(params, c["data"]["analogs"][0])


def test_unit_tables():
    assert [force_unit(u) for u in ("N", "nt", "NT", "kN", "lbf")] == pytest.approx([1, 1, 1, 1000, 4.4482216])
    assert [moment_unit(u) for u in ("Nmm", "ntmm", "N.mm", "N mm", "Nm", "N.m", "kNm")] == pytest.approx(
        [1e-3, 1e-3, 1e-3, 1e-3, 1, 1, 1000])
    assert moment_unit("V") is None and force_unit("Nmm") is None and length_unit("N") is None
