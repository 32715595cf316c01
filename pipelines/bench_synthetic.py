"""Benchmark of the synthetic gait lab: generate, write, recover.

Usage: ``python pipelines/bench_synthetic.py [--cycles 3]``

Times :func:`gaitdyn.datasets.generate_trial` (and its pelvis fit, the part that dominates),
:func:`gaitdyn.datasets.write_trial` and the moments pipeline on the written C3D, and prints the
6 Hz recovery error of each joint moment (RMS, % of the true peak; issue 9 asks for <= 3 %).
"""

import argparse
import tempfile
import time
from pathlib import Path

from gaitdyn.datasets import generate_trial, read_truth, recovery_errors, synthetic, write_trial
from gaitdyn.moments.pipeline import compute_moments


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=3, help="gait cycles in the trial (default 3)")
    args = ap.parse_args()
    fit_time = []
    fit = synthetic.fit_pelvis

    def timed_fit(*a, **k):
        t0 = time.perf_counter()
        sol = fit(*a, **k)
        fit_time.append(time.perf_counter() - t0)
        return sol

    synthetic.fit_pelvis = timed_fit
    t0 = time.perf_counter()
    trial = generate_trial(n_cycles=args.cycles)
    t1 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        files = write_trial(trial, Path(tmp) / "trial")
        t2 = time.perf_counter()
        result = compute_moments(files["c3d"])
        t3 = time.perf_counter()
        errors = recovery_errors(result, read_truth(files["truth"]))
    print(f"generate_trial ({args.cycles} cycles, {len(trial.time)} frames): {t1 - t0:.2f} s "
          f"(pelvis fit {fit_time[0]:.2f} s)")
    print(f"write_trial (C3D + truth CSV): {t2 - t1:.2f} s")
    print(f"compute_moments on the C3D: {t3 - t2:.2f} s")
    print("6 Hz recovery, RMS % of the true peak:", ", ".join(f"{k} {v:.2f}" for k, v in errors.items()))


if __name__ == "__main__":
    main()
