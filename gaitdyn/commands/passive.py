"""``gaitdyn passive``: periodic gaits of the passive walkers, their stability and slope sweeps."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

from gaitdyn.errors import ModelError
from gaitdyn.io import check_output_file
from gaitdyn.models.walkers import CompassParams, KneedParams

EXAMPLE = ("Examples: gaitdyn passive simplest --slope 0.009rad; gaitdyn passive compass --slope 3deg "
           "--params m=5,m_H=10; gaitdyn passive simplest --slope 0.009rad --sweep 0.012:0.0195:0.0001rad "
           "-o bif; gaitdyn passive kneed --slope 0.05036852rad --steps 6 -o kneed_walk")


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("passive", help="passive dynamic walking: periodic gait, stability, slope sweep",
                       description="Find the period-one gait of a passive walker on a slope and its stability. "
                       + EXAMPLE)
    p.add_argument("walker", choices=("simplest", "compass", "kneed"))
    p.add_argument("--slope", required=True, help="slope with unit, e.g. 3deg or 0.009rad (no unit: rad)")
    p.add_argument("--params", default="", help="k=v,... walker parameters (compass: m,m_H,a,b,g; "
                   "kneed: m_h,m_t,m_s,a1,b1,a2,b2,g; kg, m, m/s^2)")
    p.add_argument("--short", action="store_true", help="simplest walker: the short-period gait")
    p.add_argument("--sweep", help="START:STOP:STEP[deg|rad]: continuation and bifurcation diagram (PNG+CSV)")
    p.add_argument("--transient", type=int, default=300, help="sweep: steps discarded per slope (default 300)")
    p.add_argument("--record", type=int, default=32, help="sweep: steps kept per slope (default 32)")
    p.add_argument("--steps", type=int, help="simulate N steps from the fixed point: STEM.npz (trajectory) and "
                   "STEM_limit_cycle.png (phase portrait)")
    p.add_argument("--replay", action="store_true", help="with --steps: also write STEM.html, the 3-D replay")
    p.add_argument("-o", "--output", help="output stem: STEM.csv + STEM.png (sweep), STEM.npz (steps); "
                   "default passive_<walker>")
    return p


def parse_angle(text: str) -> float:
    """An angle with an optional unit (``3deg``, ``0.05rad``; rad by default), in rad.

    Examples
    --------
    >>> round(parse_angle("3deg"), 6), parse_angle("0.009rad"), parse_angle("0.01")
    (0.05236, 0.009, 0.01)
    """
    t = text.strip().lower()
    for unit, f in (("deg", math.pi / 180), ("rad", 1.0)):
        if t.endswith(unit):
            t, scale = t[: -len(unit)], f
            break
    else:
        scale = 1.0
    try:
        v = float(t) * scale
    except ValueError:
        raise ModelError(f"cannot read the angle {text!r}: give a number with deg or rad, e.g. 3deg") from None
    if not math.isfinite(v):
        raise ModelError(f"angle {text!r} is not finite")
    return v


def parse_sweep(text: str) -> np.ndarray:
    """``START:STOP:STEP[unit]`` (unit on the last field or on each) as slopes in rad, STOP included.

    Examples
    --------
    >>> parse_sweep("1:2:0.5deg").round(5).tolist()
    [0.01745, 0.02618, 0.03491]
    """
    parts = text.split(":")
    if len(parts) != 3:
        raise ModelError(f"--sweep must be START:STOP:STEP, got {text!r}")
    unit = "deg" if parts[2].strip().lower().endswith("deg") else "rad"
    vals = [parse_angle(p if p.strip().lower()[-3:] in ("deg", "rad") else p + unit) for p in parts]
    start, stop, step = vals
    if step <= 0 or stop <= start:
        raise ModelError(f"--sweep needs START < STOP and STEP > 0, got {text!r}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > 5000:
        raise ModelError(f"--sweep asks for {n} slopes; at most 5000")
    return start + step * np.arange(n)


def parse_params(text: str, walker: str):
    """``k=v,...`` into the walker's parameter object and gravity."""
    values = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        if "=" not in item:
            raise ModelError(f"--params items must be k=v, got {item!r}")
        k, v = (s.strip() for s in item.split("=", 1))
        try:
            values[k] = float(v)
        except ValueError:
            raise ModelError(f"--params {k} must be a number, got {v!r}") from None
    if walker == "simplest":
        if values:
            raise ModelError("the simplest walker has no parameters (g = l = 1, m/M -> 0)")
        return None, 1.0
    g = values.pop("g", 9.8)
    if not (math.isfinite(g) and g > 0):
        raise ModelError(f"gravity must be positive, got g={g}")
    cls = CompassParams if walker == "compass" else KneedParams
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ModelError(f"unknown {walker} parameter(s) {', '.join(unknown)}; known: {', '.join(sorted(names))}, g")
    return cls(**values), g


def build_walker(walker: str, params, g):
    from gaitdyn.passive import compass_walker, kneed_walker, simplest_walker

    if walker == "simplest":
        return simplest_walker()
    return (compass_walker if walker == "compass" else kneed_walker)(params, g=g)


