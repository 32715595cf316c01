"""``gaitdyn passive`` on bad and unusual input: one line on stderr, exit 2, nothing written; sweep summaries."""

import pytest

from gaitdyn.cli import main
from gaitdyn.errors import ConvergenceError
from gaitdyn.passive import find_gait, simplest_walker, simulate_step

BAD = [
    (["--slope", "3"], "--slope 3: give a unit: 3deg or 3rad"),
    (["--slope", "-3"], "--slope -3: give a unit: -3deg or -3rad"),
    (["--slope", "abc"], "cannot read --slope 'abc'"),
    (["--slope", "2rad"], "strictly between -90deg and 90deg"),
    (["--slope", "-90deg"], "strictly between -90deg and 90deg"),
    (["--slope", "nandeg"], "is not finite"),
    (["--slope", "0.009rad", "--sweep", "0.012:0.0195:0.0001"], "give a unit: 0.012:0.0195:0.0001deg or"),
    (["--slope", "0.009rad", "--sweep", "1:2deg"], "--sweep must be START:STOP:STEP"),
    (["--slope", "0.009rad", "--sweep", "1deg:2rad:0.5rad"], "take one unit"),
    (["--slope", "0.009rad", "--sweep", "0.02:0.01:0.001rad"], "START < STOP and STEP > 0"),
    (["--slope", "0.009rad", "--sweep", "0.01:0.02:0rad"], "START < STOP and STEP > 0"),
    (["--slope", "0.009rad", "--sweep", "0:1:0.0001rad"], "asks for 10001 slopes; at most 5000"),
    (["--slope", "0.009rad", "--sweep", "-0.1:1.6:0.1rad"], "strictly between -90deg and 90deg"),
    (["--slope", "0.009rad", "--sweep", "0.01:x:0.001rad"], "cannot read --sweep"),
    (["--slope", "0.009rad", "--steps", "0"], "--steps 0 is out of range: give a whole number from 1 to 1000"),
    (["--slope", "0.009rad", "--steps", "1001"], "--steps 1001 is out of range"),
    (["--slope", "0.009rad", "--steps", "3.5"], "--steps '3.5' is not a whole number"),
    (["--slope", "0.009rad", "--transient", "-1"], "--transient -1 is out of range: give a whole number from 0"),
    (["--slope", "0.009rad", "--record", "0"], "--record 0 is out of range"),
    (["--slope", "0.009rad", "--record", "many"], "--record 'many' is not a whole number"),
    (["--slope", "0.009rad", "--replay"], "--replay needs --steps N"),
    (["--slope", "0.009rad", "--params", "m=1"], "the simplest walker has no parameters"),
]


@pytest.mark.parametrize(("args", "message"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_one_line_exit_2_nothing_written(args, message, tmp_path, capsys):
    stem = tmp_path / "out"
    assert main(["passive", "simplest", *args, "-o", str(stem)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("gaitdyn passive: error: ") and message in err[0], err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("walker", "args", "message"), [
    ("compass", ["--params", "m=nan"], "positive and finite: m=nan"),
    ("compass", ["--params", "g=0"], "gravity must be positive and finite, got g=0"),
    ("compass", ["--params", "g=inf"], "gravity must be positive and finite, got g=inf"),
    ("kneed", ["--params", "m=1"], "unknown kneed parameter(s) m"),
    ("kneed", ["--params", "m_h"], "--params items must be k=v"),
    ("compass", ["--params", "m=five"], "--params m must be a number"),
    ("compass", ["--short"], "--short: only the simplest walker has a known short-period gait"),
])
def test_bad_walker_options_one_line(walker, args, message, capsys):
    assert main(["passive", walker, "--slope", "3deg", *args]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and message in err[0], err


@pytest.mark.parametrize("slope", [["--slope", "-0.009rad"], ["--slope=-0.009rad"], ["--slope", "-0.5deg"]])
def test_negative_slope_is_a_value_and_uphill_has_no_gait(slope, capsys):
    # a negative slope parses (not taken for an option); uphill, a passive walker gains no energy to
    # pay for the heel-strike losses, so there is no gait: a one-line refusal naming the slope
    assert main(["passive", "simplest", *slope]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "no periodic gait found" in err[0] and "at slope -0.00" in err[0], err


def test_sweep_names_the_slopes_where_the_walker_fell(tmp_path, capsys):
    # Garcia et al. (1998): the simplest walker's period-doubling cascade ends near gamma = 0.019;
    # beyond it there is no attracting gait and the walker falls
    stem = tmp_path / "bif"
    assert main(["passive", "simplest", "--slope", "0.009rad", "--sweep", "0.0178:0.0198:0.002rad",
                 "--transient", "60", "--record", "4", "-o", str(stem)]) == 0
    out = capsys.readouterr().out
    assert "period-one gait found at 2 of 2 slopes" in out
    assert "iterated step map: 1 of 2 slopes walked; fell at 0.0198 rad" in out
    rows = [r.split(",") for r in (tmp_path / "bif.csv").read_text().splitlines()[1:]]
    assert {r[0] for r in rows} == {"0.0178", "0.0198"}  # the grid as given, not 0.019799999999999998
    assert all((r[2] == "nan") == (r[0] == "0.0198") for r in rows)
    # a second integrator (DOP853 with event detection) from the same start falls as well
    w = simplest_walker()
    z = find_gait(w, 0.0198).state + w.symmetric_perturbation(1e-4)
    with pytest.raises(ConvergenceError, match="fell"):
        for _ in range(150):
            z = simulate_step(w, z, 0.0198).end
