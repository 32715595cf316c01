"""Gait events (from force plates or marker kinematics), gait cycles and cycle normalisation."""

from __future__ import annotations

import numpy as np

from gaitdyn.conventions import CONTACT_N
from gaitdyn.errors import InputShapeError, MissingMarkerError, NoGaitCycleError
from gaitdyn.mocap import markersets
from gaitdyn.mocap.trial import Event

__all__ = ["plate_events", "zeni_events", "unmatched", "gait_cycles", "stride_outliers", "normalise_cycle",
           "cycles_mean_sd", "nan_mean_sd"]

#: A cycle whose duration is off the trial's median stride by more than this fraction is flagged.
STRIDE_TOLERANCE = 0.10
#: s: a loaded interval shorter than this is noise, not a contact (:func:`plate_events`' default).
MIN_CONTACT_S = 0.1


def _crossings(t, f, threshold):
    """Sub-frame times where ``f`` rises above / falls below ``threshold`` (linear)."""
    above = f > threshold
    d = np.diff(above.astype(np.int8))
    up, down = np.flatnonzero(d == 1), np.flatnonzero(d == -1)

    def interp(i):
        f0, f1 = f[i], f[i + 1]
        return t[i] + (threshold - f0) / (f1 - f0) * (t[i + 1] - t[i])

    return interp(up), interp(down)


def plate_events(trial, *, threshold=CONTACT_N, feet=None, min_contact=MIN_CONTACT_S):
    """Foot strikes and foot offs where a plate's vertical force crosses ``threshold`` (N).

    The crossings are timed on the plate's raw force at its own rate where the reader kept it
    (:attr:`ForcePlate.fine_vertical`), else on the point-rate force. Contacts already running at
    the first frame, or still running at the last, give only the event that is seen. The foot is
    the side whose ``feet`` marker (default a foot marker of the detected marker set,
    :func:`~gaitdyn.mocap.markersets.foot_labels`) is nearest the mean centre of pressure during
    the contact; 'General' when no foot marker is available.

    Parameters
    ----------
    trial : Trial
    threshold : float, optional
        Vertical force (N), default 20 N.
    feet : dict, optional
        ``{'Left': label, 'Right': label}`` of a marker on each foot.
    min_contact : float, optional
        Contacts shorter than this (s) are ignored (noise).

    Returns
    -------
    list of Event

    Examples
    --------
    >>> events = plate_events(trial)  # doctest: +SKIP
    >>> [e.label for e in events]  # doctest: +SKIP
    ['Foot Strike', 'Foot Off']
    """
    if feet is None:
        try:
            feet = markersets.foot_labels(markersets.detect_markerset(trial.markers), trial.markers)
        except MissingMarkerError:
            feet = {}
    t = trial.time
    events = []
    for p in trial.forceplates:
        tf, fz = (t, p.vertical_force) if p.fine_vertical is None else (p.fine_time, p.fine_vertical)
        fz = np.where(np.isfinite(fz), fz, 0.0)
        ups, downs = _crossings(tf, fz, threshold)
        if fz[0] > threshold:
            ups = np.concatenate([[-np.inf], ups])
        if fz[-1] > threshold:
            downs = np.concatenate([downs, [np.inf]])
        for a, b in zip(ups, downs, strict=False):
            if b - a < min_contact:
                continue
            sel = slice(np.searchsorted(t, a, side="left"), np.searchsorted(t, b, side="right"))  # t >= a, t <= b
            side = "General"
            cop = p.cop[sel]
            good = np.isfinite(cop).all(axis=1)
            if feet and good.any():
                centre = cop[good].mean(axis=0)
                dist = {}
                for s, lab in feet.items():
                    m = np.asarray(trial.markers[lab])[sel][good]
                    ok = np.isfinite(m).all(axis=1)
                    if ok.any():
                        dist[s] = np.linalg.norm(m[ok].mean(axis=0) - centre)
                if dist:
                    side = min(dist, key=dist.get)
            if np.isfinite(a):
                events.append(Event("Foot Strike", side, float(a)))
            if np.isfinite(b):
                events.append(Event("Foot Off", side, float(b)))
    return sorted(events, key=lambda e: e.time)


