"""Benchmark of ``gaitdyn batch``: serial vs the embedded Dask cluster, startup, linear scaling.

Usage: ``python pipelines/bench_batch.py [--trials 200] [--serial 10] [--workers 2] [--out DIR] [--only PART]``
(parts: ``batch`` = 1-4, ``help`` = 5, ``scaling`` = 6; default all)

1. Two distinct synthetic trials (two subjects, speeds, cadences) from the synthetic gait lab,
   written as C3D, and ``gaitdyn moments`` on each (the references).
2. ``--trials`` copies of them under different subject ids and two conditions (a manifest).
3. Serial: ``--serial`` of them one after the other in this process (after one warm-up trial):
   trials per minute. Embedded cluster: all of them through :func:`run_batch` (cluster start
   included): trials per minute, speed-up, per-trial overhead (wall x workers / trials minus the
   workers' own seconds per trial), then the rerun (everything skipped).
4. Checks: every trial's ``moments.csv`` byte-identical to its reference, every (trial, side,
   cycle, variable, percent) once in ``cycles.parquet`` and every cycle of every trial there.
5. ``gaitdyn --help``: whole-process wall time (best and median of 7).
6. ``compute_moments`` + ``write_outputs`` (data files) seconds per trial-minute, 1 minute vs 60 minutes of the
   synthetic trial repeated end to end in memory (:func:`repeated`; a timing load).

The machine's load average and busiest other processes are printed first: the numbers depend on
what else runs.
"""

import argparse
import dataclasses
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from gaitdyn.batch.adapter import options_from
from gaitdyn.batch.run import run_batch
from gaitdyn.batch.sources import collect_trials
from gaitdyn.batch.trial import STAGING, process_trial
from gaitdyn.datasets import generate_trial, write_trial
from gaitdyn.mocap.readers import read_trial
from gaitdyn.moments.outputs import write_outputs
from gaitdyn.moments.pipeline import compute_moments

SUBJECTS = {"tall": (1.80, 72.6, 1.20, 100.0, 0), "short": (1.70, 65.0, 1.10, 96.0, 1)}



def repeated(trial, minutes: float):
    """The trial's frames repeated until it lasts ``minutes`` (in memory: the reader is not timed)."""
    reps = int(np.ceil(minutes * 60 / (trial.time[-1] - trial.time[0])))
    n = len(trial.time)

    def tile(a):
        return np.concatenate([a] * reps)

    plates = [dataclasses.replace(p, force=tile(p.force), moment=tile(p.moment), free_moment=tile(p.free_moment),
                                  cop=tile(p.cop)) for p in trial.forceplates]
    return dataclasses.replace(trial, markers={k: tile(v) for k, v in trial.markers.items()},
                               time=trial.time[0] + np.arange(n * reps) / trial.point_rate, forceplates=plates,
                               analogs={}, events=[], model_outputs={})

def machine_load() -> str:
    top = subprocess.run(["ps", "-eo", "pcpu,args", "--sort=-pcpu"], capture_output=True, text=True).stdout
    busy = [line.strip()[:110] for line in top.splitlines()[1:6]]
    return f"load average {os.getloadavg()}, {os.cpu_count()} cores; busiest:\n    " + "\n    ".join(busy)


def help_time(n: int = 7) -> tuple[float, float]:
    script = Path(sys.executable).with_name("gaitdyn")
    cmd = [str(script), "--help"] if script.exists() else [sys.executable, "-m", "gaitdyn.cli", "--help"]
    times = []
    for _ in range(n):
        t = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        times.append(time.perf_counter() - t)
    return min(times), statistics.median(times)


