"""``gaitdyn moments`` and ``gaitdyn demo`` in-process (``main([...])``): settings reruns, leg3, output folders."""

import json

import numpy as np
import pytest

from gaitdyn.cli import main
from gaitdyn.io import OUTPUT_MARK


def _run(capsys, *args):
    """Exit status, stdout and stderr of ``gaitdyn ARGS`` run in-process (argparse's exit 2 included)."""
    try:
        status = main(list(args))
    except SystemExit as exc:  # a usage error, found while parsing
        status = exc.code
    out = capsys.readouterr()
    return status, out.out, out.err


def test_settings_json_reruns_the_result_bit_for_bit(synthetic_files, tmp_path, capsys):
    c3d = str(synthetic_files["c3d"])
    status, _, err = _run(capsys, "moments", c3d, "--cutoff", "8", "--max-gap", "0.05", "-o", str(tmp_path / "a"),
                          "--no-plots")
    assert status == 0, err
    settings = json.loads((tmp_path / "a" / "settings.json").read_text())
    assert settings["options"]["cutoff"] == 8.0 and settings["input"] == str(synthetic_files["c3d"].resolve())
    status, _, err = _run(capsys, "moments", "--settings", str(tmp_path / "a" / "settings.json"), "-o",
                          str(tmp_path / "b"), "--no-plots")
    assert status == 0, err
    assert (tmp_path / "a" / "moments.csv").read_bytes() == (tmp_path / "b" / "moments.csv").read_bytes()
    status, _, err = _run(capsys, "moments", c3d, "-o", str(tmp_path / "c"), "--no-plots")  # default 6 Hz
    assert status == 0, err
    assert (tmp_path / "a" / "moments.csv").read_bytes() != (tmp_path / "c" / "moments.csv").read_bytes()


def test_load_filter_wrench_gives_the_inverse_dynamics_of_its_written_files(synthetic_files, tmp_path, capsys):
    """``--load-filter wrench`` is saved in settings.json, and its moments are what ``--ik/--grf`` on its
    own ik.mot and grf.mot (filtered coordinates and ground reaction) computes; the default's differ
    from them (it filters each joint's share of the unfiltered loads)."""
    import gaitdyn as gd

    c3d = str(synthetic_files["c3d"])
    status, _, err = _run(capsys, "moments", c3d, "--load-filter", "wrench", "-o", str(tmp_path / "w"), "--no-plots")
    assert status == 0, err
    assert json.loads((tmp_path / "w" / "settings.json").read_text())["options"]["load_filter"] == "wrench"
    wrench = gd.compute_moments(c3d, load_filter="wrench")
    again = gd.compute_moments_opensim(tmp_path / "w" / "ik.mot", tmp_path / "w" / "grf.mot",
                                       tmp_path / "w" / "model.urdf", mass=wrench.mass)
    default = gd.compute_moments(c3d)
    for name, series in wrench.columns.items():
        if name.endswith("_moment_Nm"):
            both = np.isfinite(series) & np.isfinite(again.columns[name])
            assert both.mean() > 0.5 and np.abs(again.columns[name][both] - series[both]).max() < 1e-5, name
            assert np.nanmax(np.abs(default.columns[name] - series)) > 0.5, name


