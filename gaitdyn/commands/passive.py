"""``gaitdyn passive``: periodic gaits of the passive walkers, their stability and slope sweeps.

Every number on the command line is read here and checked against its bounds (one-line
:class:`~gaitdyn.errors.ModelError`, exit 2): angles need a unit (``3deg``, ``0.009rad``) and may be
negative (``--slope -0.009rad``, uphill).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import re
import sys
from decimal import Decimal, InvalidOperation
from pathlib import Path

import numpy as np

from gaitdyn.errors import ModelError
from gaitdyn.io import check_output_file
from gaitdyn.models.walkers import CompassParams, KneedParams

EXAMPLE = ("Examples: gaitdyn passive simplest --slope 0.009rad; gaitdyn passive compass --slope 3deg "
           "--params m=5,m_H=10; gaitdyn passive simplest --slope 0.009rad --sweep 0.012:0.0195:0.0001rad "
           "-o bif; gaitdyn passive kneed --slope 0.05036852rad --steps 6 -o kneed_walk")

#: Each walker's parameter class (None: the simplest walker has none).
PARAMS = {"simplest": None, "compass": CompassParams, "kneed": KneedParams}
#: Angle units and their size in rad.
UNITS = {"deg": math.pi / 180, "rad": 1.0}
#: Largest slope magnitude, rad (exclusive: a wall).
MAX_SLOPE = math.pi / 2
#: Bounds of the integer options, inclusive.
INT_BOUNDS = {"--transient": (0, 100_000), "--record": (1, 10_000), "--steps": (1, 1_000)}
MAX_SWEEP = 5000


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("passive", help="passive dynamic walking: periodic gait, stability, slope sweep",
                       description="Find the period-one gait of a passive walker on a slope and its stability. "
                       + EXAMPLE)
    # "-0.009rad" and "-0.01:0.01:0.001rad" are values, not options: no option of passive looks like a
    # number (argparse's own test, from Python 3.13 on, is this one)
    p._negative_number_matcher = re.compile(r"^-\.?\d")
    p.add_argument("walker", choices=tuple(PARAMS))
    p.add_argument("--slope", required=True, metavar="ANGLE",
                   help="slope with its unit, e.g. 3deg, 0.009rad; negative: uphill")
    p.add_argument("--params", default="", metavar="K=V,...", help="k=v,... walker parameters (compass: m,m_H,a,b,g; "
                   "kneed: m_h,m_t,m_s,a1,b1,a2,b2,g; kg, m, m/s^2; positive)")
    p.add_argument("--short", action="store_true", help="simplest walker: the short-period gait")
    p.add_argument("--sweep", metavar="START:STOP:STEP",
                   help="a unit on STEP (or the same on each), e.g. "
                   "0.012:0.0195:0.0001rad: continuation and bifurcation diagram (PNG+CSV), "
                   f"at most {MAX_SWEEP} slopes")
    p.add_argument("--transient", default="300", metavar="N", help="sweep: steps discarded per slope (default 300; "
                   f"0 to {INT_BOUNDS['--transient'][1]})")
    p.add_argument("--record", default="32", metavar="N", help="sweep: steps kept per slope (default 32; "
                   f"1 to {INT_BOUNDS['--record'][1]})")
    p.add_argument("--steps", metavar="N",
                   help=f"simulate N steps from the fixed point (1 to {INT_BOUNDS['--steps'][1]}): "
                   "STEM.npz (trajectory) and STEM_limit_cycle.png (phase portrait)")
    p.add_argument("--replay", action="store_true", help="with --steps: also write STEM.html, the 3-D replay")
    p.add_argument("-o", "--output", help="output stem: STEM.csv + STEM.png (sweep), STEM.npz (steps); "
                   "default passive_<walker>")
    return p


def _split_unit(text: str) -> tuple[str, str | None]:
    """``"3deg" -> ("3", "deg")``; ``"3" -> ("3", None)``."""
    t = text.strip().lower()
    for unit in UNITS:
        if t.endswith(unit):
            return t[: -len(unit)].strip(), unit
    return t, None


def _number(text: str, option: str, whole: str) -> Decimal:
    try:
        d = Decimal(text)
    except InvalidOperation:
        raise ModelError(f"cannot read {option} {whole!r}: give a number with deg or rad, e.g. 3deg") from None
    if not d.is_finite():
        raise ModelError(f"{option} {whole!r} is not finite")
    return d


def _check_slope(v: float, option: str, text: str) -> float:
    if not abs(v) < MAX_SLOPE:
        raise ModelError(f"{option} {text} is {math.degrees(v):.4g} deg: a slope lies strictly between "
                         "-90deg and 90deg")
    return v


def parse_angle(text: str, option: str = "--slope") -> float:
    """A slope with its unit (``3deg``, ``0.05rad``, ``-0.009rad``), in rad, strictly within +-90 deg.

    Raises
    ------
    ModelError
        No unit (``give a unit: 3deg or 3rad``), not a number, not finite, or too steep.

    Examples
    --------
    >>> round(parse_angle("3deg"), 6), parse_angle("0.009rad"), parse_angle("-0.009RAD")
    (0.05236, 0.009, -0.009)
    >>> parse_angle("3")
    Traceback (most recent call last):
    ...
    gaitdyn.errors.ModelError: --slope 3: give a unit: 3deg or 3rad
    """
    number, unit = _split_unit(text)
    if unit is None:
        _number(number, option, text)
        raise ModelError(f"{option} {text.strip()}: give a unit: {number}deg or {number}rad")
    return _check_slope(float(_number(number, option, text)) * UNITS[unit], option, text)


def parse_sweep(text: str) -> np.ndarray:
    """``START:STOP:STEP`` with a unit (on STEP, or the same on each) as slopes in rad, STOP included.

    The grid is exact in the given unit (``0.0192``, not ``0.019200000000000002``).

    Examples
    --------
    >>> parse_sweep("1:2:0.5deg").round(5).tolist()
    [0.01745, 0.02618, 0.03491]
    >>> parse_sweep("0.0190:0.0192:0.0001rad").tolist()
    [0.019, 0.0191, 0.0192]
    """
    parts = text.split(":")
    if len(parts) != 3:
        raise ModelError(f"--sweep must be START:STOP:STEP with a unit, e.g. 0.012:0.0195:0.0001rad; got {text!r}")
    split = [_split_unit(p) for p in parts]
    unit = split[2][1]
    if unit is None:
        raise ModelError(f"--sweep {text}: give a unit: {text}deg or {text}rad")
    if any(u not in (None, unit) for _, u in split):
        raise ModelError(f"--sweep {text}: START, STOP and STEP take one unit (the one on STEP, {unit})")
    start, stop, step = (_number(n, "--sweep", text) for n, _ in split)
    if step <= 0 or stop <= start:
        raise ModelError(f"--sweep needs START < STOP and STEP > 0, got {text!r}")
    n = int((stop - start) / step) + 1
    if n > MAX_SWEEP:
        raise ModelError(f"--sweep {text} asks for {n} slopes; at most {MAX_SWEEP}")
    for end in (start, stop):
        _check_slope(float(end) * UNITS[unit], "--sweep", text)
    return np.array([float(start + i * step) for i in range(n)]) * UNITS[unit]


def parse_int(text: str | None, option: str) -> int | None:
    """An integer option within :data:`INT_BOUNDS` (None stays None).

    Examples
    --------
    >>> parse_int("40", "--transient")
    40
    >>> parse_int("0", "--steps")
    Traceback (most recent call last):
    ...
    gaitdyn.errors.ModelError: --steps 0 is out of range: give a whole number from 1 to 1000
    """
    if text is None:
        return None
    lo, hi = INT_BOUNDS[option]
    try:
        v = int(text.strip())
    except ValueError:
        raise ModelError(f"{option} {text!r} is not a whole number (from {lo} to {hi})") from None
    if not lo <= v <= hi:
        raise ModelError(f"{option} {v} is out of range: give a whole number from {lo} to {hi}")
    return v


def parse_params(text: str, walker: str):
    """``k=v,...`` into the walker's parameter object and gravity (m/s^2, 9.8 by default)."""
    values = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        if "=" not in item:
            raise ModelError(f"--params items must be k=v, got {item!r}")
        k, v = (s.strip() for s in item.split("=", 1))
        try:
            values[k] = float(v)
        except ValueError:
            raise ModelError(f"--params {k} must be a number, got {v!r}") from None
    cls = PARAMS[walker]
    if cls is None:
        if values:
            raise ModelError(f"the {walker} walker has no parameters (g = l = 1, m/M -> 0)")
        return None, 1.0
    g = values.pop("g", 9.8)
    if not (math.isfinite(g) and g > 0):
        raise ModelError(f"gravity must be positive and finite, got g={g}")
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ModelError(f"unknown {walker} parameter(s) {', '.join(unknown)}; known: {', '.join(sorted(names))}, g")
    return cls(**values), g


