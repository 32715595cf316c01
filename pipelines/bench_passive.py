"""Benchmark of gaitdyn.passive: the compass gait's fixed point from a cold start, and a 100-point
slope continuation with the stability (all eigenvalues of the step map) at every point.

Run: ``.venv/bin/python pipelines/bench_passive.py``. Goal: fixed point < 0.2 s, continuation < 5 s
(a plain scipy shooting code: about 0.6 s and 17 s).
"""

from __future__ import annotations

import time

import numpy as np

from gaitdyn.passive import compass_walker, find_gait
from gaitdyn.passive.continuation import continue_in_slope


def main() -> None:
    gamma = np.deg2rad(3.0)
    t0 = time.perf_counter()
    walker = compass_walker()
    gait = find_gait(walker, gamma)  # from the walker's rough guess; includes building the CasADi functions
    t_cold = time.perf_counter() - t0
    t0 = time.perf_counter()
    find_gait(walker, gamma)  # functions cached, same rough guess
    t_warm = time.perf_counter() - t0
    print(f"compass fixed point from a rough guess: {t_cold:.3f} s with the CasADi build, "
          f"{t_warm:.3f} s with the functions cached; state {np.round(gait.published()['state'], 4)}")
    slopes = np.deg2rad(np.linspace(0.5, 4.0, 100))
    t0 = time.perf_counter()
    branch = continue_in_slope(walker, slopes)
    t_cont = time.perf_counter() - t0
    n_stable = sum(g.stable for g in branch.gaits)
    rho = max(g.spectral_radius for g in branch.gaits)
    print(f"continuation over {len(slopes)} slopes (0.5-4 deg, warm starts, eigenvalues at each): "
          f"{t_cont:.3f} s; {len(branch.gaits)} gaits, {n_stable} stable, max |lambda| {rho:.4f}")


if __name__ == "__main__":
    main()
