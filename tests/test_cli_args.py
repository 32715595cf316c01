"""Numeric options in bounds, file arguments that exist, usage errors in one line, through ``gaitdyn``."""

import signal

import pytest

from gaitdyn.cli import main, stop_on_signals


def _refused(capsys, argv, *words):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for w in words:
        assert w in lines[0], err
    return lines[0]


@pytest.fixture
def trial(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "walk.c3d").write_bytes(b"")  # only its existence is checked before the values
    return "walk.c3d"


@pytest.mark.parametrize(("option", "value", "words"), [
    ("--max-gap", "-1", ["argument --max-gap: must be 0 or more, got '-1'"]),
    ("--cutoff", "0", ["argument --cutoff: must be a number above 0, got '0'"]),
    ("--cutoff", "nan", ["argument --cutoff: must be a finite number"]),
    ("--load-filter", "cop", ["argument --load-filter: invalid choice: 'cop'"]),
    ("--mass", "0", ["argument --mass: must be a number above 0"]),
    ("--mass", "-70", ["argument --mass: must be a number above 0"]),
    ("--height", "inf", ["argument --height: must be a finite number"]),
    ("--height", "tall", ["argument --height: must be a number, got 'tall'"]),
    ("--urdf", "", ["argument --urdf: is empty: give a file path"]),
    ("--urdf", "missing.urdf", ["argument --urdf: file missing.urdf does not exist"]),
    ("--urdf", ".", ["argument --urdf: . is a folder, not a file"]),
])
def test_moments_options_out_of_bounds(capsys, trial, tmp_path, option, value, words):
    line = _refused(capsys, ["moments", trial, option, value, "-o", "out"], "gaitdyn moments: error:", *words)
    assert "needs --mass" not in line and "rate/2" not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["walk.c3d"]


def test_model_bounds_and_usage_errors_are_one_line(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _refused(capsys, ["model", "--height", "1.8", "--mass", "0"], "argument --mass: must be a number above 0")
    _refused(capsys, ["model", "--height", "1.8"], "the following arguments are required: --mass",
             "(see gaitdyn model --help)")
    _refused(capsys, ["model", "--height", "1.8", "--mass", "70", "-o", "no/such/folder/s.urdf"],
             "argument -o/--output: output folder no/such/folder does not exist")
    _refused(capsys, ["nosuchcommand"], "gaitdyn: error: argument COMMAND: invalid choice")
    assert list(tmp_path.iterdir()) == []


def test_model_without_output_writes_the_default_name_and_says_so(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["model", "--height", "1.8", "--mass", "72.6"]) == 0
    assert "wrote body7 URDF to subject.urdf" in capsys.readouterr().out
    assert (tmp_path / "subject.urdf").read_text().lstrip().startswith("<")


def test_signal_handlers_are_put_back_after_a_run():
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # as a background job inherits it
    try:
        with stop_on_signals():
            assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
            with pytest.raises(KeyboardInterrupt):
                signal.raise_signal(signal.SIGTERM)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, before[0])
    assert signal.getsignal(signal.SIGTERM) == before[1]


def test_the_console_script_runs_main_then_freezes_the_collector_for_the_exit(monkeypatch, capsys):
    """The installed ``gaitdyn`` is :func:`gaitdyn.cli.console`: main's status, then the collector
    frozen, so that the interpreter's shutdown skips its final collections (about 0.3 s a run)."""
    import gc
    from importlib.metadata import entry_points

    from gaitdyn.cli import console

    (script,) = entry_points(group="console_scripts", name="gaitdyn")
    assert script.value == "gaitdyn.cli:console"
    monkeypatch.setattr("sys.argv", ["gaitdyn", "model", "--height", "0.2", "--mass", "70", "--sex", "male"])
    assert gc.get_freeze_count() == 0
    try:
        assert console() == 2
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()
    assert "height" in capsys.readouterr().err
