"""Benchmark of ``gaitdyn batch``: serial vs the embedded Dask cluster, startup, linear scaling.

Usage: ``python pipelines/bench_batch.py [--trials 200] [--serial 10] [--workers 2] [--cycles 3] [--repeats 3]
[--out DIR] [--only PART]`` (parts: ``batch`` = 1-5, ``help`` = 6, ``scaling`` = 7; default all)

1. Two distinct synthetic trials (two subjects and speeds; ``--cycles`` gait cycles each, 3 by
   default: about 3.6 s of walking; the synthetic gait lab allows up to 20, about 24 s), written as C3D,
   and ``gaitdyn moments`` on each (the references).
2. ``--trials`` copies of them under different subject ids and two conditions (a manifest).
3. Like for like: the serial job and the cluster do the same work, :func:`process_trial` on every
   trial (the moments pipeline, its result folder without PNG plots, the per-trial tables), then the
   batch tables and group figures (:func:`gaitdyn.batch.run._collect_tables`), each from a fresh
   process (module imports included). Embedded cluster: everything through :func:`run_batch`
   (cluster start and close included). Serial, right after it: a fresh process runs ``--serial``
   trials (the first one's extra time is the imports), then the batch tables over the cluster's
   results: its whole job is imports + trials x s/trial + tables. The machine's own limit: two such
   processes at once, without Dask, each on ``--serial`` trials. Each of ``--repeats`` repeats
   (this machine's speed drifts by a third within minutes, so each speed-up is taken against the
   serial job measured beside it) prints trials per minute, the speed-up, the per-trial overhead
   (wall x workers / trials minus the serial seconds per trial) split into its fixed part (start,
   tables, close) and the rest; then the speed-ups' median, and the rerun (everything skipped).
4. Checks: every trial's ``moments.csv`` byte-identical to its reference, every (trial, side,
   cycle, variable, percent) once in ``cycles.parquet`` and every cycle of every trial there, the
   serial ``group.csv`` byte-identical to the cluster's.
5. ``--cycles`` sets the trial length for a realistic load (the 200-trial acceptance run keeps 3).
6. ``gaitdyn --help``: whole-process wall time (best and median of 7).
7. ``compute_moments`` + ``write_outputs`` (data files) seconds per trial-minute, 1 minute vs 60 minutes of the
   synthetic trial repeated end to end in memory (:func:`repeated`; a timing load).

The machine's load average and busiest other processes are printed first and last: the numbers
depend on what else runs. Modules are imported inside the functions, so that the serial process
(``--child``) and the cluster's spawned workers, which import this file, start as bare as
``gaitdyn batch`` does.
"""

import argparse
import dataclasses
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: (height m, mass kg, speed m/s, noise seed): the built-in subject and one whose gait is solved here.
SUBJECTS = {"tall": (1.80, 72.6, 1.30, 0), "short": (1.70, 65.0, 1.10, 1)}