def test_leg3_left_as_in_the_readme(synthetic_files, tmp_path, capsys):
    """``gaitdyn moments trial.c3d --model leg3 --side left`` (README) once failed with KeyError 'Right'."""
    status, out, err = _run(capsys, "moments", str(synthetic_files["c3d"]), "--height", "1.80", "--mass", "72.6",
                            "--model", "leg3", "--side", "left", "-o", str(tmp_path / "out"))
    assert status == 0, err
    header = (tmp_path / "out" / "moments.csv").read_text().splitlines()[0].split(",")
    assert "knee_l_extension_moment_Nm" in header and not any("_r_" in h for h in header)
    sto = (tmp_path / "out" / "moments.sto").read_text()
    assert "hip_flexion_l_moment" in sto and "knee_angle_l_moment" in sto
    for png in ("angles.png", "moments.png", "grf.png"):
        assert (tmp_path / "out" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_settings_file_is_one_line_and_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "settings.json"
    bad.write_text(json.dumps({"job": "moments", "input": "x.c3d", "options": {"cutoff": -3}}))
    status, _, err = _run(capsys, "moments", "--settings", str(bad), "-o", str(tmp_path / "out"))
    assert status == 2 and "cutoff" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_demo_writes_one_gaitdyn_folder_and_keeps_user_folders(tmp_path, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    status, _, err = _run(capsys, "demo", "-o", str(mine))
    assert status == 2 and "not a gaitdyn output folder" in err and (mine / "notes.txt").read_text() == "keep"

    out = tmp_path / "demo"
    status, text, err = _run(capsys, "demo", "-o", str(out))
    assert status == 0, err
    assert (out / OUTPUT_MARK).exists() and not list(tmp_path.glob(".demo*"))
    for rel in ("subject_body7.urdf", "trial/synthetic_walk.c3d", "moments/moments.csv", "moments/replay.html",
                "moments/settings.json", "moments/moments.png", "passive/compass_replay.html"):
        assert (out / rel).is_file(), rel
    settings = json.loads((out / "moments" / "settings.json").read_text())
    assert settings["input"] == str((out / "trial" / "synthetic_walk.c3d").resolve())
    printed = dict(x.split() for x in text.split("RMS error (% of peak): ")[1].splitlines()[0].split(", "))
    # what the demo prints is the recovery of its own files (how good that is: test_datasets_recovery)
    from gaitdyn.datasets import read_truth, recovery_errors
    from gaitdyn.moments.pipeline import compute_moments

    trial = out / "trial"
    again = recovery_errors(compute_moments(trial / "synthetic_walk.c3d"), read_truth(trial / "truth.csv"))
    assert set(printed) == set(again) and len(again) == 6
    assert all(abs(float(printed[k]) - again[k]) <= 0.05 for k in again)
    assert np.isfinite(np.loadtxt(out / "moments" / "moments.csv", delimiter=",", skiprows=1)).any()


@pytest.mark.parametrize("args", [["moments", "-o", "x"], ["moments", "--ik", "ik.mot", "-o", "x"]])
def test_moments_needs_an_input(args, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, _, err = _run(capsys, *args)
    assert status == 2 and len(err.strip().splitlines()) == 1 and not (tmp_path / "x").exists()


def test_the_opensim_path_refuses_options_it_cannot_apply_and_applies_its_cutoff(synthetic_files, tmp_path, capsys):
    """``--ik/--grf/--urdf`` takes its model, coordinates and forces from the files: a height, sex,
    marker set, load filter or settings file given with them would be ignored, so each is refused
    (exit 2, one line naming it, nothing written). ``--cutoff`` applies there (the coordinates
    and forces filtered first): at 4 Hz the moments differ from the files' own."""
    status, _, err = _run(capsys, "moments", str(synthetic_files["c3d"]), "-o", str(tmp_path / "run"), "--no-plots")
    assert status == 0, err
    files = [str(tmp_path / "run" / f) for f in ("ik.mot", "grf.mot", "model.urdf")]
    base = ["moments", "--ik", files[0], "--grf", files[1], "--urdf", files[2], "--mass", "72.6", "--no-plots"]
    for extra in (["--height", "1.7"], ["--sex", "female"], ["--load-filter", "wrench"], ["--markers", "isb"],
                  ["--settings", str(tmp_path / "run" / "settings.json")]):
        status, _, err = _run(capsys, *base, *extra, "-o", str(tmp_path / "refused"))
        assert status == 2 and f"{extra[0]} does not apply to --ik" in err, (extra, err)
        assert len(err.strip().splitlines()) == 1 and not (tmp_path / "refused").exists()
    for name, extra in (("own", []), ("at4", ["--cutoff", "4"])):
        status, _, err = _run(capsys, *base, *extra, "-o", str(tmp_path / name))
        assert status == 0, err
    own, at4 = (np.genfromtxt(tmp_path / n / "moments.csv", delimiter=",", names=True) for n in ("own", "at4"))
    both = np.isfinite(own["knee_r_extension_moment_Nm"]) & np.isfinite(at4["knee_r_extension_moment_Nm"])
    assert both.any()
    assert np.abs(own["knee_r_extension_moment_Nm"][both] - at4["knee_r_extension_moment_Nm"][both]).max() > 1.0
