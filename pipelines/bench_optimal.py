"""Benchmark of gaitdyn.optimal: the tracking gait (Winter's stride) at 1.3 m/s and the predictive
(minimum-effort) gait at 1.0, 1.3 and 1.6 m/s of a 1.80 m, 72.6 kg male, with IPOPT's iteration
counts, wall and CPU times, and the main figures of each solution.

Run: ``.venv/bin/python pipelines/bench_optimal.py [--skip-predictive]``. Goals on a 2-core machine:
tracking < 30 s, predictive < 2 min. The tracking gait is solved on 40 nodes and then refined
to 160 (``solve_tracking``'s default), the predictive one to 80 and 100; the Hessian of each
problem is assembled from one node's (:mod:`gaitdyn.optimal.lagrangian`), which took the tracking
solve from 45 s to 20 s. Anchors: a torque-driven 5-link walker with a
pinned stance foot solves in CasADi in < 5 s (tomvanwouwe1992/2D-gait-simulations); opty's
torque-driven gait2d example and OpenSim Moco's 2-D walking example take minutes.
"""

from __future__ import annotations

import sys
import time

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.commands.simulate import solve_summary
from gaitdyn.errors import ConvergenceError
from gaitdyn.optimal.figures import gait_figures
from gaitdyn.optimal.predictive import solve_predictive
from gaitdyn.optimal.tracking import default_winter_path, solve_tracking, winter_reference
from gaitdyn.optimal.verify import forward_simulation


def _line(name, sol, wall, cpu, figs):
    p1, p2 = figs["vgrf_peaks_bw"]
    return (f"{name}: {solve_summary(sol)} ({wall:.1f} s wall in all, {cpu:.1f} s CPU, problems' construction "
            f"included); stride {sol.stride_length:.3f} m / {sol.stride_time:.3f} s, stance "
            f"{figs['stance_percent']:.1f} %, vGRF peaks {p1:.2f}/{p2:.2f} BW, "
            f"swing knee {figs['swing_knee_flexion_deg']:.0f} deg, ABA driven by the torques off by "
            f"{forward_simulation(sol, 0.2)['max_angle_error_deg']:.2f} deg within 0.2 s")


def main() -> None:
    params = segment_parameters(1.80, 72.6, "male")
    reference = winter_reference(default_winter_path())
    c0, t0 = time.process_time(), time.perf_counter()
    sol = solve_tracking(params, 1.3, reference=reference)
    figs = gait_figures(sol, reference)
    print(_line("tracking 1.3 m/s", sol, time.perf_counter() - t0, time.process_time() - c0, figs)
          + f"; RMS hip/knee/ankle {figs['rms_deg']['hip']:.1f}/{figs['rms_deg']['knee']:.1f}/"
          f"{figs['rms_deg']['ankle']:.1f} deg")
    if "--skip-predictive" in sys.argv:
        return
    for speed in (1.0, 1.3, 1.6):
        c0, t0 = time.process_time(), time.perf_counter()
        try:
            sol = solve_predictive(params, speed)
        except ConvergenceError as exc:
            print(f"predictive {speed} m/s: no gait ({exc}; {time.process_time() - c0:.1f} s CPU)")
            continue
        print(_line(f"predictive {speed} m/s", sol, time.perf_counter() - t0, time.process_time() - c0,
                    gait_figures(sol)))


if __name__ == "__main__":
    main()
