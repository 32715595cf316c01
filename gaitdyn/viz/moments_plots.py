"""The plots of a moments result: joint angles, joint moments and ground reactions (PNG).

Drawn from :func:`gaitdyn.moments.outputs.cycle_curves` (each column over its side's gait cycles)
by :mod:`gaitdyn.viz.plots`; the ``gaitdyn moments`` and ``gaitdyn demo`` commands call
:func:`plot_result` into the result's folder.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitdyn.conventions import GRAVITY, parse_column
from gaitdyn.moments.outputs import cycle_curves
from gaitdyn.viz.plots import plot_grf, plot_joint_angles, plot_joint_moments

__all__ = ["PLOTS", "plot_result"]

#: Kind -> file name of the plots :func:`plot_result` draws.
PLOTS = {"angles_png": "angles.png", "moments_png": "moments.png", "grf_png": "grf.png"}


def _label(name: str) -> str:
    """``hip_r_extension_moment_Nm`` -> ``hip extension`` (the side goes to the legend)."""
    col = parse_column(name)
    return f"{col.subject} {col.quantity.removesuffix('_moment').replace('_', ' ')}"


def _by_variable(curves: dict, unit: str) -> dict:
    """``{label: {side: (n_cycles, 101)}}`` of the columns in ``unit``."""
    groups: dict[str, dict] = {}
    for name, sides in curves.items():
        if parse_column(name).unit == unit:
            groups.setdefault(_label(name), {}).update(sides)
    return groups


def _toe_off(result, kinetic: bool) -> dict:
    """Per side, the foot off (% of cycle) of the cycles :func:`cycle_curves` averages."""
    out = {}
    for side in result.sides:
        pct = [c.foot_off_percent for c in result.cycles_of(side)
               if c.stride_ok and c.foot_off is not None and (c.on_plate or not kinetic)]
        if pct:
            out[side] = pct
    return out


def plot_result(result, folder) -> dict[str, str]:
    """Draw the result's angle, moment and ground-reaction plots into ``folder``; their names by kind.

    The angle and moment plots have the shipped normative bands behind (:mod:`gaitdyn.viz.normative`)
    and each side's mean foot off as a dotted line.

    Examples
    --------
    >>> plot_result(result, "results")  # doctest: +SKIP
    {'angles_png': 'angles.png', 'moments_png': 'moments.png', 'grf_png': 'grf.png'}
    """
    folder = Path(folder)
    curves = cycle_curves(result)
    written = {}
    angles = _by_variable(curves, "deg")
    if angles:
        plot_joint_angles(angles, path=folder / PLOTS["angles_png"], toe_off=_toe_off(result, kinetic=False))
        written["angles_png"] = PLOTS["angles_png"]
    moments = _by_variable(curves, "Nm_per_kg")
    if moments:
        plot_joint_moments(moments, path=folder / PLOTS["moments_png"], toe_off=_toe_off(result, kinetic=True))
        written["moments_png"] = PLOTS["moments_png"]
    forces = {s: np.where(result.loads[s].loaded[:, None], result.loads[s].force, np.nan) for s in result.loads}
    plot_grf(result.time, forces, body_weight=result.mass * GRAVITY, path=folder / PLOTS["grf_png"])
    written["grf_png"] = PLOTS["grf_png"]
    return written
