"""The batch's parts without a cluster: sources, the lazy CLI, linear-time cycle and event steps."""

import subprocess
import sys

import numpy as np
import pytest

from gaitdyn.batch.sources import BatchSourceError, collect_trials
from gaitdyn.cli import COMMANDS, build_parser
from gaitdyn.mocap.events import normalise_cycle, unmatched
from gaitdyn.mocap.trial import Event


def _touch(path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"")
    return path


def test_sources_folders_globs_manifest_subjects(tmp_path):
    for s in ("s01", "s02"):
        _touch(tmp_path / "lab" / s / "walk_1.c3d")
    _touch(tmp_path / "lab" / "s02" / "notes.txt")
    (tmp_path / "subjects.csv").write_text("subject,mass,height,condition\ns01,70,1.75,pre\n")
    trials = collect_trials([tmp_path / "lab"], tmp_path / "subjects.csv")
    assert [(t.trial, t.subject, t.condition, t.mass, t.height) for t in trials] == [
        ("s01/walk_1", "s01", "pre", 70.0, 1.75), ("s02/walk_1", "s02", "all", None, None)]
    assert [t.trial for t in collect_trials([str(tmp_path / "lab" / "*" / "walk_*.c3d")])] == [
        "s01/walk_1", "s02/walk_1"]
    (tmp_path / "lab" / "m.csv").write_text("path,subject,condition,mass,height,static\n"
                                            "s01/walk_1.c3d,A,fast,71.5,,\n")
    (t,) = collect_trials([tmp_path / "lab" / "m.csv"])
    assert (t.trial, t.subject, t.condition, t.mass, t.height) == ("s01/walk_1", "A", "fast", 71.5, None)


@pytest.mark.parametrize("manifest, message", [
    ("path,subject\nnope.c3d,A\n", "no file"),
    ("subject\nA\n", "missing column(s) path"),
    ("path,mass\ns01/walk_1.c3d,heavy\n", "mass 'heavy' is not a number"),
    ("path,static\ns01/walk_1.c3d,s01/static.c3d\n", "static trial"),
    ("path\ns01/walk_1.c3d\ns01/walk_1.c3d\n", "share the result folder"),
])
def test_sources_refuse_what_they_cannot_know(tmp_path, manifest, message):
    _touch(tmp_path / "s01" / "walk_1.c3d")
    (tmp_path / "m.csv").write_text(manifest)
    with pytest.raises(BatchSourceError, match="line|column|share") as err:
        collect_trials([tmp_path / "m.csv"])
    assert message in str(err.value)
    with pytest.raises(BatchSourceError, match="no C3D file"):
        collect_trials([tmp_path / "nothing_*.c3d"])


