"""Gait plots people expect: variables over the gait cycle (mean +- SD per side) and GRF over time.

Every function takes plain arrays and dicts, draws on a fresh :class:`matplotlib.figure.Figure`
(Agg canvas, no pyplot state), writes a PNG when given a path (atomically), and returns the figure
so callers and tests can inspect it.

Inputs
------
cycles : dict[str, dict[str, array (n_cycles, n_points)]]
    Per variable (e.g. ``"hip flexion"``, ``"knee_extension_moment"``), per side (``"r"``/``"l"``,
    or any label), one row per gait cycle normalised to ``n_points`` samples from 0 to 100 % of the
    cycle (gaitdyn uses 101). A single cycle may be given as a 1-D array.
units : str or dict[str, str]
    The unit of every variable, or per variable (``"deg"``, ``"N·m/kg"``, ``"N"``, ``"BW"``).
normative : dict[str, str | path | tuple]
    Per variable, a CSV with columns ``percent, mean, sd`` (``#`` comment lines allowed: put the
    citation there), or a ``(percent, mean, sd)`` tuple of arrays. Drawn as a grey band.

Each panel has one solid line per side (the mean, label ``"right"``/``"left"``), a band of ±1 SD
around it, and a dashed ``"normative"`` line when a normative band is given. Panels are titled by
variable; the y label carries the unit in parentheses, the x label is ``Gait cycle (%)``.

Examples
--------
>>> import numpy as np
>>> pct = np.linspace(0, 100, 101)
>>> knee = {"r": 30 * np.sin(np.pi * pct / 100)[None] + np.random.default_rng(0).normal(0, 2, (5, 101))}
>>> fig = plot_cycles({"knee flexion": knee}, units="deg")
>>> ax = fig.axes[0]
>>> ax.get_ylabel(), ax.get_xlabel(), [l.get_label() for l in ax.get_lines()]
('knee flexion (deg)', 'Gait cycle (%)', ['right'])
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from gaitdyn.errors import FileFormatError, InputShapeError
from gaitdyn.io import atomic_write

#: Line colours per side (right red, left blue, as the models' legs).
SIDE_COLOURS = {"r": "#c8372d", "l": "#2d5fc8", "right": "#c8372d", "left": "#2d5fc8"}
SIDE_LABELS = {"r": "right", "l": "left"}
GRF_COMPONENTS = ("anterior-posterior (X)", "vertical (Y)", "medio-lateral (Z)")
_OTHER = ("#2a9d4b", "#8e44ad", "#e08e0b")


def _figure(n_panels: int, *, ncols: int | None = None, panel_size=(4.2, 3.0)):
    ncols = ncols or min(3, n_panels)
    nrows = math.ceil(n_panels / ncols)
    fig = Figure(figsize=(panel_size[0] * ncols, panel_size[1] * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(nrows, ncols, i + 1) for i in range(n_panels)]
    for ax in axes:
        ax.spines[["top", "right"]].set_visible(False)
        ax.grid(True, color="0.9", linewidth=0.8)
        ax.set_axisbelow(True)
    return fig, axes


def save_png(fig: Figure, path: str | os.PathLike, *, dpi: int = 150) -> None:
    """Write ``fig`` as a PNG file, atomically."""
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=dpi)


def read_normative(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a normative band: a CSV with columns ``percent, mean, sd`` (header row, ``#`` comments).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "knee.csv"
    >>> _ = f.write_text("# Winter 2009\\npercent,mean,sd\\n0,5,3\\n50,10,4\\n100,5,3\\n")
    >>> [a.tolist() for a in read_normative(f)]
    [[0.0, 50.0, 100.0], [5.0, 10.0, 5.0], [3.0, 4.0, 3.0]]
    """
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            rows = [r for r in csv.reader(line for line in fh if line.strip() and not line.lstrip().startswith("#"))]
    except OSError as exc:
        raise FileFormatError(f"cannot read normative CSV {path}: {exc}") from exc
    if not rows:
        raise FileFormatError(f"normative CSV {path} is empty")
    header = [h.strip().lower() for h in rows[0]]
    missing = {"percent", "mean", "sd"} - set(header)
    if missing:
        raise FileFormatError(f"normative CSV {path} lacks column(s) {', '.join(sorted(missing))}; "
                              "it needs percent, mean, sd")
    try:
        table = np.array([[float(r[header.index(c)]) for c in ("percent", "mean", "sd")] for r in rows[1:]])
    except (ValueError, IndexError) as exc:
        raise FileFormatError(f"normative CSV {path}: a row is not three numbers: {exc}") from exc
    if table.shape[0] < 2:
        raise FileFormatError(f"normative CSV {path} needs at least two rows of data")
    return table[:, 0], table[:, 1], table[:, 2]


def _normative(value):
    if isinstance(value, (str, os.PathLike)):
        return read_normative(value)
    percent, mean, sd = (np.asarray(v, float) for v in value)
    return percent, mean, sd


def _unit(units, name: str) -> str:
    if isinstance(units, Mapping):
        return units.get(name, "")
    return units or ""


def _colour(side: str, i: int) -> str:
    return SIDE_COLOURS.get(side, _OTHER[i % len(_OTHER)])


