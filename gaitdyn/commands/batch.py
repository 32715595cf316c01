"""``gaitdyn batch``: the moments pipeline over many trials on Dask, resumable, with group tables."""

from __future__ import annotations

import argparse
import sys

from gaitdyn.errors import FileFormatError

#: What ``gaitdyn batch --help`` says above the options.
DESCRIPTION = ("Example: gaitdyn batch data/ -o results/  |  gaitdyn batch manifest.csv -o results/ --scheduler "
               "tcp://scheduler-host:8786  |  gaitdyn batch 'lab/*/walk_*.c3d' --subjects subjects.csv -o results/. "
               "Rerunning skips the trials done with the same settings and input; failures go to failures.csv "
               "and the exit status is 1 when any trial failed.")


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("batch", description=DESCRIPTION,
                       help="joint moments of many trials in parallel (Dask): per-trial results and group tables")
    p.add_argument("sources", nargs="+", help="folders (every *.c3d below), glob patterns, or manifest .csv files "
                   "(columns path, subject, condition, mass, height, static)")
    p.add_argument("-o", "--output", required=True, help="output folder: one result folder per trial, and the tables")
    p.add_argument("--settings", help="moments options for every trial: a result's settings.json, or a JSON object "
                   "such as {\"cutoff\": 8, \"model\": \"leg3\"} (default gaitdyn moments' defaults; mass and "
                   "height come per trial)")
    p.add_argument("--subjects", help="CSV subject, mass, height (optional condition) for folder and glob trials "
                   "(their subject is the folder holding the file)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://127.0.0.1:8786 "
                   "(default: an embedded cluster on this machine)")
    p.add_argument("--workers", type=int, help="embedded cluster: worker processes (default: one per core)")
    p.add_argument("--memory-limit", default="auto", help="embedded cluster: memory per worker, e.g. 2GiB "
                   "(default auto: the machine's memory shared among the workers)")
    p.add_argument("--no-plots", action="store_true", help="skip each trial's PNG plots")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def run(args) -> int:
    from gaitdyn.batch.adapter import options_from
    from gaitdyn.batch.run import run_batch
    from gaitdyn.batch.sources import collect_trials

    if args.workers is not None and args.workers < 1:
        raise FileFormatError(f"--workers must be at least 1, got {args.workers}")
    trials = collect_trials(args.sources, args.subjects)
    report = run_batch(trials, args.output, options=options_from(args.settings), plots=not args.no_plots,
                       scheduler=args.scheduler, workers=args.workers, memory_limit=args.memory_limit,
                       progress=not args.no_progress, say=lambda m: print(m, file=sys.stderr))
    ok = sum(o.error is None for o in report.processed)
    print(f"{len(trials)} trial(s): {ok} processed, {len(report.skipped)} skipped (done already), "
          f"{len(report.failed)} failed, in {report.seconds:.1f} s")
    for kind, path in report.outputs.items():
        print(f"{kind:18s} {path}")
    if report.failed:
        print(f"{len(report.failed)} of {len(trials)} trial(s) failed: see {report.outputs['failures']}",
              file=sys.stderr)
        return 1
    return 0
