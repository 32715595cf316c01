"""Which foot stands on which force plate, and the loads each foot receives.

Each loaded interval of a plate (vertical force above the plate's threshold) is given to the foot
whose heel-toe midpoint lies nearest the centre of pressure, on average over the interval, in
the horizontal plane, unless the plate names its foot (``ForcePlate.side``: an OpenSim force file
with its ExternalLoads or side-named columns). A contact is *clean* when that foot is the only one on the plate and the
interval starts and ends inside the trial; the other foot stands on the plate when its heel-toe
midpoint is over the plate while it moves slower than 0.5 m/s horizontally (a swing foot passing
over the plate does not count). Only clean contacts feed kinetics over a gait cycle.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitdyn.errors import NoGaitCycleError
from gaitdyn.processing.runs import runs


@dataclass
class FootLoads:
    """Ground reaction on one foot, summed over plates, in ISB axes.

    A foot on two plates at once gets the sum of their forces at the vertical-force-weighted mean
    of their centres of pressure (exact for parallel forces; the free moments add).

    Attributes
    ----------
    force : ndarray, shape (N, 3)
        N, acting on the foot; zero where unloaded.
    cop : ndarray, shape (N, 3)
        m; NaN where unloaded.
    free_moment : ndarray, shape (N, 3)
        N m, about the centre of pressure; zero where unloaded.
    contacts : list of (int, int, int, bool)
        ``(plate index, first frame, last frame, clean)`` of each plate contact.
    shared : list of (int, int, int)
        ``(plate index, first frame, last frame)`` of the contacts where the other foot stands on
        the plate too (not clean whether or not the trial cuts them).
    unfiltered : FootLoads or None
        Where the plates were filtered and kept their unfiltered loads
        (:attr:`~gaitdyn.mocap.trial.ForcePlate.unfiltered`): the foot's unfiltered load over the
        same contacts (each plate's unfiltered samples within each of its contacts), else None.
    """

    force: np.ndarray
    cop: np.ndarray
    free_moment: np.ndarray
    contacts: list = field(default_factory=list)
    shared: list = field(default_factory=list)
    unfiltered: FootLoads | None = None

    @property
    def loaded(self) -> np.ndarray:
        """Frames where the foot carries a plate's load."""
        return np.isfinite(self.cop).all(axis=1)


def _inside(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Points (N, 3) over the plate's horizontal (X, Z) bounding box."""
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    return ((points[:, [0, 2]] >= lo[[0, 2]]) & (points[:, [0, 2]] <= hi[[0, 2]])).all(axis=1)


def _foot_on(plate, sl: slice, mids: dict, grounded: dict, sides) -> tuple[str, bool]:
    """The foot a plate's run of load ``sl`` belongs to, and whether another grounded foot was on it.

    The foot is the one the force file names (``plate.side``), else the foot whose heel-toe midpoint
    stays nearest the centre of pressure.
    """
    dist = {s: np.nanmean(np.linalg.norm((mids[s][sl] - plate.cop[sl])[:, [0, 2]], axis=1)) for s in sides}
    side = min(dist, key=lambda s: dist[s] if np.isfinite(dist[s]) else np.inf)
    if plate.side is not None and plate.side in sides:
        side = next(s for s in sides if s == plate.side)  # the force file says which foot
    crowded = any((_inside(mids[s][sl], plate.corners) & grounded[s][sl]).any() for s in sides if s != side)
    return side, crowded


def assign_plates(plates, lm: dict, rate: float, *, sides=("Right", "Left")) -> dict[str, FootLoads]:
    """Split the plates' loads between the feet.

    Parameters
    ----------
    plates : list of ForcePlate
        In ISB axes (Y up), at the marker rate.
    lm : dict
        Landmarks (ISB) as from :func:`gaitdyn.mocap.markersets.landmarks`, with ``heel`` and
        ``toe`` per side.
    rate : float
        Marker rate, Hz.

    Returns
    -------
    dict of side to FootLoads

    Raises
    ------
    NoGaitCycleError
        When no plate is ever loaded.

    Examples
    --------
    >>> import numpy as np
    >>> from gaitdyn.mocap.trial import ForcePlate
    >>> n = 5
    >>> f = np.tile([0.0, 700.0, 0.0], (n, 1)); cop = np.tile([0.1, 0.0, 0.1], (n, 1))
    >>> corners = np.array([[0, 0, 0], [0.5, 0, 0], [0.5, 0, 0.4], [0, 0, 0.4]], float)
    >>> plate = ForcePlate(f, np.cross(cop, f), np.zeros((n, 3)), cop, corners, np.zeros(3), 2)
    >>> foot = lambda x, z: np.tile([x, 0.05, z], (n, 1))
    >>> lm = {"Right": {"heel": foot(0.0, 0.1), "toe": foot(0.2, 0.1)},
    ...       "Left": {"heel": foot(-0.8, -0.1), "toe": foot(-0.6, -0.1)}}
    >>> loads = assign_plates([plate], lm, 100.0)
    >>> loads["Right"].force[0].tolist(), loads["Left"].contacts
    ([0.0, 700.0, 0.0], [])
    """
    n = len(next(iter(lm[sides[0]].values())))
    sums = {s: _Sums(n) for s in sides}
    raw = {s: _Sums(n) for s in sides} if any(p.unfiltered is not None for p in plates) else {}
    contacts, shared = {s: [] for s in sides}, {s: [] for s in sides}
    mids = {s: 0.5 * (lm[s]["heel"] + lm[s]["toe"]) for s in sides}
    grounded = {s: np.linalg.norm(np.gradient(mids[s][:, [0, 2]], axis=0), axis=1) * rate < 0.5 for s in sides}
    any_load = False
    for k, plate in enumerate(plates):
        loaded = _loaded(plate)
        unfiltered = None if not raw or plate.unfiltered is None else (plate.unfiltered, _loaded(plate.unfiltered))
        for a, b in runs(loaded):
            any_load = True
            sl = slice(a, b + 1)
            side, crowded = _foot_on(plate, sl, mids, grounded, sides)
            sums[side].add(plate, sl, loaded[sl])
            if unfiltered is not None:
                raw[side].add(unfiltered[0], sl, unfiltered[1][sl])
            contacts[side].append((k, int(a), int(b), bool((not crowded) and a > 0 and b < n - 1)))
            if crowded:
                shared[side].append((k, int(a), int(b)))
    if not any_load:
        raise NoGaitCycleError("no force plate is ever loaded above its threshold: no plate contact in this trial")
    return {s: sums[s].loads(contacts[s], shared[s], raw[s].loads() if raw else None) for s in sides}


def _loaded(plate) -> np.ndarray:
    """Frames where the plate is loaded and its centre of pressure known."""
    return plate.loaded & np.isfinite(plate.cop).all(axis=1)


class _Sums:
    """A foot's loads summed over plates: forces, free moments, and the CoP's vertical-force weights."""

    def __init__(self, n: int):
        self.force, self.free, self.weighted = (np.zeros((n, 3)) for _ in range(3))
        self.weight = np.zeros(n)

    def add(self, plate, sl: slice, on: np.ndarray) -> None:
        """Add ``plate``'s load over the frames of ``sl`` where ``on`` (its loaded frames there)."""
        idx = np.arange(sl.start, sl.stop)[on]
        self.force[idx] += plate.force[idx]
        self.free[idx] += np.nan_to_num(plate.free_moment[idx])
        self.weight[idx] += plate.force[idx, 1]
        self.weighted[idx] += plate.force[idx, 1:2] * plate.cop[idx]

    def loads(self, contacts=(), shared=(), unfiltered=None) -> FootLoads:
        """The sums as :class:`FootLoads` (CoP: the vertical-force-weighted mean; NaN where unloaded)."""
        cop = np.full_like(self.weighted, np.nan)
        on = self.weight > 0
        cop[on] = self.weighted[on] / self.weight[on, None]
        return FootLoads(self.force, cop, self.free, list(contacts), list(shared), unfiltered)


def plate_cover(loads: FootLoads, time, *, cut: bool = False):
    """``covered(start, foot_off)``: whether one clean plate contact covers the stance (within 30 ms).

    With ``cut``, a contact that is not clean only because it starts at the trial's first frame or
    ends at its last counts too (its load is measured); one the other foot shares
    (:attr:`FootLoads.shared`) never does.

    The contacts sorted by start, with the running maximum of their ends: a contact starting by
    ``start + 0.03`` and ending at ``foot_off - 0.03`` or later exists when the latest end among
    those starting in time reaches that far (a binary search per stance, not a scan of every contact).

    Examples
    --------
    >>> loads = FootLoads(np.zeros((300, 3)), np.zeros((300, 3)), np.zeros((300, 3)), [(0, 100, 160, True)])
    >>> covered = plate_cover(loads, np.arange(300) / 100.0)
    >>> covered(1.02, 1.58), covered(0.9, 1.58), covered(1.0, None)
    (True, False, False)
    """
    last = len(time) - 1
    kept = sorted((time[a], time[b]) for k, a, b, ok in loads.contacts
                  if ok or (cut and (a == 0 or b == last) and (k, a, b) not in loads.shared))
    starts = np.array([c[0] for c in kept])
    ends = np.maximum.accumulate([c[1] for c in kept]) if kept else np.array([])

    def covered(start: float, foot_off: float | None) -> bool:
        i = np.searchsorted(starts, start + 0.03, side="right") - 1
        return foot_off is not None and bool(i >= 0 and ends[i] >= foot_off - 0.03)

    return covered
