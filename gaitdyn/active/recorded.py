"""A recorded gait cycle as smooth kinematics and loads, at any time, for the forward simulations.

:func:`recorded_cycle` takes a trial through :func:`gaitdyn.moments.pipeline.compute_moments`
(filtering, subject scaling, body7 configurations, plate loads, events, cycles), then fits a
quintic interpolating spline through body7's root position and absolute segment angles over the
frames of one gait cycle (plus a margin). Velocities and accelerations are the spline's own
derivatives, so the kinematics at any time are mutually consistent: inverse dynamics evaluated at
an integrator's own sample times then drives a forward simulation exactly along the record (the
simulations' open-loop drift is integration error and instability only). The ground loads are
interpolated linearly between frames (force and free moment zero where unloaded; the centre of
pressure, the pipeline's one moved to the model's ankle, held at its nearest loaded value there).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import make_interp_spline

from gaitdyn.conventions import Side
from gaitdyn.dynamics import ContactLoad, q_to_segments, segment_names
from gaitdyn.errors import NoGaitCycleError


def _hold_nan(x):
    """Replace NaN rows by the nearest finite row (in time)."""
    x = np.array(x, float)
    good = np.isfinite(x).all(axis=1)
    if not good.any():
        return np.zeros_like(x)
    idx = np.flatnonzero(good)
    near = idx[np.clip(np.searchsorted(idx, np.arange(len(x))), 0, len(idx) - 1)]
    prev = idx[np.clip(np.searchsorted(idx, np.arange(len(x))) - 1, 0, len(idx) - 1)]
    pick = np.where(np.abs(prev - np.arange(len(x))) < np.abs(near - np.arange(len(x))), prev, near)
    return np.where(good[:, None], x, x[pick])


@dataclass
class RecordedCycle:
    """One gait cycle of a trial, as functions of time (see the module docstring).

    Attributes
    ----------
    moments : MomentsResult
        The pipeline's full output for the trial.
    side : str
        ``"Right"`` or ``"Left"``: the cycle runs from this side's foot strike to its next.
    t_start, t_end : float
        s, on the trial's clock.
    model : pinocchio.Model
        body7.
    names : tuple of str
        body7 segment names (columns of :meth:`angles`).
    strikes : list of (float, str)
        Foot strikes (time s, side key ``"r"``/``"l"``) from ``t_start`` to ``t_end``.
    """

    moments: object
    side: str
    t_start: float
    t_end: float
    model: object
    names: tuple
    strikes: list
    _spline: object
    _frames: np.ndarray
    _loads: dict

    def kinematics(self, t, nu: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """Root position (N, 2; m) and body7 absolute angles (N, 7; rad), or their ``nu``-th derivative."""
        y = self._spline(np.asarray(t, float), nu)
        return y[:, :2], y[:, 2:]

    def angles(self, t, nu: int = 0) -> np.ndarray:
        """body7 absolute segment angles (rad) or their derivatives at times ``t`` (s)."""
        return self.kinematics(t, nu)[1]

    def segment_angles(self, t, names, nu: int = 0) -> np.ndarray:
        """Angles (rad) of the named segments (e.g. body5's), columns in ``names`` order."""
        a = self.angles(t, nu)
        return a[:, [self.names.index(n) for n in names]]

    def contacts(self, t) -> list[ContactLoad]:
        """The feet's ground loads at times ``t`` (s), as :class:`~gaitdyn.dynamics.ContactLoad`."""
        t = np.asarray(t, float)
        out = []
        for k, (force, cop, moment) in self._loads.items():
            def lin(x):
                return np.column_stack([np.interp(t, self._frames, x[:, j]) for j in range(x.shape[1])])
            out.append(ContactLoad(f"foot_{k}", force=lin(force), cop=lin(cop), moment=lin(moment)))
        return out

    def stance(self, t) -> np.ndarray:
        """Side key (``"r"``/``"l"``) of the stance foot at each time: the side of the latest strike."""
        t = np.atleast_1d(np.asarray(t, float))
        times = np.array([s[0] for s in self.strikes])
        sides = np.array([s[1] for s in self.strikes])
        i = np.clip(np.searchsorted(times, t + 1e-9, side="right") - 1, 0, len(times) - 1)
        return sides[i]


def recorded_cycle(source, *, side: str | None = None, cycle: int | None = None, margin: float = 0.1,
                   **pipeline) -> RecordedCycle:
    """A gait cycle of a trial, smooth in time, with the pipeline's loads.

    Parameters
    ----------
    source : MomentsResult, Trial or path
        A :func:`~gaitdyn.moments.pipeline.compute_moments` result, or what it takes.
    side : {"Right", "Left"}, optional
        Default: the first side with a cycle whose stance lies on a plate.
    cycle : int, optional
        Index into that side's cycles; default the first with kinetics (stance on a plate).
    margin : float
        s of frames kept on each side of the cycle for the spline fit.
    **pipeline
        Keyword arguments of ``compute_moments`` (height, mass, cutoff, ...).

    Returns
    -------
    RecordedCycle

    Raises
    ------
    NoGaitCycleError
        When no such cycle exists.

    Examples
    --------
    >>> gait = recorded_cycle("walk.c3d")  # doctest: +SKIP
    >>> gait.side, round(gait.t_end - gait.t_start, 2)  # doctest: +SKIP
    ('Left', 1.03)
    """
    from gaitdyn.moments.pipeline import MomentsResult, compute_moments, foot_contact

    res = source if isinstance(source, MomentsResult) else compute_moments(source, **pipeline)
    if "body7" not in res.models:
        raise NoGaitCycleError("the moments result has no body7 model: run compute_moments(model='body7')")
    sides = [Side.parse(side)] if side is not None else list(res.sides)
    chosen = None
    for s in sides:
        rows = res.cycles_of(s) if cycle is not None else res.cycles_of(s, on_plate=True)
        pick = cycle or 0
        if pick < len(rows):
            chosen = rows[pick]
            break
    if chosen is None:
        raise NoGaitCycleError(f"no gait cycle{'' if cycle is None else f' #{cycle}'} with kinetics on side(s) "
                               f"{', '.join(sides)}: choose side= and cycle= from the result's cycles")
    s, t0, t1 = chosen.side, chosen.start, chosen.end
    _, model = res.models["body7"]
    state = res.states["body7"]
    t = res.time
    sel = np.flatnonzero((t >= t0 - margin) & (t <= t1 + margin))
    root, ang = q_to_segments(model, state.q[sel])
    spline = make_interp_spline(t[sel], np.column_stack([root, ang]), k=5)
    loads = {}
    for foot in Side:
        if foot not in res.loads:
            continue
        k = foot.code
        c = foot_contact(model, state.q, res.landmarks[foot], res.loads[foot], k)
        force = np.where(np.isfinite(c.force), c.force, 0.0)[sel]
        cop = _hold_nan(c.cop)[sel]
        moment = np.nan_to_num(np.asarray(c.moment, float))[sel]
        loads[k] = (force, cop, moment)
    strikes = sorted((float(e.time), Side.parse(e.context).code) for e in res.events
                     if e.label == "Foot Strike" and e.context in tuple(Side) and t0 - 1e-6 <= e.time < t1 - 1e-6)
    if not strikes or abs(strikes[0][0] - t0) > 1e-6:
        strikes.insert(0, (float(t0), s.code))
    return RecordedCycle(res, s, float(t0), float(t1), model, segment_names(model), strikes, spline, t[sel], loads)