def repeated(trial, minutes: float):
    """The trial's frames repeated until it lasts ``minutes`` (in memory: the reader is not timed).

    Each repetition is carried forward by the trial's own travel (the markers' mean velocity times
    its duration), the plates' loads with it (centre of pressure, moment about the origin), so that
    the subject walks on instead of jumping back to the start, which the pipeline would refuse
    (17 N m/kg at the hip at the first jump). The synthetic trial spans whole gait cycles to a
    frame, so its gait phase goes on within half a frame at each join.
    """
    import numpy as np

    n = len(trial.time)
    reps = int(np.ceil(minutes * 60 / (n / trial.point_rate)))
    centroid = np.nanmean(np.stack(list(trial.markers.values())), axis=0)
    travel = np.polyfit(trial.time, centroid, 1)[0] * n / trial.point_rate  # (3,) m per repetition
    shift = np.repeat(np.arange(reps)[:, None] * travel, n, axis=0)  # (n * reps, 3)

    def tile(a):
        return np.concatenate([a] * reps)

    span = n / trial.point_rate  # one repetition's duration, s

    def fine(p):  # the force at its own rate, repeated on the same clock
        if p.fine_time is None:
            return {}
        t = np.concatenate([p.fine_time + k * span for k in range(reps)])
        return dict(fine_time=t, fine_vertical=tile(p.fine_vertical))

    plates = [dataclasses.replace(p, force=tile(p.force), moment=tile(p.moment) + np.cross(shift, tile(p.force)),
                                  free_moment=tile(p.free_moment), cop=tile(p.cop) + shift, **fine(p))
              for p in trial.forceplates]
    return dataclasses.replace(trial, markers={k: tile(v) + shift for k, v in trial.markers.items()},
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
    from gaitdyn.mocap.readers import read_trial
    from gaitdyn.moments.outputs import write_outputs
    from gaitdyn.moments.pipeline import compute_moments

    trial = repeated(read_trial(c3d), minutes)
    t = time.perf_counter()
    result = compute_moments(trial)
    write_outputs(result, out)
    return (time.perf_counter() - t) / ((trial.time[-1] - trial.time[0]) / 60)


def child(manifest: Path, out: Path, first: int, count: int, tables: Path | None) -> dict:
    """The serial job in this (fresh) process: trials ``first .. first + count`` (the first one's extra
    time is the imports), then, with ``tables``, the batch tables over every trial of the manifest there."""
    t = time.perf_counter()
    from gaitdyn.batch.adapter import options_from
    from gaitdyn.batch.run import _collect_tables
    from gaitdyn.batch.sources import collect_trials
    from gaitdyn.batch.trial import STAGING, process_trial

    trials = collect_trials([manifest])
    shutil.rmtree(out, ignore_errors=True)
    (out / STAGING).mkdir(parents=True)
    options = options_from()
    assert process_trial(trials[first], out, options, plots=False).error is None
    warm = time.perf_counter() - t
    t = time.perf_counter()
    for tr in trials[first + 1:first + 1 + count]:
        assert process_trial(tr, out, options, plots=False).error is None
    per_trial = (time.perf_counter() - t) / count
    report = {"per_trial": per_trial, "imports": warm - per_trial}
    if tables is not None:
        t = time.perf_counter()
        _collect_tables(trials, tables)
        report["tables"] = time.perf_counter() - t
    return report


def run_children(manifest: Path, root: Path, jobs: list[tuple[int, int, Path | None]]) -> list[dict]:
    """:func:`child` in fresh processes, all at once: ``(first, count, tables)`` each."""
    argv = [json.dumps([str(manifest), str(root / f"serial{i}"), first, count, tables and str(tables)])
            for i, (first, count, tables) in enumerate(jobs)]
    procs = [subprocess.Popen([sys.executable, __file__, "--child", a], stdout=subprocess.PIPE, text=True)
             for a in argv]
    outs = [p.communicate()[0] for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    return [json.loads(o.splitlines()[-1]) for o in outs]


def make_distinct(args, root: Path, references: bool) -> dict[str, Path]:
    """Part 1: the distinct trials as C3D (kept between runs), and their ``gaitdyn moments`` references."""
    from gaitdyn.datasets import generate_trial, write_trial
    from gaitdyn.moments.outputs import write_outputs
    from gaitdyn.moments.pipeline import compute_moments

    distinct = {}
    for sub in ("gen", "ref"):
        (root / sub).mkdir(exist_ok=True)
    for name, (h, m, speed, seed) in SUBJECTS.items():
        c3d = root / "gen" / f"{name}_{args.cycles}" / "synthetic_walk.c3d"
        if not c3d.exists():
            write_trial(generate_trial(h, m, speed=speed, seed=seed, n_cycles=args.cycles),
                        c3d.parent)
        distinct[name] = c3d
        if references:
            write_outputs(compute_moments(c3d), root / "ref" / name)
    return distinct


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--serial", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=3, help="cluster runs, each followed by its serial measurement")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cycles", type=int, default=3, help="gait cycles per synthetic trial (1-20; 20: about 24 s)")
    ap.add_argument("--long", type=float, default=60.0, help="minutes of the long trial")
    ap.add_argument("--out", type=Path, default=None, help="work folder (default a temporary one)")
    ap.add_argument("--only", choices=("batch", "help", "scaling"), action="append", help="run only these parts")
    ap.add_argument("--child", help=argparse.SUPPRESS)  # the serial job's own process (JSON arguments of child)
    args = ap.parse_args()
    if args.child:
        manifest, out, first, count, tables = json.loads(args.child)
        print(json.dumps(child(Path(manifest), Path(out), first, count, tables and Path(tables))))
        return
    parts = set(args.only or ("batch", "help", "scaling"))
    root = args.out or Path(tempfile.mkdtemp(prefix="bench_batch_"))
    root.mkdir(parents=True, exist_ok=True)
    print(machine_load())

    t = time.perf_counter()
    distinct = make_distinct(args, root, references="batch" in parts)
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


def print_speed_up(args, report, serial: dict, pair: list[dict]) -> float:
    """One repeat's figures: the serial job (measured right after the cluster), the machine's limit, the
    cluster; returns the whole job's speed-up."""
    n, k = len(report.processed), args.serial
    ceiling = 2 * serial["per_trial"] / statistics.mean(c["per_trial"] for c in pair)
    each = ", ".join(f"{c['per_trial']:.3f}" for c in pair)
    print(f"  serial, one fresh process: imports {serial['imports']:.2f} s, then {serial['per_trial']:.3f} s/trial "
          f"({k} trials); two such processes at once, no Dask: {each} s/trial each: this machine's limit for the "
          f"trials, {ceiling:.2f}x")
    wall, ph = report.seconds, report.phases
    serial_trials = serial["imports"] + n * serial["per_trial"]
    serial_job = serial_trials + serial["tables"]
    print(f"  serial job, {n} trials: {serial['imports']:.1f} s imports + {n} x {serial['per_trial']:.3f} s + "
          f"{serial['tables']:.1f} s tables = {serial_job:.1f} s = {60 * n / serial_job:.1f} trials/min")
    print(f"  embedded cluster, {args.workers} workers: {n} trials in {wall:.1f} s = {60 * n / wall:.1f} trials/min, "
          f"speed-up {serial_job / wall:.2f}x (start {ph['start']:.1f} s, trials {ph['trials']:.1f} s, tables "
          f"{ph['tables']:.1f} s, close {ph['close']:.1f} s)")
    fixed = (ph["start"] + ph["tables"] + ph["close"]) * args.workers / n
    overhead = wall * args.workers / n - serial["per_trial"]
    worker_s = statistics.median(o.seconds for o in report.processed)
    print(f"  trials alone (imports included): serial {serial_trials:.1f} s, cluster {ph['trials']:.1f} s, speed-up "
          f"{serial_trials / ph['trials']:.2f}x; a worker's median {worker_s:.3f} s/trial")
    print(f"  per-trial overhead: {overhead:.3f} s/trial (wall x workers / trials - serial s/trial), of which "
          f"{fixed:.3f} fixed (start, tables, close) and {overhead - fixed:.3f} in the trials (imports, scheduling, "
          f"the cores' contention)")
    return serial_job / wall


def bench_cluster(args, root: Path, distinct: dict) -> None:
    """Parts 2-4: serial vs embedded cluster over copies of the distinct trials, ``--repeats`` times, and the checks."""
    import pyarrow.parquet as pq

    from gaitdyn.batch.run import run_batch
    from gaitdyn.batch.sources import collect_trials
    from gaitdyn.moments.pipeline import compute_moments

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
    manifest = data / "manifest.csv"
    manifest.write_text("path,subject,condition,mass,height\n" + "\n".join(rows) + "\n")
    trials = collect_trials([manifest])
    k = args.serial
    ref_cycles = {name: len(compute_moments(c3d).cycles) for name, c3d in distinct.items()}

    out, farm = root / "batch", root / "serial_tables"  # farm: the cluster's trial folders, linked
    speed_ups = []
    for repeat in range(1, args.repeats + 1):
        shutil.rmtree(out, ignore_errors=True)
        report = run_batch(trials, out, plots=False, workers=args.workers, progress=False, say=print)
        assert not report.failed, report.failed
        shutil.rmtree(farm, ignore_errors=True)
        farm.mkdir()
        for subject in sorted({t.trial.split("/")[0] for t in trials}):
            (farm / subject).symlink_to((out / subject).resolve(), target_is_directory=True)
        (serial,) = run_children(manifest, root, [(0, k, farm)])  # serial trials, then the tables over the same results
        pair = run_children(manifest, root, [(0, k, None), (k + 1, k, None)])
        if repeat == 1:
            duration = json.loads((root / "serial0" / trials[0].trial / "summary.json").read_text())["duration_s"]
            print(f"like for like: serial and cluster both run process_trial on each trial (moments, result folder "
                  f"without PNG plots, per-trial tables), then the batch tables and group figures, each from a fresh "
                  f"process (imports included); trials of {args.cycles} gait cycles ({duration:.1f} s of walking)")
        print(f"repeat {repeat} of {args.repeats}:")
        speed_ups.append(print_speed_up(args, report, serial, pair))
    print(f"speed-up of the whole job over {args.repeats} repeat(s): "
          f"{', '.join(f'{x:.2f}' for x in speed_ups)}x; median {statistics.median(speed_ups):.2f}x")
    rerun = run_batch(trials, out, plots=False, workers=args.workers, progress=False, say=print)
    print(f"rerun: {len(rerun.skipped)} skipped, {len(rerun.processed)} processed, {rerun.seconds:.1f} s")

    bad = [t for t, name in origin.items() if (out / t / "moments.csv").read_bytes() !=
           (root / "ref" / name / "moments.csv").read_bytes()]
    long = pq.read_table(out / "cycles.parquet", columns=["trial", "side", "cycle", "variable", "percent"])
    keys = long.group_by(long.column_names).aggregate([]).num_rows
    cycles = long.group_by(["trial", "side", "cycle"]).aggregate([]).num_rows
    same_group = (farm / "group.csv").read_bytes() == (out / "group.csv").read_bytes()
    print(f"identical moments.csv: {len(origin) - len(bad)}/{len(origin)}; parquet rows {long.num_rows}, distinct "
          f"keys {keys}; cycles {cycles} (expected {sum(ref_cycles[n] for n in origin.values())}); serial group.csv "
          f"{'identical to' if same_group else 'DIFFERENT from'} the cluster's")


if __name__ == "__main__":
    main()