def plot_cycles(cycles: Mapping[str, Mapping[str, np.ndarray]], /, *, units="", path=None,
                normative: Mapping | None = None, title: str | None = None, ncols: int | None = None) -> Figure:
    """Variables over the gait cycle: per side the mean and a ±1 SD band; optional normative band.

    Parameters
    ----------
    cycles : dict of str to dict of str to array (n_cycles, n_points)
        See the module docstring.
    units : str or dict of str to str, keyword-only
        Unit of the variables (one for all, or per variable).
    path : path-like, optional
        Write the figure there as PNG.
    normative : dict of str to CSV path or (percent, mean, sd), optional
        Normative bands per variable.
    title : str, optional
        Figure title.
    ncols : int, optional
        Panels per row (default up to 3).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not cycles:
        raise InputShapeError("plot_cycles needs at least one variable")
    fig, axes = _figure(len(cycles), ncols=ncols)
    for ax, (name, sides) in zip(axes, cycles.items(), strict=True):
        unit = _unit(units, name)
        if normative and name in normative:
            pct, mean, sd = _normative(normative[name])
            ax.fill_between(pct, mean - sd, mean + sd, color="0.6", alpha=0.35, linewidth=0,
                            label="normative ± SD")
            ax.plot(pct, mean, color="0.45", linestyle="--", linewidth=1.2, label="normative")
        for i, (side, data) in enumerate(sides.items()):
            data = np.atleast_2d(np.asarray(data, float))
            if data.ndim != 2 or data.shape[1] < 2:
                raise InputShapeError(f"{name!r} {side!r}: cycles must be (n_cycles, n_points), got {data.shape}")
            pct = np.linspace(0.0, 100.0, data.shape[1])
            mean = np.nanmean(data, axis=0)
            colour = _colour(side, i)
            if data.shape[0] > 1:
                sd = np.nanstd(data, axis=0, ddof=1)
                ax.fill_between(pct, mean - sd, mean + sd, color=colour, alpha=0.2, linewidth=0)
            n = data.shape[0]
            ax.plot(pct, mean, color=colour, linewidth=1.8, label=SIDE_LABELS.get(side, side))
            ax.lines[-1].set_gid(f"{side}: mean of {n} cycle{'s' if n != 1 else ''}")
        ax.set_title(name)
        ax.set_xlabel("Gait cycle (%)")
        ax.set_ylabel(f"{name} ({unit})" if unit else name)
        ax.set_xlim(0, 100)
        ax.legend(frameon=False, fontsize="small")
    if title:
        fig.suptitle(title)
    if path is not None:
        save_png(fig, path)
    return fig


def plot_joint_angles(cycles, /, *, path=None, normative=None, title="Joint angles") -> Figure:
    """Joint angles over the gait cycle, in degrees (``cycles`` as for :func:`plot_cycles`, in deg).

    Examples
    --------
    >>> import numpy as np
    >>> fig = plot_joint_angles({"hip flexion": {"r": np.zeros(101), "l": np.ones(101)}})
    >>> fig.axes[0].get_ylabel()
    'hip flexion (deg)'
    """
    return plot_cycles(cycles, units="deg", path=path, normative=normative, title=title)


def plot_joint_moments(cycles, /, *, normalised: bool = True, path=None, normative=None,
                       title="Net internal joint moments") -> Figure:
    """Joint moments over the gait cycle, in N·m/kg (``normalised``) or N·m.

    Examples
    --------
    >>> import numpy as np
    >>> fig = plot_joint_moments({"knee extension": {"r": np.zeros((3, 101))}}, normalised=False)
    >>> fig.axes[0].get_ylabel()
    'knee extension (N·m)'
    """
    return plot_cycles(cycles, units="N·m/kg" if normalised else "N·m", path=path, normative=normative,
                       title=title)


def plot_grf(time, forces: Mapping[str, np.ndarray], /, *, body_weight: float | None = None, path=None,
             cycle: bool = False, title: str = "Ground reaction force") -> Figure:
    """Ground reaction force over time (or over the cycle): one panel per component, a line per foot.

    Parameters
    ----------
    time : array (N,)
        Time, s (or percent of the gait cycle with ``cycle=True``).
    forces : dict of str to array (N, 3)
        Per foot (frame name such as ``sole_r``, or a side), the force in N in the ISB axes
        (X anterior, Y vertical, Z medio-lateral, to the right); NaN where the foot is unloaded.
    body_weight : float, optional, keyword-only
        In N: forces are then drawn in body weights (unit ``BW``).
    path : path-like, optional
        Write the figure there as PNG.
    cycle : bool
        ``time`` is percent of the gait cycle.

    Returns
    -------
    matplotlib.figure.Figure
        Three axes (X, Y, Z), each with one line per foot labelled by its key.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 101)
    >>> f = np.c_[np.zeros(101), 700 * np.sin(np.pi * t), np.zeros(101)]
    >>> fig = plot_grf(t, {"sole_r": f}, body_weight=700.0)
    >>> len(fig.axes), fig.axes[1].get_ylabel()
    (3, 'vertical (Y) (BW)')
    """
    time = np.asarray(time, float)
    fig, axes = _figure(3, ncols=3)
    unit = "BW" if body_weight else "N"
    for i, (name, force) in enumerate(forces.items()):
        force = np.asarray(force, float)
        if force.shape != (len(time), 3):
            raise InputShapeError(f"force {name!r} must be ({len(time)}, 3), got {force.shape}")
        if body_weight:
            force = force / body_weight
        side = name.rsplit("_", 1)[-1] if "_" in name else name
        for ax, component in zip(axes, force.T, strict=True):
            ax.plot(time, component, color=_colour(side, i), linewidth=1.6, label=name)
    for ax, label in zip(axes, GRF_COMPONENTS, strict=True):
        ax.set_title(label)
        ax.set_xlabel("Gait cycle (%)" if cycle else "Time (s)")
        ax.set_ylabel(f"{label} ({unit})")
        if len(time):
            ax.set_xlim(time[0], time[-1])
        ax.legend(frameon=False, fontsize="small")
    if title:
        fig.suptitle(title)
    if path is not None:
        save_png(fig, path)
    return fig