def test_help_lists_every_command_and_imports_nothing_heavy():
    code = ("import sys\nfrom gaitdyn.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('pinocchio', 'scipy', 'casadi', 'matplotlib', 'ezc3d', 'dask', 'distributed',"
            " 'pyarrow', 'meshcat', 'numpy') if m in sys.modules))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    *help_lines, imported = run.stdout.strip().splitlines()
    assert imported == "[]"
    text = "\n".join(help_lines)
    assert all(name in text for name in COMMANDS)


def test_each_command_module_says_what_the_listing_says():
    import argparse
    import importlib

    for name, help_text in COMMANDS.items():
        sub = argparse.ArgumentParser().add_subparsers()
        importlib.import_module(f"gaitdyn.commands.{name}").add_parser(sub)
        (action,) = sub._choices_actions
        assert action.help == help_text, name
    args = build_parser().parse_args(["batch", "data/", "-o", "out", "--workers", "3"])
    assert (args.command, args.sources, args.workers, args._run.__module__) == (
        "batch", ["data/"], 3, "gaitdyn.commands.batch")


def test_normalise_cycle_is_numpy_interp_bit_for_bit():
    rng = np.random.default_rng(7)
    for k in range(200):
        t = np.arange(300) / 100.0 if k % 2 else np.unique(rng.uniform(0, 3, 300))
        x = rng.normal(size=(len(t), 3, 2))
        x[rng.uniform(size=x.shape) < 0.05] = np.nan
        a, b = np.sort(rng.uniform(t[0], t[-1], 2)) if k % 5 else (t[0], t[-1])
        expected = np.stack([np.interp(np.linspace(a, b, 101), t, col) for col in x.reshape(len(t), -1).T], 1)
        np.testing.assert_array_equal(normalise_cycle(t, x, a, b), expected.reshape(101, 3, 2))


def test_unmatched_agrees_with_the_pairwise_search():
    rng = np.random.default_rng(3)
    kinds = [("Foot Strike", "Right"), ("Foot Off", "Right"), ("Foot Strike", "Left")]
    for _ in range(50):
        ev = [Event(*kinds[i], float(t)) for i, t in zip(rng.integers(0, 3, 40), rng.uniform(0, 20, 40),
                                                          strict=True)]
        ref = [Event(*kinds[i], float(t)) for i, t in zip(rng.integers(0, 3, 30), rng.uniform(0, 20, 30),
                                                           strict=True)]
        brute = [e for e in ev if not any(r.label == e.label and r.context == e.context and abs(r.time - e.time) < 0.3
                                          for r in ref)]
        assert unmatched(ev, ref, window=0.3) == brute


def test_plate_cover_agrees_with_the_scan():
    from gaitdyn.moments.contacts import FootLoads, plate_cover

    rng = np.random.default_rng(5)
    time = np.arange(2000) / 100.0
    for _ in range(50):
        a = np.sort(rng.integers(0, 1900, 12))
        contacts = [(0, int(x), int(x + rng.integers(5, 90)), bool(rng.uniform() < 0.7)) for x in a]
        covered = plate_cover(FootLoads(np.zeros((2000, 3)), np.zeros((2000, 3)), np.zeros((2000, 3)), contacts),
                               time)
        for start, off in zip(rng.uniform(0, 20, 40), rng.uniform(0, 20, 40), strict=True):
            scan = any(clean and time[i] <= start + 0.03 and time[j] >= off - 0.03 for _, i, j, clean in contacts)
            assert covered(start, off) == scan
        assert not covered(1.0, None)


def test_summary_of_a_longer_trial_is_json(tmp_path):
    """Six strides, not three: the on-plate cycle counts stay Python ints (a numpy int64 is not JSON)."""
    import json

    from gaitdyn.batch.tables import trial_summary
    from gaitdyn.datasets import generate_trial, write_trial
    from gaitdyn.moments.pipeline import compute_moments

    result = compute_moments(write_trial(generate_trial(n_cycles=6), tmp_path)["c3d"])
    row = json.loads(json.dumps(trial_summary(result)))
    for k in "rl":
        on_plate = [c for c in result.cycles_of({"r": "Right", "l": "Left"}[k]) if c.on_plate]
        assert row[f"cycles_on_plate_{k}"] == len(on_plate) >= 1
        assert row[f"cycles_{k}"] >= 5


def test_trial_means_leave_out_nulls_per_percent_and_keep_trials_apart():
    """Each (trial, side, variable) mean over its cycles, percent by percent, nulls (no kinetics)
    left out and null where every cycle is null; checked cell by cell against a plain loop."""
    import pyarrow as pa

    from gaitdyn.batch import tables

    rng = np.random.default_rng(3)
    parts, expected = [], {}
    for trial, condition in (("a", "slow"), ("b", "fast"), ("c", "slow")):
        side, cycle, variable, value = [], [], [], []
        for s in ("r", "l"):
            for v in ("knee_deg", "hip_moment_Nm_per_kg"):
                n = int(rng.integers(1, 4))
                block = rng.normal(size=(n, 101))
                block[rng.uniform(size=block.shape) < 0.3] = np.nan
                block[:, 7] = np.nan  # no cycle known there
                for k in range(n):
                    side += [s] * 101
                    cycle += [k + 1] * 101
                    variable += [v] * 101
                    value += list(block[k])
                for p in range(101):
                    known = block[:, p][np.isfinite(block[:, p])]
                    expected[(trial, condition, s, v, p)] = known.mean() if known.size else None
        parts.append((trial, "subject", condition, pa.table({
            "side": pa.array(side).dictionary_encode(), "cycle": pa.array(cycle, pa.int32()),
            "percent": np.tile(tables.PERCENT, len(value) // 101),
            "variable": pa.array(variable).dictionary_encode(), "value": pa.array(value, from_pandas=True)})))
    means = tables.trial_means(tables.long_table(parts))
    got = {(r["trial"], r["condition"], r["side"], r["variable"], r["percent"]): r["value"] for r in means.to_pylist()}
    assert got.keys() == expected.keys()
    for key, value in expected.items():
        assert (got[key] is None) if value is None else got[key] == pytest.approx(value, rel=1e-12), key


def test_group_curves_order_panels_conditions_and_trials():
    """Panels by variable, right before left; per condition one row per trial in sorted order, each the
    trial's mean curve (checked against the means table row by row)."""
    import pyarrow as pa

    from gaitdyn.batch import tables

    rng = np.random.default_rng(5)
    parts = []
    for trial, condition in (("t2", "slow"), ("t1", "fast"), ("t3", "slow"), ("t0", "slow")):
        n = 2  # cycles
        rows = [(s, v) for s in ("l", "r") for v in ("knee_extension_moment_Nm_per_kg", "ankle_dorsiflexion_deg",
                                                     "hip_extension_moment_Nm_per_kg")]
        value = rng.normal(size=(len(rows) * n, 101))
        parts.append((trial, "subject", condition, pa.table({
            "side": pa.array([s for s, _ in rows for _ in range(n * 101)]).dictionary_encode(),
            "cycle": pa.array(np.tile(np.repeat([1, 2], 101), len(rows)), pa.int32()),
            "percent": np.tile(tables.PERCENT, len(rows) * n),
            "variable": pa.array([v for _, v in rows for _ in range(n * 101)]).dictionary_encode(),
            "value": value.ravel()})))
    means = tables.trial_means(tables.long_table(parts))
    curves = tables.group_curves(means, "_moment_Nm_per_kg")
    assert list(curves) == ["hip extension (right)", "hip extension (left)", "knee extension (right)",
                            "knee extension (left)"]
    by = {(r["trial"], r["side"], r["variable"], r["percent"]): r["value"] for r in means.to_pylist()}
    for panel, side in (("hip extension (right)", "r"), ("knee extension (left)", "l")):
        variable = panel.split(" (")[0].replace(" ", "_") + "_moment_Nm_per_kg"
        assert list(curves[panel]) == ["fast", "slow"]
        for condition, trials in (("fast", ["t1"]), ("slow", ["t0", "t2", "t3"])):
            expected = [[by[(t, side, variable, p)] for p in range(101)] for t in trials]
            np.testing.assert_array_equal(curves[panel][condition], expected)
    assert tables.group_curves(means, "_nothing") == {}


def test_a_chunk_rerun_keeps_the_trials_it_finished_and_runs_the_rest(tmp_path, synthetic_files):
    """What Dask's rerun of a chunk after its worker died does: the trials whose result folders were
    installed are not processed again (their files untouched), the others are run; all succeed."""
    import shutil

    from gaitdyn.batch.adapter import options_from
    from gaitdyn.batch.trial import STAGING, finished, process_trial, process_trials
    from gaitdyn.io import OUTPUT_MARK

    for name in ("a", "b"):
        (tmp_path / "in" / name).mkdir(parents=True)
        shutil.copyfile(synthetic_files["c3d"], tmp_path / "in" / name / "walk.c3d")
    trials = collect_trials([tmp_path / "in"])
    out = tmp_path / "out"
    (out / STAGING).mkdir(parents=True)
    options = options_from()
    assert process_trial(trials[0], out, options, plots=False).error is None  # the dead worker's first trial
    mark = (out / trials[0].trial / OUTPUT_MARK).stat()
    assert finished(trials[0], out, options, False) and not finished(trials[1], out, options, False)
    outcomes = process_trials(trials, out, options, plots=False)
    assert [o.error for o in outcomes] == [None, None] and [o.trial for o in outcomes] == [t.trial for t in trials]
    again = (out / trials[0].trial / OUTPUT_MARK).stat()
    assert (again.st_ino, again.st_mtime_ns) == (mark.st_ino, mark.st_mtime_ns)  # not processed twice
    assert finished(trials[1], out, options, False)
    assert not finished(trials[1], out, options, True)  # another setting (plots) is not this result


def test_a_result_of_other_settings_is_redone_and_its_input_hashed_once(tmp_path, synthetic_files, monkeypatch):
    """Reprocessing a trial whose settings changed: ``finished`` says no from settings.json alone,
    without reading the input, and the trial's processing hashes it once (it was three times)."""
    import shutil

    import gaitdyn.batch.trial as bt
    from gaitdyn.batch.adapter import options_from

    (tmp_path / "in" / "a").mkdir(parents=True)
    shutil.copyfile(synthetic_files["c3d"], tmp_path / "in" / "a" / "walk.c3d")
    trials = collect_trials([tmp_path / "in"])
    out = tmp_path / "out"
    (out / bt.STAGING).mkdir(parents=True)
    assert bt.process_trial(trials[0], out, options_from(), plots=False).error is None
    hashed = []
    real = bt.sha256
    monkeypatch.setattr(bt, "sha256", lambda path: hashed.append(path) or real(path))
    other = options_from().replace(cutoff=8.0)
    assert not bt.finished(trials[0], out, other, False) and hashed == []
    assert [o.error for o in bt.process_trials(trials, out, other, plots=False)] == [None]
    assert hashed == [trials[0].path]
    assert bt.finished(trials[0], out, other, False) and not bt.finished(trials[0], out, options_from(), False)
    assert (out / trials[0].trial / bt.CHECKSUM).read_text().split()[0] == real(trials[0].path)


def test_json_text_writes_what_does_not_exist_as_null():
    """A trial's summary.json and simulate's: NaN and infinities (numpy's too) become null, which any
    JSON reader takes (Python's json.dumps would write a bare NaN); other numbers stay numbers."""
    import json

    from gaitdyn.io import json_text

    def refuse(name):
        raise ValueError(f"not JSON: {name}")

    text = json_text({"cadence": np.float64("nan"), "peaks": (np.float32(np.inf), 1.5, -np.inf), "n": np.int64(3),
                      "ok": True, "speed": np.float32(1.25)})
    assert json.loads(text, parse_constant=refuse) == {"cadence": None, "peaks": [None, 1.5, None], "n": 3,
                                                        "ok": True, "speed": 1.25}
