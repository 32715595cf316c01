"""Benchmark: body7 inverse dynamics with both feet loaded over 60,000 frames vs a bare pin.rnea loop.

Run: ``.venv/bin/python pipelines/bench_id.py [--frames N] [--repeat R]``. Prints frames/s and
us/frame for gaitdyn.dynamics.inverse_dynamics (moments, residual, joint reactions, segment
accelerations) and for the floor: one ``pin.rnea(model, data, q[i], v[i], a[i])`` per frame into
a preallocated array (no external forces, no outputs beyond tau). Best of R runs.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.dynamics import ContactLoad, InverseDynamics, segments_to_q
from gaitdyn.models import body7, load


def _trial(model, n, rng):
    t = np.arange(n) / 100.0
    nb = model.njoints - 1
    ang = 0.4 * np.sin(2 * np.pi * 0.9 * t[:, None] + rng.uniform(0, 6, nb))
    root = np.column_stack([1.3 * t, 0.95 + 0.02 * np.sin(2 * np.pi * 1.8 * t)])
    q = segments_to_q(model, root, ang)
    v = rng.normal(size=(n, model.nv))
    a = rng.normal(size=(n, model.nv)) * 10
    loads = []
    for side, phase in (("r", 0.0), ("l", np.pi)):
        on = np.sin(2 * np.pi * 0.9 * t + phase) > -0.2
        force = np.where(on[:, None], np.column_stack([50 * np.sin(5 * t), 700 + 0 * t]), np.nan)
        cop = np.column_stack([1.3 * t + 0.1, 0 * t])
        loads.append(ContactLoad(f"sole_{side}", force, cop))
    return q, v, a, loads


def _best(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=60_000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    n = args.frames
    model = load(body7(segment_parameters(1.80, 72.6))).model
    q, v, a, loads = _trial(model, n, np.random.default_rng(0))
    engine = InverseDynamics(model)

    def floor():
        data = model.createData()
        out = np.empty((n, model.nv))
        rnea = pin.rnea
        for i in range(n):
            out[i] = rnea(model, data, q[i], v[i], a[i])

    t_id = _best(lambda: engine(q, v, a, loads), args.repeat)
    t_floor = _best(floor, args.repeat)
    print(f"body7 inverse dynamics, both feet loaded, {n} frames (best of {args.repeat}):")
    print(f"  gaitdyn.inverse_dynamics: {n / t_id:10.0f} frames/s  {1e6 * t_id / n:6.2f} us/frame")
    print(f"  bare pin.rnea loop:       {n / t_floor:10.0f} frames/s  {1e6 * t_floor / n:6.2f} us/frame")
    print(f"  ratio to the floor: {t_id / t_floor:.2f}x")


if __name__ == "__main__":
    main()