def build_walker(walker: str, params, g):
    """The named walker, from its parameters (:data:`PARAMS`) and gravity."""
    from gaitdyn.passive import WALKERS

    return WALKERS[walker]() if PARAMS[walker] is None else WALKERS[walker](params, g=g)


def _slopes_text(slopes, most: int = 12) -> str:
    """``0.0181, 0.0183 rad`` (at most ``most`` listed, then how many more)."""
    shown = ", ".join(f"{s:.6g}" for s in slopes[:most])
    more = f" and {len(slopes) - most} more" if len(slopes) > most else ""
    return f"{shown}{more} rad"


def sweep_summary(d) -> str:
    """Two lines: the period-one branch (and its period doubling), and where the iterated walker fell.

    Examples
    --------
    >>> from gaitdyn.passive.continuation import BifurcationDiagram
    >>> per = np.array([[3.9, 3.8, np.nan]])
    >>> print(sweep_summary(BifurcationDiagram(np.array([0.0181, 0.0182, 0.0183]), per, per)))
    iterated step map: 2 of 3 slopes walked; fell at 0.0183 rad
    """
    lines = []
    b, n = d.branch, len(d.slope)
    if b is not None:
        pd = f"{b.period_doubling:.6g} rad" if b.period_doubling is not None else "not in the range"
        ends = f" (the branch ends after {b.slopes[-1]:.6g} rad)" if b.stopped else ""
        lines.append(f"period-one gait found at {len(b.gaits)} of {n} slopes{ends}; period doubling: {pd}")
    fell = d.fell_at
    walked = f"iterated step map: {n - len(fell)} of {n} slopes walked"
    lines.append(walked + (f"; fell at {_slopes_text(fell)}" if len(fell) else ""))
    return "\n".join(lines)


