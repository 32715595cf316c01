"""Marker gaps: find them, fill the short ones by cubic spline, refuse (or report) the long ones.

A *gap* is a run of missing frames (NaN in any coordinate). Interior gaps (valid frames on both
sides) up to ``max_gap`` are filled. Runs that touch the first or last frame are *edges*: they
cannot be interpolated and are always left NaN; by default an edge run longer than ``max_gap``
raises like an interior one (the marker is absent for that long), ``edges='leave'`` only reports
it. :func:`trim_to_valid` crops a trial to the frames where the markers it needs are all seen.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline

from gaitdyn.errors import GapTooLongError, InputShapeError
from gaitdyn.processing.runs import runs

__all__ = ["Gap", "find_gaps", "fill_gaps", "fill_trial_gaps", "trim_to_valid"]


class Gap(NamedTuple):
    """One run of missing frames.

    Attributes
    ----------
    marker : str
    first, last : int
        0-based indices of the first and last missing frames (inclusive).
    length : float
        Duration of the gap (s), ``(last - first + 1) / rate``.
    edge : bool
        True when the run touches the first or last frame (not fillable).
    """

    marker: str
    first: int
    last: int
    length: float
    edge: bool

    def __str__(self):
        kind = " (edge)" if self.edge else ""
        return f"{self.marker}: frames {self.first}-{self.last}, {self.length:.3f} s{kind}"


def find_gaps(x, /, rate, *, name="marker") -> list[Gap]:
    """List the runs of missing samples of one trajectory.

    Parameters
    ----------
    x : array_like, shape (N,) or (N, 3)
        Trajectory; a frame is missing when any coordinate is NaN.
    rate : float
        Sampling rate (Hz).
    name : str, optional
        Marker name written into each :class:`Gap`.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([0., np.nan, np.nan, 3., 4., np.nan])
    >>> [str(g) for g in find_gaps(x, 100.0, name="RHEE")]
    ['RHEE: frames 1-2, 0.020 s', 'RHEE: frames 5-5, 0.010 s (edge)']
    """
    x = np.asarray(x, float)
    missing = ~np.isfinite(x.reshape(x.shape[0], -1)).all(axis=1)
    n = len(missing)
    return [Gap(name, a, b, (b - a + 1) / rate, a == 0 or b == n - 1) for a, b in runs(missing)]


def fill_gaps(markers, /, rate, *, max_gap=0.1, on_long="raise", edges="raise", labels=None):
    """Fill marker gaps up to ``max_gap`` seconds by a cubic spline through the valid frames.

    Parameters
    ----------
    markers : dict of str to ndarray, shape (N, 3)
        Trajectories (NaN where missing). Not modified.
    rate : float
        Sampling rate (Hz).
    max_gap : float, optional
        Longest gap (s) to fill, default 0.1 s.
    on_long : {'raise', 'report'}, optional
        A longer gap raises :class:`GapTooLongError` naming every such marker, its frames and
        length (default); with ``'report'`` it is left NaN and returned in the report.
    edges : {'raise', 'leave'}, optional
        Whether an edge run longer than ``max_gap`` counts as too long (default) or is only
        reported. Edge runs are never filled.
    labels : iterable of str, optional
        Only these markers are filled and checked (default: all).

    Returns
    -------
    filled : dict of str to ndarray
    report : list of Gap
        The gaps left unfilled (too long, or at the edges).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(50) / 100
    >>> x = np.column_stack([np.sin(t), np.cos(t), t])
    >>> x[20:25] = np.nan
    >>> filled, left = fill_gaps({"RHEE": x}, 100.0)
    >>> bool(np.allclose(filled["RHEE"][20:25, 0], np.sin(t[20:25]), atol=1e-6)), left
    (True, [])
    """
    if edges not in ("raise", "leave"):
        raise InputShapeError(f"edges must be 'raise' or 'leave', got {edges!r}")
    if on_long not in ("raise", "report"):
        raise InputShapeError(f"on_long must be 'raise' or 'report', got {on_long!r}")
    out = dict(markers)
    report, too_long = [], []
    for name in list(markers) if labels is None else list(labels):
        x = np.asarray(markers[name], float)
        inner, left, refused = _sort_gaps(find_gaps(x, rate, name=name), max_gap, edges)
        report += left
        too_long += refused
        if inner:
            out[name] = _spline_fill(x, inner)
    if too_long and on_long == "raise":
        more = list(dict.fromkeys(g.marker for g in too_long[3:]))
        lines = "; ".join(str(g) for g in too_long[:3]) + (f"; and {len(too_long) - 3} more, of {', '.join(more)}"
                                                           if more else "")
        raise GapTooLongError(
            f"{len(too_long)} gap(s) longer than the {max_gap:g} s allowed: {lines}; "
            "allow longer gaps (--max-gap seconds) or re-track these markers"
        )
    return out, report


def _sort_gaps(gaps, max_gap, edges):
    """(inner gaps to fill, gaps left unfilled, gaps too long) of one marker (see :func:`fill_gaps`)."""
    long = [g.length > max_gap + 1e-12 for g in gaps]
    inner = [g for g, lg in zip(gaps, long, strict=True) if not g.edge and not lg]
    long_inner = [g for g, lg in zip(gaps, long, strict=True) if not g.edge and lg]
    long_edges = [g for g, lg in zip(gaps, long, strict=True) if g.edge and lg]
    edge = [g for g in gaps if g.edge]
    return inner, edge + long_inner, long_inner + (long_edges if edges == "raise" else [])


def _spline_fill(x, gaps):
    """``x`` with the frames of ``gaps`` replaced by a cubic spline through its valid frames."""
    idx = np.flatnonzero(np.isfinite(x).all(axis=1))
    fill = np.concatenate([np.arange(g.first, g.last + 1) for g in gaps])
    y = x.copy()
    y[fill] = CubicSpline(idx, x[idx], axis=0)(fill)
    return y


def fill_trial_gaps(trial, /, *, max_gap=0.1, on_long="raise", edges="raise", labels=None):
    """:func:`fill_gaps` on a :class:`~gaitdyn.mocap.trial.Trial`; returns (new trial, report).

    Examples
    --------
    >>> filled, report = fill_trial_gaps(trial, max_gap=0.2)  # doctest: +SKIP
    """
    markers, report = fill_gaps(
        trial.markers, trial.point_rate, max_gap=max_gap, on_long=on_long, edges=edges,
        labels=labels,
    )
    return dataclasses.replace(trial, markers=markers), report


def _frames(plate, a: int, b: int):
    """The plate's per-frame loads (and its unfiltered ones, where kept) over frames ``a:b``."""
    return dataclasses.replace(plate, force=plate.force[a:b], moment=plate.moment[a:b],
                               free_moment=plate.free_moment[a:b], cop=plate.cop[a:b],
                               unfiltered=None if plate.unfiltered is None else _frames(plate.unfiltered, a, b))


