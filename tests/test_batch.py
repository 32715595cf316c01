"""``gaitdyn batch`` end to end on synthetic C3D trials: embedded cluster, a real external Dask
cluster, broken files, a worker killed mid-batch and the rerun.

Two distinct trials come from the synthetic gait lab (two subjects, speeds and cadences); the
batch sees copies of them under several subject ids and two conditions. Each batch result must
be byte-identical to ``gaitdyn moments`` on the file it is a copy of.
"""

import contextlib
import csv
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import shared_path

from gaitdyn.cli import main
from gaitdyn.datasets import generate_trial, write_trial
from gaitdyn.io import OUTPUT_MARK

ROOT = Path(__file__).resolve().parents[1]
#: (height m, mass kg, speed m/s, noise seed) of the two distinct trials; "tall" is the session's shared
#: synthetic trial (generate_trial's defaults), "short" is generated here (its own gait solved).
SUBJECTS = {"tall": (1.80, 72.6, 1.30, 0), "short": (1.70, 65.0, 1.10, 1)}
COPIES = {"tall": ("p01", "p02", "p03"), "short": ("p04", "p05")}  # subject ids the copies go under
CONDITIONS = ("slow", "fast")
RESULT_FILES = {"moments.csv", "cycles.csv", "cycle_list.csv", "moments.sto", "ik.mot", "grf.mot", "model.urdf",
                "trajectory.npz", "settings.json", "input.sha256", "cycles.parquet", "summary.json", OUTPUT_MARK}


@pytest.fixture(scope="module")
def lab(tmp_path_factory, synthetic_trial, synthetic_files):
    """Distinct trials, their ``gaitdyn moments`` references, and a manifest of 10 copies."""
    root = tmp_path_factory.mktemp("batch")
    (root / "ref").mkdir()
    h, m, speed, seed = SUBJECTS["short"]
    shared_path("data", "winter", "WinterTableA1.txt")  # "short"'s gait is solved: it tracks Winter's stride
    short = generate_trial(h, m, speed=speed, seed=seed)
    truth = {"tall": synthetic_trial, "short": short}
    distinct = {"tall": synthetic_files["c3d"], "short": write_trial(short, root / "short")["c3d"]}
    for name in SUBJECTS:
        assert main(["moments", str(distinct[name]), "-o", str(root / "ref" / name), "--no-plots"]) == 0
    rows, origin = [], {}
    for name, ids in COPIES.items():
        for subject in ids:
            for condition in CONDITIONS:
                path = root / "data" / subject / f"walk_{condition}.c3d"
                path.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(distinct[name], path)
                rows.append(f"{subject}/walk_{condition}.c3d,{subject},{condition},,")
                origin[f"{subject}/walk_{condition}"] = name
    manifest = root / "data" / "manifest.csv"
    manifest.write_text("path,subject,condition,mass,height\n" + "\n".join(rows) + "\n")
    return dict(root=root, manifest=manifest, origin=origin, ref=root / "ref", truth=truth, distinct=distinct)


def _same_as_moments(lab, out: Path, trials=None) -> None:
    for trial, name in lab["origin"].items():
        if trials is None or trial in trials:
            folder = out / trial
            assert set(p.name for p in folder.iterdir()) == RESULT_FILES, trial
            assert (folder / "moments.csv").read_bytes() == (lab["ref"] / name / "moments.csv").read_bytes(), trial
            assert (folder / "cycles.csv").read_bytes() == (lab["ref"] / name / "cycles.csv").read_bytes(), trial


def _no_debris(out: Path) -> None:
    """No staging folder, no temporary ``.part`` file or folder anywhere in the output."""
    assert not (out / ".gaitdyn-batch").exists()
    assert not [p for p in out.rglob("*") if p.name.endswith(".part") or ".part" in p.name]


