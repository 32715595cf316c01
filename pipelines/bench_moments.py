"""Benchmark of reading real C3D files and of the whole moments pipeline, per trial-minute.

Usage: ``python pipelines/bench_moments.py [--minutes 5]``

1. Reading: every walking file of ``../shared/data/c3d`` read by :func:`gaitdyn.read_trial`
   (header, parameters and data block with numpy, plate wrenches) in a fresh process: seconds and
   peak resident memory above the process's baseline, each per trial-minute, next to ezc3d's own
   read with its force-platform extraction (``extract_forceplat_data=True``) for comparison. These
   files last 2.5-10 s: their per-minute figures are mostly the fixed cost of one file.
2. A long file: the Vicon trial's frames (markers and analog channels) repeated to ``--minutes``
   and written to a C3D file on disk with ezc3d, then read: seconds and MB per trial-minute. Its
   moments are not computed: at each repetition the subject jumps back to the start, and the
   pipeline rightly refuses the result (22.7 N m/kg at the hip at the first jump).
3. The whole job (:func:`gaitdyn.moments.pipeline.compute_moments` and ``save``) on every walking
   file with the options the real-file tests use (:data:`OPTIONS`): seconds per trial-minute over
   all of them, and where the time goes (cProfile, gaitdyn's own functions).
4. The plots ``gaitdyn moments`` draws (:func:`gaitdyn.viz.moments_plots.plot_result`: angles,
   moments, ground reactions) of each of those results: seconds per result, matplotlib's import
   left out (timed on its own).
"""

import argparse
import cProfile
import io
import json
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SHARED = Path(__file__).resolve().parents[2] / "shared"
C3D = SHARED / "data" / "c3d"
VICON = C3D / "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"
WALKS = ["c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d", "c3dorg_sample00_MotionAnalysis_Walk1.c3d",
         "c3dorg_sample10_TYPE-2a.c3d", "c3dorg_sample10_TYPE-4a.c3d", "c3dorg_sample26_Capture0002.c3d",
         "c3dorg_sample26_Walking_Hybrid_2.c3d", "demotuBMC_Gait.c3d", "ezc3dTestFiles_BTS.c3d"]

#: Options per walking file where its gaps or missing subject data call for them (tests/test_moments_real_files.py).
OPTIONS = {"c3dorg_sample00_MotionAnalysis_Walk1.c3d": {"height": 1.75},
           "c3dorg_sample10_TYPE-2a.c3d": {"height": 1.7, "max_gap": 3.0},
           "c3dorg_sample10_TYPE-4a.c3d": {"height": 1.7, "max_gap": 3.0},
           "c3dorg_sample26_Capture0002.c3d": {"height": 1.7, "max_gap": 0.5,
                                               "static": C3D / "c3dorg_sample26_Capture0008_Standing.c3d"},
           "c3dorg_sample26_Walking_Hybrid_2.c3d": {"height": 1.7, "max_gap": 0.5,
                                                    "static": C3D / "c3dorg_sample26_Standing_Hybrid_2.c3d"},
           "demotuBMC_Gait.c3d": {"height": 1.7, "max_gap": 2.0}}

#: The reading child. Its peak memory is the kernel's high-water mark of its own address space
#: (``VmHWM``, kB): ``ru_maxrss`` carries a parent's peak over an exec (a child of this process, after
#: it has built the long file, would start at about 1 GB and read 0 MB above it).
_CHILD = """
import json, sys, time
import numpy as np
import ezc3d
from gaitdyn.mocap.readers import read_trial
def peak():
    with open("/proc/self/status") as fh:
        return next(int(ln.split()[1]) for ln in fh if ln.startswith("VmHWM:"))
path, what = sys.argv[1], sys.argv[2]
base = peak()
t0 = time.perf_counter()
if what == "gaitdyn":
    trial = read_trial(path)
    minutes = (trial.time[-1] - trial.time[0] + 1 / trial.point_rate) / 60
else:
    c = ezc3d.c3d(path, extract_forceplat_data=True)
    h = c["header"]["points"]
    minutes = (h["last_frame"] - h["first_frame"] + 1) / h["frame_rate"] / 60
seconds = time.perf_counter() - t0
print(json.dumps({"s": seconds, "mb": (peak() - base) / 1024, "minutes": minutes}))
"""


def measure(path: Path, what: str) -> dict:
    """Seconds and peak MB above baseline of one read, in a fresh process."""
    out = subprocess.run([sys.executable, "-c", _CHILD, str(path), what], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def long_file(path: Path, minutes: float) -> None:
    """The Vicon trial's frames repeated to ``minutes``, written as a C3D file."""
    import ezc3d

    c = ezc3d.c3d(str(VICON))
    n = c["data"]["points"].shape[2]
    reps = int(np.ceil(minutes * 60 * 100.0 / n))
    tile = lambda a: np.concatenate([a] * reps, axis=2)  # noqa: E731
    c["data"]["points"] = tile(c["data"]["points"])
    c["data"]["analogs"] = tile(c["data"]["analogs"])
    c["data"]["meta_points"] = {"residuals": tile(c["data"]["meta_points"]["residuals"])}
    c.write(str(path))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=5.0)
    args = parser.parse_args()
    print("reading (fresh process per file; per trial-minute):")
    for name in WALKS:
        ours, ref = measure(C3D / name, "gaitdyn"), measure(C3D / name, "ezc3d")
        print(f"  {name:52s} gaitdyn {ours['s'] / ours['minutes']:6.2f} s {ours['mb'] / ours['minutes']:7.1f} MB"
              f"   ezc3d extraction {ref['s'] / ref['minutes']:6.2f} s {ref['mb'] / ref['minutes']:7.1f} MB")
    from gaitdyn.moments.pipeline import compute_moments

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.c3d"
        long_file(path, args.minutes)
        r = measure(path, "gaitdyn")
        print(f"long file ({r['minutes']:.2f} min on disk): read {r['s'] / r['minutes']:.2f} s and "
              f"{r['mb'] / r['minutes']:.1f} MB per trial-minute")
        prof = cProfile.Profile()
        minutes = seconds = 0.0
        results = {}
        for name in WALKS:
            if name == "ezc3dTestFiles_BTS.c3d":
                continue  # no ankle landmark: refused (tests/test_moments_real_files.py), nothing to time
            t0 = time.perf_counter()
            prof.enable()
            result = compute_moments(C3D / name, **OPTIONS.get(name, {}))
            result.save(Path(tmp) / name)
            prof.disable()
            seconds += time.perf_counter() - t0
            minutes += (result.time[-1] - result.time[0]) / 60
            results[name] = result
        print(f"whole job (read, compute, save) over {len(WALKS) - 1} walking files, {minutes:.2f} min: "
              f"{seconds / minutes:.2f} s per trial-minute")
        s = io.StringIO()
        pstats.Stats(prof, stream=s).sort_stats("cumulative").print_stats(r"gaitdyn/", 12)
        print("\n".join(line for line in s.getvalue().splitlines() if "gaitdyn" in line or "cumtime" in line))
        t0 = time.perf_counter()
        from gaitdyn.viz.moments_plots import plot_result

        imported = time.perf_counter() - t0
        t0 = time.perf_counter()
        for name, result in results.items():
            plot_result(result, Path(tmp) / name)
        print(f"plots (angles, moments, GRF) of those {len(results)} results: "
              f"{(time.perf_counter() - t0) / len(results):.2f} s per result (matplotlib's import {imported:.2f} s)")


if __name__ == "__main__":
    main()