def format_gait(gait) -> str:
    """The gait as text: fixed point, step period, step length, eigenvalues, stability."""
    w = gait.walker
    lines = [f"{w.name} walker, slope {gait.slope:.8g} rad ({math.degrees(gait.slope):.5g} deg)",
             f"post-impact fixed point (angles from the slope normal, rad; rates rad/{w.time_unit}):"]
    lines += [f"  {n:14s} {round(v, 10) + 0.0: .10f}" for n, v in zip(w.labels, gait.state, strict=True)]  # no -0.0
    if w.publish is not None:
        pub = gait.published()
        lines.append("  published convention (angles from the vertical): "
                     + ", ".join(f"{n}={v:.4f}" for n, v in zip(pub["labels"], pub["state"], strict=True)))
    lines.append(f"step period    {gait.period:.6f} {w.time_unit}"
                 + (f"  (phases {', '.join(f'{t:.5f}' for t in gait.phase_times)})" if len(gait.phase_times) > 1
                    else ""))
    lines.append(f"step length    {gait.step_length:.6f} {w.length_unit}")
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
    n_steps = parse_int(args.steps, "--steps")
    transient, record = parse_int(args.transient, "--transient"), parse_int(args.record, "--record")
    slopes = parse_sweep(args.sweep) if args.sweep else None
    if args.replay and not n_steps:
        raise ModelError("--replay needs --steps N (the steps to replay)")
    stem = Path(args.output or f"passive_{args.walker}")
    outputs = []
    if slopes is not None:
        outputs += [stem.with_suffix(".csv"), stem.with_suffix(".png")]
    if n_steps:
        outputs += [stem.with_name(stem.name + "_limit_cycle.png"), stem.with_suffix(".npz")]
    if args.replay:
        outputs.insert(-1, stem.with_suffix(".html"))
    for o in outputs:
        check_output_file(o)
    walker = build_walker(args.walker, params, g)
    if args.short and walker.short_guess is None:
        raise ModelError(f"--short: only the simplest walker has a known short-period gait, not the {args.walker}")
    guess, taus = walker.short_guess(slope) if args.short else (None, None)
    gait = find_gait(walker, slope, guess, phase_times=taus)
    print(format_gait(gait))
    if walker.has_knees:
        from gaitdyn.passive.replay import swing_clearance

        c = swing_clearance(gait)
        print(f"swing-foot clearance after knee strike: min {c.min_after_knee_strike:.5f} {walker.length_unit} "
              f"(positive until heel strike: {'yes' if c.positive_after_knee_strike else 'NO'})")
    if slopes is not None:
        from gaitdyn.passive.continuation import bifurcation_diagram, write_diagram_csv
        from gaitdyn.viz.passive_plots import plot_bifurcation

        d = bifurcation_diagram(walker, slopes, transient=transient, record=record, progress=sys.stderr.isatty())
        print(sweep_summary(d))
        write_diagram_csv(d, outputs[0])
        plot_bifurcation(d, outputs[1], title=f"{args.walker} walker: bifurcation diagram")
        print(f"wrote {outputs[0]} and {outputs[1]}")
    if n_steps:
        from gaitdyn.passive import simulate
        from gaitdyn.passive.replay import walk
        from gaitdyn.viz.passive_plots import plot_limit_cycle

        plot_limit_cycle(simulate(walker, gait.state, slope, n_steps), outputs[-2 - bool(args.replay)],
                         title=f"{args.walker} walker: limit cycle", time_unit=walker.time_unit)
        traj = walk(gait, n_steps)
        traj.save(outputs[-1])
        print(f"wrote {n_steps} steps ({len(traj.time)} samples) to {outputs[-1]}")
        if args.replay:
            from gaitdyn.viz import write_html

            write_html(traj, outputs[-2])
            print(f"wrote the replay to {outputs[-2]}")
    return 0
