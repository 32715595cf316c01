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
normative : dict[str, str | path | tuple] or "reference"
    Per variable, a CSV with columns ``percent, mean, sd`` (``#`` comment lines allowed: put the
    citation there), or a ``(percent, mean, sd)`` tuple of arrays. Drawn as a grey band. The angle
    and moment plots default to ``"reference"``: the curves :func:`gaitdyn.viz.normative.reference`
    finds (see that module for what they are and where they come from), with their source written
    under the figure, or a line saying that none was found.
toe_off : dict[str, float or array]
    Per side, toe-off as percent of the cycle (one value, or one per cycle: their mean is drawn),
    a dotted vertical line in the side's colour.

Each panel has one solid line per side (the mean, label ``"right"``/``"left"``), a band of ±1 SD
around it, and a dashed ``"normative"`` line when a normative band is given. Panels are titled by
variable; the y label carries the unit in parentheses, the x label is ``Gait cycle (%)``.

The ground reaction force is drawn over the stance phase (0-100 % of each foot's contact, mean
and SD over the complete stances) unless asked for over time, and without a medio-lateral panel
when every foot's medio-lateral force is zero (planar data).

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

import matplotlib as mpl
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties

from gaitdyn.conventions import side_of
from gaitdyn.errors import FileFormatError, InputShapeError
from gaitdyn.io import atomic_write
from gaitdyn.mocap.events import nan_mean_sd
from gaitdyn.processing.runs import runs

#: Line colours per side (right red, left blue, as the models' legs).
SIDE_COLOURS = {"r": "#c8372d", "l": "#2d5fc8", "right": "#c8372d", "left": "#2d5fc8"}
SIDE_LABELS = {"r": "right", "l": "left"}
GRF_COMPONENTS = ("anterior-posterior (X)", "vertical (Y)", "medio-lateral (Z)")
_OTHER = ("#2a9d4b", "#8e44ad", "#e08e0b")


#: Inches around and between the panels (:func:`_place`), which the x tick labels, x labels and titles
#: fit in; left of each panel its y tick labels and y label get what they measure (:func:`_y_labels_width`),
#: and ``gap`` more between panels (the neighbour's last x tick label).
_MARGIN = {"bottom": 0.55, "top": 0.3, "title": 0.3, "note": 0.17, "gap": 0.2, "hspace": 0.8,
           "right": 0.3, "legend_pad": 0.12, "edge": 0.08}


def _figure(n_panels: int, *, ncols: int | None = None, panel_size=(4.2, 3.0)):
    """A figure of ``n_panels`` axes, ``ncols`` per row, each ``panel_size`` inches with its labels.

    The panels are placed in inch margins (:func:`_place`: fixed for the titles and x labels, measured
    from their own texts for the y labels and the legend) rather than by matplotlib's constrained
    layout, whose extra layout pass over every artist cost 40 % of each PNG's drawing time.
    """
    ncols = ncols or min(3, n_panels)
    nrows = math.ceil(n_panels / ncols)
    fig = Figure(figsize=(panel_size[0] * ncols, panel_size[1] * nrows))
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(nrows, ncols, i + 1) for i in range(n_panels)]
    for ax in axes:
        ax.spines[["top", "right"]].set_visible(False)
        ax.grid(True, color="0.9", linewidth=0.8)
        ax.set_axisbelow(True)
    return fig, axes


def _finish(fig: Figure, axes, title: str | None, path, note: str | None = None) -> Figure:
    """One legend for all panels (right of them), the title, a note under them, and the PNG when a path is given."""
    handles = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, handle)
    legend = fig.legend(handles.values(), handles.keys(), loc="upper left", frameon=False,
                        fontsize="small") if handles else None
    _place(fig, legend, fig.suptitle(title) if title else None,
           fig.supxlabel(note, fontsize="x-small", color="0.35") if note else None)
    if path is not None:
        save_png(fig, path)
    return fig


def _y_labels_width(ax, renderer) -> float:
    """Inches the y tick labels and the y label of ``ax`` take left of it, measured from their texts
    alone (the ticks the axis will draw, formatted as it will; no draw of the panel)."""
    lo, hi = sorted(ax.get_ylim())
    ticks = [t for t in ax.yaxis.get_major_locator()() if lo <= t <= hi]
    size = FontProperties(size=mpl.rcParams["ytick.labelsize"])
    widths = [renderer.get_text_width_height_descent(t, size, ismath=False)[0]
              for t in ax.yaxis.get_major_formatter().format_ticks(ticks)]
    pads = mpl.rcParams["ytick.major.size"] + mpl.rcParams["ytick.major.pad"] + mpl.rcParams["axes.labelpad"]
    label = ax.yaxis.label
    label_h = renderer.points_to_pixels(label.get_fontsize()) * 1.25 if label.get_text() else 0.0
    return (max(widths, default=0.0) + renderer.points_to_pixels(pads) + label_h) / ax.figure.dpi


