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


def plot_result(result, folder) -> dict[str, str]:
    """Draw the result's angle, moment and ground-reaction plots into ``folder``; their names by kind.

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
        plot_joint_angles(angles, path=folder / PLOTS["angles_png"])
        written["angles_png"] = PLOTS["angles_png"]
    moments = _by_variable(curves, "Nm_per_kg")
    if moments:
        plot_joint_moments(moments, path=folder / PLOTS["moments_png"])
        written["moments_png"] = PLOTS["moments_png"]
    forces = {s: np.where(result.loads[s].loaded[:, None], result.loads[s].force, np.nan) for s in result.loads}
    plot_grf(result.time, forces, body_weight=result.mass * GRAVITY, path=folder / PLOTS["grf_png"])
    written["grf_png"] = PLOTS["grf_png"]
    return written
