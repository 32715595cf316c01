"""Anthropometric scaling against the published tables in ../shared/reference/anthropometry."""

import csv

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.anthropometry.tables import de_leva_rows, dempster_rows, winter_length_fractions
from gaitdyn.errors import SubjectParameterError


def _reference_rows(name):
    with open(shared_path("reference", "anthropometry", name)) as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def test_package_tables_equal_the_reference_tables():
    ref = _reference_rows("de_leva_1996_table4.csv")
    assert [dict(r) for r in ref] == [dict(r) for r in de_leva_rows()]
    ref = {r["segment"]: r for r in _reference_rows("winter_2009_table4_1_dempster.csv")}
    assert ref == dempster_rows()
    ref = {r["name"]: float(r["fraction_of_H"]) for r in _reference_rows("winter_2009_fig4_1_segment_lengths.csv")}
    assert ref == winter_length_fractions()


def test_de_leva_male_reference_subject_matches_table_4():
    """The printed table for the reference subject (1741 mm, 73.0 kg): thigh 14.16 %, 422.2 mm, 40.95 %."""
    p = segment_parameters(1.741, 73.0, "male")
    rows = {(r["origin"], r["other"]): r for r in _reference_rows("de_leva_1996_table4.csv")}
    for seg, key in (("thigh", ("HJC", "KJC")), ("shank", ("KJC", "LMAL")), ("foot", ("HEEL", "TTIP"))):
        row = rows[key]
        s = p[seg]
        assert s.mass == pytest.approx(float(row["mass_pct_M"]) / 100 * 73.0, rel=1e-6, abs=1e-6)
        assert s.length == pytest.approx(float(row["length_mm_M"]) / 1000, abs=1e-6)
        assert s.com == pytest.approx(float(row["com_pct_from_origin_M"]) / 100 * float(row["length_mm_M"]) / 1000,
                                      abs=1e-6)
        r_trans = float(row["r_trans_pct_M"]) / 100 * s.length
        assert s.izz == pytest.approx(s.mass * r_trans**2, rel=1e-9)
    thigh = p["thigh"]
    assert thigh.mass / 73.0 == pytest.approx(0.1416, abs=1e-9)
    assert thigh.length == pytest.approx(0.4222, abs=1e-9)
    assert thigh.com / thigh.length == pytest.approx(0.4095, abs=1e-9)


def test_de_leva_female_uses_the_corrected_values():
    """The known slips of other copies: female shank KJC-LMAL is 432.3 mm; head 6.68 %."""
    p = segment_parameters(1.735, 61.9, "female")
    assert p["shank"].length == pytest.approx(0.4323, abs=1e-9)
    total_frac = 0.9999  # de Leva female fractions add up to 99.99 %: normalised to the body mass
    assert p["thigh"].mass == pytest.approx(0.1478 * 61.9 / total_frac, rel=1e-9)


def test_lengths_scale_with_height_and_masses_with_mass():
    a = segment_parameters(1.2, 40.0, "male")
    b = segment_parameters(2 * 1.2, 3 * 40.0, "male")
    for name in a.segments:
        assert b[name].length == pytest.approx(2 * a[name].length, rel=1e-12)
        assert b[name].mass == pytest.approx(3 * a[name].mass, rel=1e-12)
        assert b[name].izz == pytest.approx(12 * a[name].izz, rel=1e-12)


def test_dempster_uses_winter_lengths():
    h, m = 1.80, 80.0
    p = segment_parameters(h, m, table="dempster")
    assert p["thigh"].length == pytest.approx(0.245 * h)
    assert p["shank"].length == pytest.approx(0.246 * h)
    assert p["foot"].length == pytest.approx(0.152 * h)
    assert p["thigh"].mass == pytest.approx(0.100 * m)
    assert p["thigh"].com == pytest.approx(0.433 * 0.245 * h)
    assert p["thigh"].izz == pytest.approx(0.100 * m * (0.323 * 0.245 * h) ** 2)
    assert p["hat"].mass == pytest.approx(0.678 * m)


def test_hat_is_the_lumped_head_arms_trunk():
    """HAT mass is the sum of its parts; its inertia about its CoM exceeds the parts' own (parallel axes)."""
    p = segment_parameters(1.741, 73.0, "male")
    parts_pct = 6.94 + 43.46 + 2 * (2.71 + 1.62 + 0.61)
    assert p["hat"].mass == pytest.approx(parts_pct / 100 * 73.0, rel=1e-9)
    trunk_izz = 0.4346 * 73.0 * (0.306 * 0.6033) ** 2  # CERV-MIDH trunk alone, r_trans 30.6 %
    assert p["hat"].izz > trunk_izz
    # CoM between the trunk's own CoM height and the vertex
    assert 0.3 * p["hat"].length < p["hat"].com < 0.6 * p["hat"].length


@pytest.mark.parametrize("table", ["de_leva", "dempster"])
@pytest.mark.parametrize("sex", ["male", "female"])
def test_inertias_are_physical(table, sex):
    p = segment_parameters(1.70, 65.0, sex, table)
    for s in p.segments.values():
        i = np.array(s.inertia)
        assert (i > 0).all()
        assert i.sum() - 2 * i.max() >= -1e-15  # triangle inequality on principal moments


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"height": 0.0, "mass": 70.0}, "height"),
        ({"height": 2.6, "mass": 70.0}, "height"),
        ({"height": float("nan"), "mass": 70.0}, "height"),
        ({"height": 1.7, "mass": -1.0}, "mass"),
        ({"height": 1.7, "mass": 400.0}, "mass"),
        ({"height": 1.7, "mass": 70.0, "sex": "other"}, "sex"),
        ({"height": 1.7, "mass": 70.0, "table": "zatsiorsky"}, "table"),
    ],
)
def test_bad_subject_parameters_are_refused(kwargs, word):
    with pytest.raises(SubjectParameterError, match=word):
        segment_parameters(**kwargs)