def test_embedded_cluster_matches_moments_and_tables(lab, capsys):
    out = lab["root"] / "out_embedded"
    assert main(["batch", str(lab["manifest"]), "-o", str(out), "--no-plots", "--workers", "2",
                 "--no-progress"]) == 0
    _same_as_moments(lab, out)
    _no_debris(out)
    with open(out / "failures.csv") as fh:
        assert list(csv.reader(fh)) == [["trial", "error"]]

    long = pq.read_table(out / "cycles.parquet").to_pydict()
    keys = list(zip(long["trial"], long["side"], long["cycle"], long["variable"], long["percent"], strict=True))
    assert len(keys) == len(set(keys))  # every value once
    for trial, name in lab["origin"].items():
        events = lab["truth"][name].events
        for side, ctx in (("r", "Right"), ("l", "Left")):
            strikes = sum(1 for label, c, _ in events if label == "Foot Strike" and c == ctx)
            cycles = {k[2] for k in keys if k[0] == trial and k[1] == side}
            assert cycles == set(range(1, strikes)), (trial, side)  # every cycle of the trial, once

    # the summary against the gait lab's parameters, the group mean against cycles.csv
    with open(out / "summary.csv") as fh:
        summary = {r["trial"]: r for r in csv.DictReader(fh)}
    assert set(summary) == set(lab["origin"])
    for trial, name in lab["origin"].items():
        _, _, speed, _ = SUBJECTS[name]
        gait = lab["truth"][name].params  # the gait lab's own cadence and stance (its events at 20 N)
        row = summary[trial]
        assert float(row["speed_m_s"]) == pytest.approx(speed, rel=0.01)
        assert float(row["cadence_steps_min"]) == pytest.approx(gait["cadence"], rel=0.03)  # filtered plates
        for k in "rl":
            assert float(row[f"stance_pct_{k}"]) == pytest.approx(100 * gait["stance_fraction"], abs=3.0)
    with open(out / "group.csv") as fh:
        group = [r for r in csv.DictReader(fh) if r["variable"] == "knee_extension_moment_Nm_per_kg"
                 and r["side"] == "r" and r["condition"] == "fast"]
    ref = {name: np.genfromtxt(lab["ref"] / name / "cycles.csv", delimiter=",", names=True)
           ["knee_r_extension_moment_Nm_per_kg_mean"] for name in SUBJECTS}
    per_trial = np.array([ref[lab["origin"][f"{s}/walk_fast"]] for ids in COPIES.values() for s in ids])
    assert [int(r["n_trials"]) for r in group] == [len(per_trial)] * 101
    np.testing.assert_allclose([float(r["mean"]) for r in group], per_trial.mean(axis=0), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose([float(r["sd"]) for r in group], per_trial.std(axis=0, ddof=1), rtol=1e-9,
                               atol=1e-12)
    assert (out / "group_moments.png").stat().st_size > 10_000

    # the rerun, with a result's settings.json holding the same (default) options, skips every trial
    marks = {t: (out / t / OUTPUT_MARK).stat().st_ino for t in lab["origin"]}
    tables = {name: (out / name).read_bytes() for name in ("cycles.parquet", "summary.csv", "group.csv")}
    capsys.readouterr()
    assert main(["batch", str(lab["manifest"]), "-o", str(out), "--no-plots", "--workers", "1", "--no-progress",
                 "--settings", str(lab["ref"] / "short" / "settings.json")]) == 0
    assert f"0 processed, {len(marks)} skipped" in capsys.readouterr().out
    assert marks == {t: (out / t / OUTPUT_MARK).stat().st_ino for t in lab["origin"]}
    # its batch tables, from the trials' folders on disk, are byte for byte those of the first run,
    # which took each trial's tables as its worker sent them back
    assert tables == {name: (out / name).read_bytes() for name in tables}


def test_broken_files_are_isolated(lab, capsys):
    import ezc3d

    data = lab["root"] / "broken"
    good = lab["distinct"]["tall"]
    for i in range(2):
        (data / f"good{i}").mkdir(parents=True)
        shutil.copyfile(good, data / f"good{i}" / "walk.c3d")
    raw = good.read_bytes()
    (data / "bad").mkdir()
    (data / "bad" / "truncated.c3d").write_bytes(raw[: len(raw) // 2])
    c = ezc3d.c3d(str(good))
    c["parameters"]["POINT"]["LABELS"]["value"] = [f"M{i:02d}" for i in range(len(c["parameters"]["POINT"]
                                                                                   ["LABELS"]["value"]))]
    c.write(str(data / "bad" / "wrong_markers.c3d"))
    c = ezc3d.c3d(str(good))
    c["data"]["analogs"][:] = 0.0  # every plate reads zero: the walker never touches one
    c.write(str(data / "bad" / "no_contact.c3d"))

    out = lab["root"] / "out_broken"
    capsys.readouterr()
    assert main(["batch", str(data), "-o", str(out), "--no-plots", "--workers", "2", "--no-progress"]) == 1
    assert "3 of 5 trial(s) failed" in capsys.readouterr().err
    with open(out / "failures.csv") as fh:
        failures = {r["trial"]: r["error"] for r in csv.DictReader(fh)}
    assert set(failures) == {"bad/truncated", "bad/wrong_markers", "bad/no_contact"}
    assert "truncated" in failures["bad/truncated"]
    assert "no marker-set preset" in failures["bad/wrong_markers"]
    assert "no plate contact" in failures["bad/no_contact"]
    assert all("\n" not in e and e.split(":")[0].endswith("Error") for e in failures.values())
    ref = (lab["ref"] / "tall" / "moments.csv").read_bytes()
    assert all((out / f"good{i}" / "walk" / "moments.csv").read_bytes() == ref for i in range(2))
    assert not (out / "bad").exists()
    _no_debris(out)


def test_embedded_cluster_listens_on_loopback_only():
    import psutil

    from gaitdyn.batch.run import dask_client

    with dask_client(workers=1) as client:
        client.wait_for_workers(1)
        procs = [psutil.Process(), *psutil.Process().children(recursive=True)]
        listening = {c.laddr for p in procs for c in p.net_connections("tcp") if c.status == psutil.CONN_LISTEN}
    assert len(listening) >= 3  # scheduler, its HTTP server, the worker (and its nanny)
    assert {addr.ip for addr in listening} == {"127.0.0.1"}


def _worker_environ():
    return {k: os.environ.get(k) for k in ("MALLOC_TRIM_THRESHOLD_", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}


def test_embedded_workers_keep_one_blas_thread_and_glibcs_adaptive_malloc(monkeypatch):
    """Dask's default ``MALLOC_TRIM_THRESHOLD_=65536`` fixes glibc's mmap threshold (2.5 times the
    page faults per trial): the embedded workers start without it, and with one BLAS/OpenMP thread each."""
    from gaitdyn.batch.run import dask_client

    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    with dask_client(workers=1) as client:
        client.wait_for_workers(1)
        (env,) = client.run(_worker_environ).values()
    assert env == {"MALLOC_TRIM_THRESHOLD_": None, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


def _has_freeze_plugin(dask_worker) -> bool:
    return "gaitdyn-freeze-on-close" in dask_worker.plugins


def test_embedded_workers_freeze_their_garbage_collector_as_they_close():
    """A worker process's interpreter shutdown with the pipeline's modules loaded took 0.3 s of
    final collections: the embedded workers freeze the collector when they close (the plugin's
    teardown)."""
    import gc

    from gaitdyn.batch.run import _freeze_on_close, dask_client

    with dask_client(workers=1) as client:
        client.wait_for_workers(1)
        assert list(client.run(_has_freeze_plugin).values()) == [True]
    assert gc.get_freeze_count() == 0
    try:
        _freeze_on_close().teardown(worker=None)
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A real Dask scheduler and two single-process workers (no nanny) on 127.0.0.1."""
    from distributed import Client

    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    python = [sys.executable, "-m"]  # ``python -m distributed.cli.dask_scheduler`` is ``dask scheduler``
    logs = tmp_path_factory.mktemp("dask")
    procs = []
    try:
        procs.append(subprocess.Popen([*python, "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                       "--port", str(port), "--no-dashboard"], env=env,
                                      stdout=subprocess.DEVNULL, stderr=open(logs / "scheduler.log", "w")))
        workers = []
        for i in range(2):
            workers.append(subprocess.Popen(
                [*python, "distributed.cli.dask_worker", address, "--host", "127.0.0.1", "--nworkers", "1",
                 "--nthreads", "1", "--no-nanny", "--no-dashboard", "--memory-limit", "2GiB"],
                env=env, stdout=subprocess.DEVNULL, stderr=open(logs / f"worker{i}.log", "w")))
        procs += workers
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
        yield dict(address=address, workers=workers, env=env)
    finally:
        for p in reversed(procs):
            with contextlib.suppress(ProcessLookupError):
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_external_cluster_gives_the_same_results(lab, cluster):
    out = lab["root"] / "out_external"
    assert main(["batch", str(lab["manifest"]), "-o", str(out), "--no-plots", "--scheduler", cluster["address"],
                 "--no-progress"]) == 0
    _same_as_moments(lab, out)
    _no_debris(out)
    embedded = lab["root"] / "out_embedded"
    if embedded.exists():  # the same long table as the embedded cluster's (NaN where a variable is undefined)
        a, b = (pq.read_table(o / "cycles.parquet").to_pydict() for o in (out, embedded))
        assert a.keys() == b.keys()
        for column in a:
            np.testing.assert_array_equal(np.asarray(a[column]), np.asarray(b[column]), err_msg=column)


def test_killed_worker_then_rerun(lab, cluster):
    out = lab["root"] / "out_killed"
    cmd = [sys.executable, "-m", "gaitdyn.cli", "batch", str(lab["manifest"]), "-o", str(out), "--no-plots",
           "--scheduler", cluster["address"], "--no-progress"]
    batch = subprocess.Popen(cmd, env=cluster["env"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        while not list(out.glob(f"p*/walk_*/{OUTPUT_MARK}")) and time.monotonic() < deadline and batch.poll() is None:
            time.sleep(0.05)
        done_before_kill = len(list(out.glob(f"p*/walk_*/{OUTPUT_MARK}")))
        victim = cluster["workers"][0]
        victim.send_signal(signal.SIGKILL)
        victim.wait()
        stdout, stderr = batch.communicate(timeout=300)
    finally:
        if batch.poll() is None:
            batch.kill()
    assert 1 <= done_before_kill < len(lab["origin"]), "the worker was not killed mid-batch"
    n = len(lab["origin"])
    # Dask reran the killed worker's trial on the other one: the batch completed, each trial installed once
    assert batch.returncode == 0, stderr
    assert f"{n} trial(s): {n} processed, 0 skipped" in stdout
    _same_as_moments(lab, out)
    _no_debris(out)
    marks = {t: (out / t / OUTPUT_MARK).stat().st_ino for t in lab["origin"]}
    rerun = subprocess.run(cmd, env=cluster["env"], capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{n} trial(s): 0 processed, {n} skipped" in rerun.stdout
    assert marks == {t: (out / t / OUTPUT_MARK).stat().st_ino for t in lab["origin"]}  # none processed twice
    long = pq.read_table(out / "cycles.parquet").to_pydict()
    keys = list(zip(long["trial"], long["side"], long["cycle"], long["variable"], long["percent"], strict=True))
    assert len(keys) == len(set(keys)) and set(long["trial"]) == set(lab["origin"])


def test_an_interrupted_batch_counts_the_trials_its_chunks_in_flight_installed(lab, tmp_path):
    """Ctrl-C during a batch of 80 trials (chunks of four on two workers): the line "interrupted:
    N trial(s) done" counts every trial whose folder is complete, including those of chunks that had
    not returned (it counted returned chunks only, and said 0 with folders on disk); the rerun
    processes exactly the others."""
    import re

    n = 80
    for i in range(n):
        (tmp_path / "in" / f"s{i:02d}").mkdir(parents=True)
        shutil.copyfile(lab["distinct"]["tall"], tmp_path / "in" / f"s{i:02d}" / "walk.c3d")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "gaitdyn.cli", "batch", str(tmp_path / "in"), "-o", str(out), "--no-plots",
           "--workers", "2", "--no-progress"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    batch = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        while not list(out.glob(f"s*/walk/{OUTPUT_MARK}")) and time.monotonic() < deadline and batch.poll() is None:
            time.sleep(0.01)
        at_signal = len(list(out.glob(f"s*/walk/{OUTPUT_MARK}")))
        batch.send_signal(signal.SIGINT)
        stdout, stderr = batch.communicate(timeout=120)
    finally:
        if batch.poll() is None:
            batch.kill()
    assert batch.returncode == 130, stderr
    assert 1 <= at_signal < n, "the batch was not interrupted mid-way"
    at_end = len(list(out.glob(f"s*/walk/{OUTPUT_MARK}")))
    said = re.search(r"interrupted: (\d+) trial\(s\) done, (\d+) not finished", stdout + stderr)
    assert said, stdout + stderr
    done, left = int(said[1]), int(said[2])
    print(f"\nfolders at the signal {at_signal}, said done {done} and {left} not finished, folders at exit {at_end}")
    assert at_signal <= done <= at_end and done + left == n, stdout + stderr
    rerun = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{n} trial(s): {n - at_end} processed, {at_end} skipped" in rerun.stdout
