"""The public face: ``import gaitdyn as gd``, its vocabulary (conventions), options, readers and results."""

import io
import shutil
import subprocess
import sys
import tokenize
from pathlib import Path

import numpy as np
import pytest

import gaitdyn as gd
from gaitdyn.conventions import MOMENT_SIGNS, Side, column_name, parse_column, parse_joint
from gaitdyn.errors import FileFormatError, InputShapeError, SettingsError, SubjectParameterError
from gaitdyn.mocap.c3d import read_c3d
from gaitdyn.moments.options import read_settings

ROOT = Path(__file__).resolve().parents[1]


def test_import_is_light_and_names_load_on_use():
    code = ("import sys, gaitdyn as gd; heavy = [m for m in ('numpy', 'pinocchio', 'casadi') if m in sys.modules]; "
            "gd.Subject; gd.read_trial; gd.compute_moments; gd.MomentsOptions; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    with pytest.raises(AttributeError):
        gd.no_such_name  # noqa: B018


def test_standard_gravity_is_written_once():
    """ISO 80000-3's standard gravity, 9.80665 m/s^2: a number only in conventions.py (docstrings may cite it)."""
    assert gd.GRAVITY == 9.80665
    found = []
    for path in (ROOT / "gaitdyn").rglob("*.py"):
        for tok in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
            if tok.type == tokenize.NUMBER and tok.string in ("9.80665", "9.81"):
                found.append(f"{path.relative_to(ROOT)}:{tok.start[0]}")
    assert found == ["gaitdyn/conventions.py:" + str(_line_of("GRAVITY = 9.80665"))]


def _line_of(text):
    lines = (ROOT / "gaitdyn" / "conventions.py").read_text().splitlines()
    return next(i + 1 for i, line in enumerate(lines) if line.startswith(text))


@pytest.mark.parametrize("word", ["r", "R", "right", "Right", " RIGHT "])
def test_side_parses_every_spelling(word):
    assert Side.parse(word) is Side.RIGHT and Side.parse(word).code == "r" and Side.RIGHT == "Right"


def test_side_and_names_refuse_what_they_cannot_know():
    for bad in ("up", "", "rl"):
        with pytest.raises(InputShapeError):
            Side.parse(bad)
    for bad in ("knee", "knee_x", "_r"):
        with pytest.raises(InputShapeError):
            parse_joint(bad)
    for bad in ("time_s", "knee_x_flexion_deg", "knee_r_flexion_furlong"):
        with pytest.raises(InputShapeError):
            parse_column(bad)


def test_moment_signs_are_the_clinical_ones():
    """Winter's convention: an internal knee extensor is +tau about +Z; hip extensor and plantarflexor are -tau."""
    assert {j: s for j, (_, s) in MOMENT_SIGNS.items()} == {"hip": -1.0, "knee": 1.0, "ankle": -1.0}


def test_moments_options_check_and_round_trip():
    opts = gd.MomentsOptions(height=1.7, cutoff=8.5, max_gap=0.0, side="left", model="leg3",
                             lab_mapping=np.eye(3), markers={"sides": {}})
    again = gd.MomentsOptions.from_json(opts.to_json())
    assert again == opts and again.lab_mapping == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    for bad in ({"cutoff": 0.0}, {"cutoff": -1.0}, {"cutoff": float("nan")}, {"max_gap": -0.01},
                {"cop_threshold": -1.0}, {"hip_method": "guess"}, {"allow_no_plates": "yes"},
                {"lab_mapping": np.eye(2)}, {"markers": 3}, {"load_filter": "cop"}):
        with pytest.raises(SettingsError):
            gd.MomentsOptions(**bad)
    for bad in ({"model": "body5"}, {"side": "up"}, {"height": 3.0}, {"mass": 5.0}, {"sex": "x"}):
        with pytest.raises(SubjectParameterError):
            gd.MomentsOptions(**bad)
    with pytest.raises(SettingsError, match="cutof"):
        gd.MomentsOptions.from_dict({"cutof": 6.0})
    with pytest.raises(SettingsError):
        gd.MomentsOptions.from_json("{not json")


def test_subject_delegates_to_the_tables_and_builders():
    s = gd.Subject(1.80, 72.6, "female", "de_leva")
    ref = gd.segment_parameters(1.80, 72.6, "female", "de_leva")
    assert s.parameters == ref
    model = s.model("body7").load().model
    assert model.nq == 10
    assert sum(i.mass for i in model.inertias) == pytest.approx(72.6, rel=1e-9)  # the whole body, once
    assert "hip_l" not in s.model("leg3", side="r").urdf
    with pytest.raises(SubjectParameterError):
        gd.Subject(3.5, 70)
    with pytest.raises(SubjectParameterError):
        s.model("body9")


def test_read_trial_picks_the_reader_by_content(synthetic_files, tmp_path):
    c3d = synthetic_files["c3d"]
    renamed = tmp_path / "walk.dat"
    shutil.copy(c3d, renamed)
    a, b = gd.read_trial(c3d), gd.read_trial(renamed)
    ref = read_c3d(c3d)
    for t in (a, b):
        assert list(t.markers) == list(ref.markers)
        np.testing.assert_array_equal(t.markers["RHEE"], ref.markers["RHEE"])
    text = tmp_path / "walk.c3d"
    text.write_text("hello")
    with pytest.raises(FileFormatError, match="not a C3D"):
        gd.read_trial(text)
    other = tmp_path / "walk.xyz"
    other.write_text("hello")
    with pytest.raises(FileFormatError, match="walk.xyz"):
        gd.read_trial(other)
    with pytest.raises(FileFormatError, match="no such file"):
        gd.read_trial(tmp_path / "none.c3d")


@pytest.fixture(scope="module")
def result(synthetic_files):
    return gd.compute_moments(synthetic_files["c3d"], gd.Subject(1.80, 72.6), gd.MomentsOptions(cutoff=6.0))


def test_result_cycles_are_the_generated_gait(result, synthetic_trial):
    """Each cycle starts, and its foot leaves the ground, where the generator's own vertical ground reaction of
    that foot crosses the plates' 20 N threshold (the trial's last strike has no plate: not checked)."""
    t = synthetic_trial.time
    assert {c.side for c in result.cycles} == {Side.RIGHT, Side.LEFT} and len(result.cycles) == 4
    for c in result.cycles:
        assert isinstance(c, gd.Cycle) and c.on_plate
        loaded = synthetic_trial.grf[c.side.code][:, 1] > 20.0
        rises = t[1:][loaded[1:] & ~loaded[:-1]]
        strike = rises[np.abs(rises - c.start).argmin()]
        off = t[~loaded & (t > strike)][0]
        assert c.start == pytest.approx(strike, abs=0.015) and c.foot_off == pytest.approx(off, abs=0.015)
    assert len(result.cycles_of("l")) == 2 and result.cycles_of("r", on_plate=False) == ()


def test_result_moment_is_the_named_column(result):
    for joint, (word, _) in MOMENT_SIGNS.items():
        for side in Side:
            name = f"{joint}_{side.code}_{word}_moment_Nm"
            np.testing.assert_array_equal(result.moment(joint, side), result.columns[name])
            np.testing.assert_allclose(result.moment(joint, side, per_kg=True) * 72.6, result.moment(joint, side),
                                       rtol=1e-12)
    assert all(column_name(*vars(parse_column(n)).values()) == n for n in result.columns)
    with pytest.raises(InputShapeError):
        result.moment("elbow", "r")


def test_result_saves_its_settings(result, synthetic_files, tmp_path):
    paths = result.save(tmp_path / "out")
    settings = read_settings(paths["settings"])
    assert settings.options == result.options and settings.options.height == 1.80
    assert Path(settings.input) == synthetic_files["c3d"].resolve() and settings.version == gd.__version__
    assert not any(p.suffix == ".png" for p in (tmp_path / "out").iterdir())  # the computation draws nothing


def test_options_the_pipeline_refuses(synthetic_files):
    with pytest.raises(SettingsError, match="half the marker rate"):
        gd.compute_moments(synthetic_files["c3d"], options=gd.MomentsOptions(cutoff=50.0))
    with pytest.raises(SubjectParameterError, match="both"):
        gd.compute_moments(synthetic_files["c3d"], gd.Subject(1.8, 72.6), gd.MomentsOptions(mass=70.0))