def _place(fig: Figure, legend, title, note) -> None:
    """The panels within the :data:`_MARGIN` inches of the figure, the legend right of them and top-aligned,
    the ``title`` above and the ``note`` below them (matplotlib Text, or None)."""
    width, height = fig.get_size_inches()
    renderer = fig.canvas.get_renderer()
    right = _MARGIN["right"]  # the last tick label's half
    if legend is not None:  # its width, from its few texts alone (no draw of the panels)
        right = legend.get_window_extent(renderer).width / fig.dpi + 2 * _MARGIN["legend_pad"]
    top = _MARGIN["top"] + (_MARGIN["title"] if title is not None else 0.0)
    bottom = _MARGIN["bottom"] + (_MARGIN["note"] if note is not None else 0.0)
    nrows, ncols = fig.axes[0].get_subplotspec().get_gridspec().get_geometry()
    needs = [(ax.get_subplotspec().colspan.start, _y_labels_width(ax, renderer)) for ax in fig.axes]
    left = _MARGIN["edge"] + max(w for col, w in needs if col == 0)
    wspace = _MARGIN["gap"] + max((w for col, w in needs if col > 0), default=0.0)
    panel_w = (width - left - right - (ncols - 1) * wspace) / ncols
    panel_h = (height - top - bottom - (nrows - 1) * _MARGIN["hspace"]) / nrows
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height,
                        top=1 - top / height, wspace=wspace / panel_w, hspace=_MARGIN["hspace"] / panel_h)
    if legend is not None:
        legend.set_bbox_to_anchor((1 - (right - _MARGIN["legend_pad"]) / width, 1 - top / height),
                                  transform=fig.transFigure)
    if title is not None:
        title.set_y(1 - 0.05 / height)
    if note is not None:
        note.set_y(0.04 / height)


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
    return SIDE_COLOURS.get(str(side).lower(), _OTHER[i % len(_OTHER)])


def toe_off_percent(events, cycles: Mapping[str, list]) -> dict[str, list[float]]:
    """Toe-off of each cycle as percent of that cycle, per side: the ``toe_off`` the cycle plots take.

    Parameters
    ----------
    events : iterable
        Gait events with ``label`` (``"Foot Off"`` counts), ``context`` (the side) and ``time`` (s).
    cycles : dict of str to list of (start, end, ...)
        Per side, the cycles' start and end times, s (the side names as the events' contexts).

    Examples
    --------
    >>> from types import SimpleNamespace as E
    >>> toe_off_percent([E(label="Foot Off", context="Right", time=1.6)], {"Right": [(1.0, 2.0, True)]})
    {'Right': [60.0]}
    """
    out: dict[str, list[float]] = {}
    for side, spans in cycles.items():
        offs = [e.time for e in events if e.label == "Foot Off" and e.context == side]
        for start, end, *_ in spans:
            inside = [t for t in offs if start < t < end]
            if inside:
                out.setdefault(side, []).append(round(100.0 * (inside[0] - start) / (end - start), 9))
    return out