def zeni_events(time, heel, toe, pelvis, *, side="Right", min_interval=0.4, prominence=0.05):
    """Foot strikes and offs from marker kinematics (Zeni, Richards & Higginson 2008).

    Zeni J.A., Richards J.G., Higginson J.S. (2008), *Two simple methods for determining gait
    events during treadmill and overground walking using kinematic data*, Gait Posture 27(4),
    710–714: heel strike at the maxima of the heel's forward position relative to the pelvis
    (sacrum), toe off at the minima of the toe's forward position relative to it.

    Parameters
    ----------
    time : ndarray, shape (N,)
    heel, toe, pelvis : ndarray, shape (N, 3)
        Trajectories (m) in ISB axes (X is the walking direction).
    side : str
        Context written into the events.
    min_interval : float
        Minimum time (s) between two events of the same kind.
    prominence : float
        Minimum peak prominence (m).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 3, 0.01)
    >>> z = np.zeros_like(t)
    >>> heel = np.column_stack([0.3 * np.sin(2 * np.pi * t), z, z])
    >>> ev = zeni_events(t, heel, heel, np.zeros((len(t), 3)))
    >>> [(e.label, round(e.time, 2)) for e in ev][:2]
    [('Foot Strike', 0.25), ('Foot Off', 0.75)]
    """
    from scipy.signal import find_peaks

    time = np.asarray(time, float)
    rate = 1.0 / np.median(np.diff(time))
    dist = max(1, int(min_interval * rate))
    out = []
    for label, marker, sign in (("Foot Strike", heel, 1.0), ("Foot Off", toe, -1.0)):
        rel = sign * (np.asarray(marker)[:, 0] - np.asarray(pelvis)[:, 0])
        ok = np.isfinite(rel)
        rel = np.where(ok, rel, -np.inf)
        idx, _ = find_peaks(rel, distance=dist, prominence=prominence)
        idx = idx[(idx > 0) & (idx < len(rel) - 1)]
        idx = idx[ok[idx - 1] & ok[idx + 1]]
        # parabolic sub-frame refinement
        y0, y1, y2 = rel[idx - 1], rel[idx], rel[idx + 1]
        den = y0 - 2 * y1 + y2
        shift = np.where(den != 0, 0.5 * (y0 - y2) / np.where(den == 0, 1, den), 0.0)
        out += [Event(label, side, float(t)) for t in time[idx] + shift / rate]
    return sorted(out, key=lambda e: e.time)


def unmatched(events, reference, *, window: float) -> list[Event]:
    """The ``events`` with no ``reference`` event of the same label and context within ``window`` s.

    Each kind's reference times are sorted once and every event finds its nearest neighbour by
    binary search: O((E + R) log R) for E events and R reference events, not E x R.

    Examples
    --------
    >>> plate = [Event("Foot Strike", "Right", 1.00)]
    >>> zeni = [Event("Foot Strike", "Right", 1.05), Event("Foot Strike", "Right", 2.1),
    ...         Event("Foot Strike", "Left", 1.0)]
    >>> [(e.context, e.time) for e in unmatched(zeni, plate, window=0.15)]
    [('Right', 2.1), ('Left', 1.0)]
    """
    times: dict[tuple[str, str], np.ndarray] = {}
    for e in reference:
        times.setdefault((e.label, e.context), []).append(e.time)
    times = {k: np.sort(v) for k, v in times.items()}
    out = []
    for e in events:
        ref = times.get((e.label, e.context))
        if ref is not None:
            i = np.searchsorted(ref, e.time)
            near = ref[max(i - 1, 0):i + 1]
            if (np.abs(near - e.time) < window).any():
                continue
        out.append(e)
    return out


def gait_cycles(events, side):
    """(start, end) times of the gait cycles of one side: foot strike to next foot strike.

    Raises
    ------
    NoGaitCycleError
        When fewer than two foot strikes of that side exist.

    Examples
    --------
    >>> ev = [Event("Foot Strike", "Left", 0.1), Event("Foot Strike", "Left", 1.2)]
    >>> gait_cycles(ev, "Left")
    [(0.1, 1.2)]
    """
    strikes = sorted(e.time for e in events if e.label == "Foot Strike" and e.context == side)
    if len(strikes) < 2:
        raise NoGaitCycleError(
            f"{len(strikes)} '{side}' foot strike(s): a gait cycle needs two; detect events with "
            "plate_events or zeni_events, or check the side name"
        )
    return list(zip(strikes[:-1], strikes[1:], strict=True))