def trim_to_valid(trial, /, labels):
    """Crop a trial to the frames between the first and last where all ``labels`` are seen.

    Force plates, analogs (by whole point frames) and time are cropped alike; events outside
    the window are dropped.

    Examples
    --------
    >>> cropped = trim_to_valid(trial, ["RHEE", "RTOE"])  # doctest: +SKIP
    """
    ok = np.ones(trial.n_frames, bool)
    for lab in labels:
        ok &= np.isfinite(np.asarray(trial.markers[lab])).all(axis=1)
    if not ok.any():
        raise GapTooLongError(f"markers {list(labels)} are never all visible in the same frame")
    idx = np.flatnonzero(ok)
    a, b = idx[0], idx[-1] + 1
    t0, t1 = trial.time[a], trial.time[b - 1]
    half = 0.5 / trial.point_rate
    plates = []
    for p in trial.forceplates:
        fine = {}
        if p.fine_time is not None:  # the samples of the kept frames' periods
            keep = (p.fine_time >= t0 - half) & (p.fine_time < t1 + half)
            fine = dict(fine_time=p.fine_time[keep], fine_vertical=p.fine_vertical[keep])
        plates.append(dataclasses.replace(_frames(p, a, b), **fine))
    ratio = (trial.analog_rate or trial.point_rate) / trial.point_rate
    ra, rb = int(round(a * ratio)), int(round(b * ratio))
    return dataclasses.replace(
        trial,
        markers={k: v[a:b] for k, v in trial.markers.items()},
        time=trial.time[a:b],
        analogs={k: v[ra:rb] for k, v in trial.analogs.items()},
        forceplates=plates,
        events=[e for e in trial.events if t0 <= e.time <= t1],
        model_outputs={k: v[a:b] for k, v in trial.model_outputs.items()},
    )