def moments_per_minute(c3d: Path, minutes: float, out: Path) -> float:
    """Seconds of compute_moments + write_outputs (no plots) per trial-minute."""
    trial = repeated(read_trial(c3d), minutes)
    t = time.perf_counter()
    result = compute_moments(trial)
    write_outputs(result, out)
    return (time.perf_counter() - t) / ((trial.time[-1] - trial.time[0]) / 60)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--serial", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--long", type=float, default=60.0, help="minutes of the long trial")
    ap.add_argument("--out", type=Path, default=None, help="work folder (default a temporary one)")
    ap.add_argument("--only", choices=("batch", "help", "scaling"), action="append", help="run only these parts")
    args = ap.parse_args()
    parts = set(args.only or ("batch", "help", "scaling"))
    root = args.out or Path(tempfile.mkdtemp(prefix="bench_batch_"))
    root.mkdir(parents=True, exist_ok=True)
    print(machine_load())

    distinct = {}
    for sub in ("gen", "ref"):
        (root / sub).mkdir(exist_ok=True)
    t = time.perf_counter()
    for name, (h, m, speed, cadence, seed) in SUBJECTS.items():
        c3d = root / "gen" / name / "synthetic_walk.c3d"
        if not c3d.exists():
            write_trial(generate_trial(h, m, speed=speed, cadence=cadence, seed=seed), c3d.parent)
        distinct[name] = c3d
        if "batch" in parts:
            write_outputs(compute_moments(c3d), root / "ref" / name)
    print(f"distinct trials and references: {time.perf_counter() - t:.1f} s")
    if "batch" in parts:
        bench_cluster(args, root, distinct)
    if "help" in parts:
        best, median = help_time()
        print(f"gaitdyn --help: best {best:.3f} s, median {median:.3f} s (whole process)")
    if "scaling" in parts:
        c3d = distinct["tall"]
        short = moments_per_minute(c3d, 1.0, root / "m1")
        long_s = moments_per_minute(c3d, args.long, root / "m60")
        print(f"moments per trial-minute: 1 min {short:.2f} s, {args.long:g} min {long_s:.2f} s, "
              f"ratio {long_s / short:.2f}")
    print(machine_load())


def bench_cluster(args, root: Path, distinct: dict) -> None:
    """Parts 2-4: serial vs embedded cluster over copies of the distinct trials, and the checks."""
    data = root / "data"
    shutil.rmtree(data, ignore_errors=True)
    rows, origin = [], {}
    names = list(SUBJECTS)
    for i in range(args.trials):
        name, subject, condition = names[i % 2], f"p{i // 2:03d}", ("slow", "fast")[(i // 2) % 2]
        path = data / subject / f"walk_{name}.c3d"
        path.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(distinct[name], path)
        rows.append(f"{subject}/{path.name},{subject},{condition},,")
        origin[f"{subject}/walk_{name}"] = name
    (data / "manifest.csv").write_text("path,subject,condition,mass,height\n" + "\n".join(rows) + "\n")
    trials = collect_trials([data / "manifest.csv"])

    serial_out = root / "serial"
    shutil.rmtree(serial_out, ignore_errors=True)
    (serial_out / STAGING).mkdir(parents=True)
    options = options_from()
    process_trial(trials[0], serial_out, options, plots=False)  # warm-up: imports
    t = time.perf_counter()
    for tr in trials[1:args.serial + 1]:
        assert process_trial(tr, serial_out, options, plots=False).error is None
    serial = (time.perf_counter() - t) / args.serial
    print(f"serial, one process: {serial:.2f} s/trial = {60 / serial:.1f} trials/min ({args.serial} trials)")

    out = root / "batch"
    shutil.rmtree(out, ignore_errors=True)
    report = run_batch(trials, out, plots=False, workers=args.workers, progress=False, say=print)
    assert not report.failed, report.failed
    wall = report.seconds
    worker_s = statistics.mean(o.seconds for o in report.processed)
    overhead = wall * args.workers / len(trials) - worker_s
    print(f"embedded cluster, {args.workers} workers: {len(trials)} trials in {wall:.1f} s = "
          f"{60 * len(trials) / wall:.1f} trials/min, speed-up {serial * len(trials) / wall:.2f}x; "
          f"worker time {worker_s:.2f} s/trial, overhead {overhead:.2f} s/trial (start, scheduling, tables)")
    rerun = run_batch(trials, out, plots=False, workers=args.workers, progress=False, say=print)
    print(f"rerun: {len(rerun.skipped)} skipped, {len(rerun.processed)} processed, {rerun.seconds:.1f} s")

    bad = [t for t, name in origin.items() if (out / t / "moments.csv").read_bytes() !=
           (root / "ref" / name / "moments.csv").read_bytes()]
    long = pq.read_table(out / "cycles.parquet", columns=["trial", "side", "cycle", "variable", "percent"])
    keys = long.group_by(long.column_names).aggregate([]).num_rows
    cycles = long.group_by(["trial", "side", "cycle"]).aggregate([]).num_rows
    ref_cycles = {name: len(compute_moments(c3d).cycles) for name, c3d in distinct.items()}
    print(f"identical moments.csv: {len(origin) - len(bad)}/{len(origin)}; parquet rows {long.num_rows}, distinct "
          f"keys {keys}; cycles {cycles} (expected {sum(ref_cycles[n] for n in origin.values())})")


if __name__ == "__main__":
    main()