def stride_outliers(cycles, *, tolerance=STRIDE_TOLERANCE):
    """Which cycles last more than ``tolerance`` (a fraction) off the median stride of all of them.

    ``cycles`` are ``(start, end)`` pairs of any sides (the median is the trial's stride time).
    A missed or early event makes a cycle too short or too long; such cycles are left out of the
    means by the moments pipeline, with a line saying so.

    Examples
    --------
    >>> stride_outliers([(0.0, 1.1), (1.1, 2.2), (2.2, 3.2), (0.5, 1.52)])
    [False, False, False, False]
    >>> stride_outliers([(0.0, 1.1), (1.1, 2.2), (2.2, 3.2), (0.5, 1.4)])  # 0.90 s: 14 % under 1.05 s
    [False, False, False, True]
    """
    durations = np.array([b - a for a, b in cycles], float)
    if durations.size == 0:
        return []
    median = np.median(durations)
    return [bool(v) for v in np.abs(durations - median) > tolerance * median]


def normalise_cycle(time, x, /, start, end, *, n=101):
    """Resample a signal over one cycle to ``n`` points, 0–100 % (linear interpolation).

    The same values as :func:`numpy.interp` column by column, in one vectorised step over the
    samples that bracket the cycle only (the cost does not grow with the trial's length).

    Parameters
    ----------
    time : ndarray, shape (N,)
        Increasing sample times, s.
    x : ndarray, shape (N, ...)
        The signal (any trailing shape; NaN stays NaN where a neighbouring sample is NaN).
    start, end : float
        The cycle, s, inside ``time``.
    n : int, keyword-only
        Points from 0 to 100 % of the cycle.

    Returns
    -------
    ndarray, shape (n, ...)

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2, 201)
    >>> normalise_cycle(t, t**2, 0.0, 1.0, n=3)
    array([0.  , 0.25, 1.  ])
    """
    time = np.asarray(time, float)
    x = np.asarray(x, float)
    if x.shape[0] != time.shape[0]:
        raise InputShapeError(f"time has {time.shape[0]} samples but x has {x.shape[0]}")
    if start < time[0] or end > time[-1] or end <= start:
        raise NoGaitCycleError(f"cycle {start}–{end} s lies outside the data {time[0]}–{time[-1]}")
    tn = np.linspace(start, end, n)
    # j: the last sample at or before each point (np.interp's bracket); the last sample stands alone
    j = np.clip(np.searchsorted(time, tn, side="right") - 1, 0, len(time) - 1)
    last = j == len(time) - 1
    k = np.where(last, j, j + 1)
    flat = x.reshape(x.shape[0], -1)
    t0, t1, f0, f1 = time[j, None], time[k, None], flat[j], flat[k]
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = (f1 - f0) / (t1 - t0)
        out = slope * (tn[:, None] - t0) + f0
        retry = slope * (tn[:, None] - t1) + f1  # np.interp's second try where the first gave NaN
    out = np.where(np.isnan(out), retry, out)
    out = np.where(np.isnan(out) & (f0 == f1), f0, out)
    out = np.where(last[:, None] | (tn[:, None] == t0), f0, out)
    return out.reshape((n,) + x.shape[1:])


def cycles_mean_sd(time, x, /, cycles, *, n=101):
    """Mean and standard deviation over cycles of a normalised signal.

    Returns
    -------
    mean, sd : ndarray, shape (n, ...)
    stack : ndarray, shape (n_cycles, n, ...)

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 2, 201)
    >>> m, s, _ = cycles_mean_sd(t, np.sin(2 * np.pi * t), [(0, 1), (1, 2)])
    >>> float(abs(m[25] - 1)) < 1e-3, float(s.max()) < 1e-9
    (True, True)
    """
    stack = np.stack([normalise_cycle(time, x, a, b, n=n) for a, b in cycles])
    sd = stack.std(axis=0, ddof=1) if len(stack) > 1 else np.zeros_like(stack[0])
    return stack.mean(axis=0), sd, stack


def nan_mean_sd(data) -> tuple[np.ndarray, np.ndarray]:
    """Mean and SD (ddof 1) over the rows (cycles), ignoring NaN; NaN where too few values (no warning).

    Examples
    --------
    >>> m, s = nan_mean_sd(np.array([[1.0, 2.0, np.nan], [3.0, np.nan, np.nan]]))
    >>> m.tolist(), [round(float(v), 4) if np.isfinite(v) else None for v in s]
    ([2.0, 2.0, nan], [1.4142, None, None])
    """
    data = np.asarray(data, float)
    finite = np.isfinite(data)
    count = finite.sum(axis=0)
    filled = np.where(finite, data, 0.0)
    mean = np.where(count > 0, filled.sum(axis=0) / np.maximum(count, 1), np.nan)
    squares = np.where(finite, (data - mean) ** 2, 0.0).sum(axis=0)
    return mean, np.where(count > 1, np.sqrt(squares / np.maximum(count - 1, 1)), np.nan)
