"""Benchmark of the whole moments pipeline: read -> clean -> kinematics -> inverse dynamics -> write.

Usage: ``python pipelines/bench_moments.py [--minutes 10]``

Runs on the Vicon trial of ``../shared/data/c3d`` and on a long trial made by repeating that
trial's markers and plates end to end (a timing load, not a physical walk). Prints seconds per
trial-minute and where the time goes (cProfile, cumulative, gaitdyn's own functions).
"""

import argparse
import cProfile
import dataclasses
import io
import pstats
import tempfile
import time
from pathlib import Path

import numpy as np

from gaitdyn.mocap.readers import read_trial
from gaitdyn.mocap.trial import Trial
from gaitdyn.moments.outputs import write_outputs
from gaitdyn.moments.pipeline import compute_moments

SHARED = Path(__file__).resolve().parents[2] / "shared"
VICON = SHARED / "data" / "c3d" / "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"


def repeated(trial: Trial, minutes: float) -> Trial:
    """The trial's frames repeated until it lasts ``minutes``."""
    reps = int(np.ceil(minutes * 60 / (trial.time[-1] - trial.time[0])))
    n = len(trial.time)
    tile = lambda a: np.concatenate([a] * reps)  # noqa: E731
    plates = [dataclasses.replace(p, force=tile(p.force), moment=tile(p.moment), free_moment=tile(p.free_moment),
                                  cop=tile(p.cop)) for p in trial.forceplates]
    return dataclasses.replace(trial, markers={k: tile(v) for k, v in trial.markers.items()},
                               time=trial.time[0] + np.arange(n * reps) / trial.point_rate, forceplates=plates,
                               analogs={}, events=[], model_outputs={})


def run(label: str, trial, out: Path) -> None:
    minutes = (trial.time[-1] - trial.time[0]) / 60 if isinstance(trial, Trial) else None
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    result = compute_moments(trial)
    t1 = time.perf_counter()
    write_outputs(result, out)
    prof.disable()
    t2 = time.perf_counter()
    minutes = minutes or (result.time[-1] - result.time[0]) / 60
    print(f"{label}: {len(result.time)} frames ({minutes:.2f} min): compute {t1 - t0:.2f} s, write {t2 - t1:.2f} s, "
          f"{(t2 - t0) / minutes:.2f} s per trial-minute")
    s = io.StringIO()
    pstats.Stats(prof, stream=s).sort_stats("cumulative").print_stats(r"gaitdyn/(mocap|moments|dynamics)", 12)
    print("\n".join(line for line in s.getvalue().splitlines() if "gaitdyn" in line or "cumtime" in line))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        run("Vicon trial", VICON, Path(tmp) / "a")
        run("long trial", repeated(read_trial(VICON), args.minutes), Path(tmp) / "b")


if __name__ == "__main__":
    main()