def plot_cycles(cycles: Mapping[str, Mapping[str, np.ndarray]], /, *, units="", path=None,
                normative: Mapping | str | None = None, title: str | None = None, ncols: int | None = None,
                toe_off: Mapping | None = None, note: str | None = None) -> Figure:
    """Variables over the gait cycle: per side the mean and a ±1 SD band; optional normative band.

    Parameters
    ----------
    cycles : dict of str to dict of str to array (n_cycles, n_points)
        See the module docstring.
    units : str or dict of str to str, keyword-only
        Unit of the variables (one for all, or per variable).
    path : path-like, optional
        Write the figure there as PNG.
    normative : dict of str to CSV path or (percent, mean, sd), or "reference", optional
        Normative bands per variable (an SD of zero draws the mean line alone); ``"reference"``:
        :func:`gaitdyn.viz.normative.reference` for these variables, its source in the note.
    title : str, optional
        Figure title.
    ncols : int, optional
        Panels per row (default up to 3).
    toe_off : dict of str to float or array, optional
        Per side, toe-off in percent of the cycle (per cycle, or already a mean).
    note : str, optional
        A line under the panels (a source, a caveat).

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not cycles:
        raise InputShapeError("plot_cycles needs at least one variable")
    if isinstance(normative, str):
        from gaitdyn.viz.normative import reference

        normative, source = reference(cycles, kind=normative)
        note = "; ".join(n for n in (note, source) if n)
    fig, axes = _figure(len(cycles), ncols=ncols)
    for ax, (name, sides) in zip(axes, cycles.items(), strict=True):
        unit = _unit(units, name)
        if normative and name in normative:
            pct, mean, sd = _normative(normative[name])
            if np.any(sd > 0):
                ax.fill_between(pct, mean - sd, mean + sd, color="0.6", alpha=0.35, linewidth=0,
                                label="normative ± SD")
            ax.plot(pct, mean, color="0.45", linestyle="--", linewidth=1.2,
                    label="normative" if np.any(sd > 0) else "reference (1 subject)")
        for i, (side, data) in enumerate(sides.items()):
            data = np.atleast_2d(np.asarray(data, float))
            if data.ndim != 2 or data.shape[1] < 2:
                raise InputShapeError(f"{name!r} {side!r}: cycles must be (n_cycles, n_points), got {data.shape}")
            pct = np.linspace(0.0, 100.0, data.shape[1])
            mean, sd = nan_mean_sd(data)
            colour = _colour(side, i)
            if data.shape[0] > 1:
                ax.fill_between(pct, mean - sd, mean + sd, color=colour, alpha=0.2, linewidth=0)
            n = data.shape[0]
            ax.plot(pct, mean, color=colour, linewidth=1.8, label=SIDE_LABELS.get(side, str(side).lower()))
            ax.lines[-1].set_gid(f"{side}: mean of {n} cycle{'s' if n != 1 else ''}")
        for i, (side, percent) in enumerate((toe_off or {}).items()):
            if side in sides and np.isfinite(np.nanmean(percent)):
                ax.axvline(float(np.nanmean(percent)), color=_colour(side, i), linestyle=":", linewidth=1.2,
                           label=f"toe-off ({SIDE_LABELS.get(side, str(side).lower())})")
        ax.set_title(name)
        ax.set_xlabel("Gait cycle (%)")
        ax.set_ylabel(f"{name} ({unit})" if unit else name)
        ax.set_xlim(0, 100)
    return _finish(fig, axes, title, path, note)


def plot_joint_angles(cycles, /, *, path=None, normative="reference", title="Joint angles", toe_off=None) -> Figure:
    """Joint angles over the gait cycle, in degrees (``cycles`` as for :func:`plot_cycles`, in deg).

    By default the reference curves of :mod:`gaitdyn.viz.normative` are drawn behind (``normative=None``:
    none); ``toe_off`` as for :func:`plot_cycles`.

    Examples
    --------
    >>> import numpy as np
    >>> fig = plot_joint_angles({"hip flexion": {"r": np.zeros(101), "l": np.ones(101)}})
    >>> fig.axes[0].get_ylabel()
    'hip flexion (deg)'
    """
    return plot_cycles(cycles, units="deg", path=path, normative=normative, title=title, toe_off=toe_off)


def plot_joint_moments(cycles, /, *, normalised: bool = True, path=None, normative="reference",
                       title="Net internal joint moments", toe_off=None) -> Figure:
    """Joint moments over the gait cycle, in N·m/kg (``normalised``) or N·m.

    ``normative`` and ``toe_off`` as for :func:`plot_joint_angles`.

    Examples
    --------
    >>> import numpy as np
    >>> fig = plot_joint_moments({"knee extension": {"r": np.zeros((3, 101))}}, normalised=False)
    >>> fig.axes[0].get_ylabel()
    'knee extension (N·m)'
    """
    return plot_cycles(cycles, units="N·m/kg" if normalised else "N·m", path=path,
                       normative=normative if normalised or normative != "reference" else None, title=title,
                       toe_off=toe_off)


def stance_phases(force: np.ndarray) -> list[tuple[int, int]]:
    """Complete stance phases of one foot: ``(first, last)`` sample of each run of contact.

    Contact is a finite, non-zero vertical force (NaN or 0 where the foot is unloaded). A run that
    touches the first or the last sample may have begun before the recording or go on after it:
    it is left out.

    Examples
    --------
    >>> import numpy as np
    >>> fy = np.array([5.0, 0, 0, 3, 4, 2, np.nan, 1, 1, np.nan, 2])
    >>> stance_phases(np.c_[0 * fy, fy, 0 * fy])
    [(3, 5), (7, 8)]
    """
    fy = np.asarray(force, float)[:, 1]
    on = np.isfinite(fy) & (fy != 0)
    return [(a, b) for a, b in runs(on) if a > 0 and b < len(fy) - 1 and b > a]


def plot_grf(time, forces: Mapping[str, np.ndarray], /, *, body_weight: float | None = None, path=None,
             cycle: bool = False, title: str = "Ground reaction force", over: str = "stance",
             medio_lateral: bool | None = None) -> Figure:
    """Ground reaction force over the stance phase (or time, or the cycle): a panel per component, a line per foot.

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
        ``time`` is percent of the gait cycle: drawn as given.
    over : {"stance", "time"}
        ``"stance"`` (default): each foot's complete stance phases (:func:`stance_phases`), each
        resampled to 0-100 % of stance, their mean (and ±1 SD band over several); falls back to
        time when no foot has a complete stance. ``"time"``: the whole trial over time.
    medio_lateral : bool, optional
        Draw the medio-lateral (Z) panel; default: when some foot's Z force is non-zero.

    Returns
    -------
    matplotlib.figure.Figure
        Two or three axes (X, Y and maybe Z), each with one line per foot labelled by its key.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 101)
    >>> f = np.c_[np.zeros(101), 700 * np.sin(np.pi * t), np.zeros(101)]
    >>> fig = plot_grf(t, {"sole_r": f}, body_weight=700.0, over="time")
    >>> len(fig.axes), fig.axes[1].get_ylabel(), fig.axes[1].get_xlabel()
    (2, 'vertical (Y) (BW)', 'Time (s)')
    """
    if over not in ("stance", "time"):
        raise InputShapeError(f"over must be 'stance' or 'time', got {over!r}")
    time = np.asarray(time, float)
    arrays = {}
    for name, force in forces.items():
        force = np.asarray(force, float)
        if force.shape != (len(time), 3):
            raise InputShapeError(f"force {name!r} must be ({len(time)}, 3), got {force.shape}")
        arrays[name] = force / body_weight if body_weight else force
    if medio_lateral is None:
        medio_lateral = any(np.nanmax(np.abs(f[:, 2]), initial=0.0) > 0 for f in arrays.values())
    stances = {name: stance_phases(f) for name, f in arrays.items()}
    by_stance = over == "stance" and not cycle and any(stances.values())
    components = GRF_COMPONENTS if medio_lateral else GRF_COMPONENTS[:2]
    fig, axes = _figure(len(components), ncols=len(components))
    unit = "BW" if body_weight else "N"
    pct = np.linspace(0.0, 100.0, 101)
    for i, (name, force) in enumerate(arrays.items()):
        sided = side_of(name)
        colour = _colour(sided.code if sided else name, i)
        if not by_stance:
            for ax, k in zip(axes, range(len(components)), strict=True):
                ax.plot(time, force[:, k], color=colour, linewidth=1.6, label=name)
            continue
        if not stances[name]:  # said in the legend, not left out silently
            for ax in axes:
                ax.plot([], [], color=colour, linewidth=1.6, label=f"{name} (no complete stance)")
            continue
        stack = np.array([[np.interp(np.linspace(time[a], time[b], 101), time[a:b + 1], force[a:b + 1, k])
                           for k in range(len(components))] for a, b in stances[name]])  # (n, comp, 101)
        n = len(stack)
        for ax, k in zip(axes, range(len(components)), strict=True):
            if n > 1:
                mean, sd = stack[:, k].mean(axis=0), stack[:, k].std(axis=0, ddof=1)
                ax.fill_between(pct, mean - sd, mean + sd, color=colour, alpha=0.2, linewidth=0)
            ax.plot(pct, stack[:, k].mean(axis=0), color=colour, linewidth=1.6, label=name)
            ax.lines[-1].set_gid(f"{name}: mean of {n} stance{'s' if n != 1 else ''}")
    for ax, label in zip(axes, components, strict=True):
        ax.set_title(label)
        ax.set_xlabel("Stance (%)" if by_stance else "Gait cycle (%)" if cycle else "Time (s)")
        ax.set_ylabel(f"{label} ({unit})")
        if by_stance:
            ax.set_xlim(0, 100)
        elif len(time):
            ax.set_xlim(time[0], time[-1])
    note = "complete stance phases only (a contact cut by the start or end of the recording is left out)" \
        if by_stance else None
    return _finish(fig, axes, title, path, note)