def format_gait(gait) -> str:
    """The gait as text: fixed point, step period, step length, eigenvalues, stability."""
    w = gait.walker
    unit_t = "" if w.name == "simplest" else " s"
    unit_l = " l" if w.name == "simplest" else " m"
    lines = [f"{w.name} walker, slope {gait.slope:.8g} rad ({math.degrees(gait.slope):.5g} deg)",
             "post-impact fixed point (angles from the slope normal, rad; rates rad/s):"]
    lines += [f"  {n:14s} {v: .10f}" for n, v in zip(w.labels, gait.state, strict=True)]
    pub = gait.published()
    if w.name != "simplest":
        lines.append("  published convention (angles from the vertical): "
                     + ", ".join(f"{n}={v:.4f}" for n, v in zip(pub["labels"], pub["state"], strict=True)))
    lines.append(f"step period    {gait.period:.6f}{unit_t}"
                 + (f"  (phases {', '.join(f'{t:.5f}' for t in gait.phase_times)})" if len(gait.phase_times) > 1
                    else ""))
    lines.append(f"step length    {gait.step_length:.6f}{unit_l}")
    ev = [e for e in gait.eigenvalues if abs(e) > 1e-9]
    lines.append("eigenvalues    " + ", ".join(f"{e.real:.6f}{e.imag:+.6f}i" if abs(e.imag) > 1e-12
                                                else f"{e.real:.6f}" for e in ev)
                 + f"  (|lambda|max {gait.spectral_radius:.5f}; others 0)")
    lines.append(f"stability      {'stable' if gait.stable else 'UNSTABLE'}   (residual {gait.residual:.1e})")
    return "\n".join(lines)


def run(args) -> int:
    from gaitdyn.passive import find_gait

    slope = parse_angle(args.slope)
    params, g = parse_params(args.params, args.walker)
    if args.steps is not None and args.steps < 1:
        raise ModelError(f"--steps must be at least 1, got {args.steps}")
    slopes = parse_sweep(args.sweep) if args.sweep else None
    stem = Path(args.output or f"passive_{args.walker}")
    outputs = []
    if slopes is not None:
        outputs += [stem.with_suffix(".csv"), stem.with_suffix(".png")]
    if args.steps:
        outputs += [stem.with_name(stem.name + "_limit_cycle.png"), stem.with_suffix(".npz")]
    if args.replay and not args.steps:
        raise ModelError("--replay needs --steps N (the steps to replay)")
    if args.replay:
        outputs.insert(-1, stem.with_suffix(".html"))
    for o in outputs:
        check_output_file(o)
    walker = build_walker(args.walker, params, g)
    guess = walker.guess(slope, short=True) if (args.short and args.walker == "simplest") else None
    gait = find_gait(walker, slope, guess, phase_times=[3.1] if guess is not None else None)
    print(format_gait(gait))
    if args.walker == "kneed":
        from gaitdyn.passive.replay import swing_clearance

        c = swing_clearance(gait)
        print(f"swing-foot clearance after knee strike: min {c['min_after_knee_strike']:.5f} m "
              f"(positive until heel strike: {'yes' if c['positive_after_knee_strike'] else 'NO'})")
    if slopes is not None:
        from gaitdyn.passive.continuation import bifurcation_diagram, write_diagram_csv
        from gaitdyn.viz.passive_plots import plot_bifurcation

        d = bifurcation_diagram(walker, slopes, transient=args.transient, record=args.record,
                                progress=sys.stderr.isatty())
        b = d["branch"]
        pd = f"{b.period_doubling:.6f} rad" if b.period_doubling else "not in the range"
        print(f"continuation: {len(b.gaits)} of {len(slopes)} slopes, period doubling: {pd}"
              + (f"; branch stopped at {b.slopes[-1]:.6g} rad" if b.stopped else ""))
        write_diagram_csv(d, outputs[0])
        plot_bifurcation(d, outputs[1], title=f"{args.walker} walker: bifurcation diagram",
                         time_unit="sqrt(l/g)" if args.walker == "simplest" else "s")
        print(f"wrote {outputs[0]} and {outputs[1]}")
    if args.steps:
        from gaitdyn.passive import simulate
        from gaitdyn.passive.replay import walk
        from gaitdyn.viz.passive_plots import plot_limit_cycle

        plot_limit_cycle(simulate(walker, gait.state, slope, args.steps), outputs[-2 - bool(args.replay)],
                         title=f"{args.walker} walker: limit cycle",
                         time_unit="sqrt(l/g)" if args.walker == "simplest" else "s")

        traj = walk(gait, args.steps)
        traj.save(outputs[-1])
        print(f"wrote {args.steps} steps ({len(traj.time)} samples) to {outputs[-1]}")
        if args.replay:
            from gaitdyn.viz import write_html

            write_html(traj, outputs[-2])
            print(f"wrote the replay to {outputs[-2]}")
    return 0
