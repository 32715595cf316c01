"""The :class:`Trial` container: markers, analogs, force plates and events of one recording.

Units are SI throughout (m, s, N, N·m, kg). Time is on the first axis of every array. A trial read
from a file (:func:`gaitdyn.mocap.readers.read_trial`; the readers import this module, never the
reverse) stays in that file's laboratory axes (``lab_to_isb is None``) until :meth:`Trial.to_isb`
rotates it into ISB axes (X forward, Y up, Z right).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from gaitdyn.conventions import CONTACT_N

__all__ = ["Event", "ForcePlate", "Trial"]


class Event(NamedTuple):
    """A gait event.

    Attributes
    ----------
    label : str
        What happened, e.g. ``'Foot Strike'`` or ``'Foot Off'``.
    context : str
        Which side, ``'Left'``, ``'Right'`` or ``'General'``.
    time : float
        Time of the event (s), on the same clock as :attr:`Trial.time`.
    """

    label: str
    context: str
    time: float


def centre_of_pressure(force, moment, point, normal, threshold):
    """Centre of pressure and free moment of a plate's wrench.

    Parameters
    ----------
    force : ndarray, shape (N, 3)
        Ground reaction force (N).
    moment : ndarray, shape (N, 3)
        Its moment about ``point`` (N·m).
    point : array_like, shape (3,)
        A point of the plate's top surface (m), e.g. its centre.
    normal : array_like, shape (3,)
        Unit normal of the surface, pointing to the side the subject pushes from (a loaded
        plate has ``force @ normal > 0``).
    threshold : float
        Normal force (N) at or below which the plate counts as unloaded (a negative normal
        force, e.g. a filter's undershoot, is unloaded too).

    Returns
    -------
    cop : ndarray, shape (N, 3)
        Where the line of action meets the surface (m); NaN where unloaded.
    free : ndarray, shape (N, 3)
        Free moment about the CoP, along ``normal`` (N·m); NaN where unloaded.

    Examples
    --------
    >>> f, m = np.array([[0.0, 0.0, 700.0]]), np.array([[70.0, -35.0, 2.0]])
    >>> cop, free = centre_of_pressure(f, m, np.zeros(3), np.array([0.0, 0.0, 1.0]), 20.0)
    >>> cop.round(3).tolist(), free.round(3).tolist()
    ([[0.05, 0.1, 0.0]], [[0.0, 0.0, 2.0]])
    """
    normal = np.asarray(normal, float)
    fn = force @ normal
    with np.errstate(divide="ignore", invalid="ignore"):  # unloaded samples (fn = 0): NaN, set below
        rel = np.cross(normal, moment) / fn[:, None]
        free = np.outer(np.einsum("ij,j->i", moment - np.cross(rel, force), normal), normal)
    cop = np.asarray(point, float) + rel
    unloaded = ~(fn > threshold)
    cop[unloaded] = np.nan
    free[unloaded] = np.nan
    return cop, free


@dataclass
class ForcePlate:
    """One force platform, resampled to the point (marker) rate.

    Attributes
    ----------
    force : ndarray, shape (N, 3)
        Ground reaction force acting ON THE SUBJECT (N), in the trial's axes. Its vertical
        component is positive (upwards) when someone stands on the plate.
    moment : ndarray, shape (N, 3)
        Moment of the ground reaction about the ORIGIN of the trial's axes (N·m), so that
        ``moment = cop × force + free_moment`` where loaded; plates add up directly.
    free_moment : ndarray, shape (N, 3)
        Free moment about the centre of pressure (N·m); it lies along the plate normal.
        NaN where the plate is unloaded.
    cop : ndarray, shape (N, 3)
        Centre of pressure on the plate surface (m); NaN where ``|vertical force| <= threshold``.
    corners : ndarray, shape (4, 3)
        Plate corners (m) in FORCE_PLATFORM:CORNERS order.
    origin : ndarray, shape (3,)
        FORCE_PLATFORM:ORIGIN as stored in the file (m, plate axes); kept for reference only.
    type : int
        C3D force-platform type (2, 3 or 4).
    cop_threshold : float
        Vertical-force threshold (N) used to define the loaded samples.
    side : str or None
        The foot the file says this force acts on (``'Right'``/``'Left'``, an OpenSim force
        file with its ExternalLoads or column names); None: the foot nearest the CoP.
    filtered_hz : float or None
        The low-pass cutoff (Hz) the reader already applied at the force's own rate, by the
        contact rule of :mod:`gaitdyn.mocap.plate_filter`; None: raw.
    fine_time, fine_vertical : ndarray, shape (M,), or None
        The raw (unfiltered) vertical force (N, positive when loaded) at the force's own rate
        (the analog rate of a C3D, the rate of an OpenSim force file) and its times (s, the
        trial's clock): :func:`gaitdyn.mocap.events.plate_events` times strikes and offs on it.
        At the point rate a heel strike's steep rise puts the 20 N crossing 3-6 ms early (the
        crossing interpolated between samples 10 ms apart on a convex rise). None: not kept.
    unfiltered : ForcePlate or None
        For a filtered plate: the same plate's load before filtering, at the point rate (the
        moments pipeline filters each joint's share of it; see :mod:`gaitdyn.moments.pipeline`).
        None: not kept, or this plate is unfiltered.
    """

    force: np.ndarray
    moment: np.ndarray
    free_moment: np.ndarray
    cop: np.ndarray
    corners: np.ndarray
    origin: np.ndarray
    type: int
    cop_threshold: float = CONTACT_N
    side: str | None = None
    filtered_hz: float | None = None
    fine_time: np.ndarray | None = None
    fine_vertical: np.ndarray | None = None
    unfiltered: ForcePlate | None = None

    @property
    def centre(self) -> np.ndarray:
        """Centre of the plate's top surface (m), the mean of the corners."""
        return self.corners.mean(axis=0)

    @property
    def normal(self) -> np.ndarray:
        """Unit normal of the plate surface, oriented so the mean loaded force has ``F·n > 0``."""
        c = self.corners
        if not np.isfinite(c).all():  # e.g. read from an OpenSim GRF file: Y up
            return np.array([0.0, 1.0, 0.0])
        n = np.cross(c[0] - c[1], c[0] - c[3])
        n = n / np.linalg.norm(n)
        fn = self.force @ n
        loaded = np.abs(fn) > self.cop_threshold
        if loaded.any() and np.mean(fn[loaded]) < 0:
            n = -n
        return n

    @property
    def vertical_force(self) -> np.ndarray:
        """Force component along :attr:`normal` (N), shape (N,)."""
        return self.force @ self.normal

    @property
    def loaded(self) -> np.ndarray:
        """Boolean mask, shape (N,), of samples where the vertical force exceeds the threshold."""
        return np.abs(self.vertical_force) > self.cop_threshold

    def rotated(self, rotation: np.ndarray) -> ForcePlate:
        """Return a copy with every vector expressed in new axes, ``v_new = rotation @ v``.

        Examples
        --------
        >>> import numpy as np
        >>> fp = ForcePlate(np.array([[0., 0, 700]]), np.zeros((1, 3)), np.zeros((1, 3)),
        ...                 np.zeros((1, 3)), np.eye(4, 3), np.zeros(3), 2)
        >>> R = np.array([[1., 0, 0], [0, 0, 1], [0, -1, 0]])  # z up -> y up
        >>> fp.rotated(R).force
        array([[  0., 700.,   0.]])
        """
        rot = np.asarray(rotation, dtype=float)
        return dataclasses.replace(
            self,
            force=self.force @ rot.T,
            moment=self.moment @ rot.T,
            free_moment=self.free_moment @ rot.T,
            cop=self.cop @ rot.T,
            corners=self.corners @ rot.T,
            unfiltered=None if self.unfiltered is None else self.unfiltered.rotated(rot),
        )


@dataclass
class Trial:
    """One motion-capture recording.

    Attributes
    ----------
    markers : dict of str to ndarray, shape (N, 3)
        Marker trajectories (m), NaN where missing; labels made unique (``_2`` suffixes).
    point_rate : float
        Marker sampling rate (Hz).
    time : ndarray, shape (N,)
        Time of each marker frame (s). For a C3D file, ``time[0] = first_frame / point_rate`` with
        the 0-based first frame of the header, the clock of the file's EVENT:TIMES.
    analogs : dict of str to ndarray, shape (N * ratio,)
        Analog channels in the file's units (see :attr:`analog_units`).
    analog_rate : float or None
        Analog sampling rate (Hz).
    forceplates : list of ForcePlate
        Force platforms at the point rate.
    events : list of Event
        Gait events, sorted by time.
    subject_mass, subject_height : float or None
        Body mass (kg) and height (m) when the file stores them.
    source : Path or None
        File the trial was read from.
    lab_to_isb : ndarray, shape (3, 3), or None
        Rotation already applied (``v_isb = lab_to_isb @ v_lab``), None while in lab axes.
    analog_units : dict of str to str
        Unit string of each analog channel as stored.
    model_outputs : dict of str to ndarray
        Model outputs a C3D stores as points (POINT:ANGLES, FORCES, MOMENTS, POWERS), in the file's
        units, unrotated; see :attr:`model_output_units`.
    model_output_units : dict of str to str
    parameters : dict
        Extra scalar parameters (e.g. PROCESSING values) in the file's units.
    """

    markers: dict[str, np.ndarray]
    point_rate: float
    time: np.ndarray
    analogs: dict[str, np.ndarray] = field(default_factory=dict)
    analog_rate: float | None = None
    forceplates: list[ForcePlate] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    subject_mass: float | None = None
    subject_height: float | None = None
    source: Path | None = None
    lab_to_isb: np.ndarray | None = None
    analog_units: dict[str, str] = field(default_factory=dict)
    model_outputs: dict[str, np.ndarray] = field(default_factory=dict)
    model_output_units: dict[str, str] = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        """Number of marker frames."""
        return len(self.time)

    @property
    def labels(self) -> list[str]:
        """Marker labels in file order."""
        return list(self.markers)

    def to_isb(self, mapping=None, *, markers=None) -> Trial:
        """Return the trial rotated into ISB axes (see :func:`gaitdyn.mocap.frames.lab_to_isb`).

        Examples
        --------
        >>> isb = trial.to_isb()  # doctest: +SKIP
        >>> isb.lab_to_isb  # doctest: +SKIP
        """
        from gaitdyn.mocap.frames import apply_rotation, lab_to_isb

        if self.lab_to_isb is not None and mapping is None:
            return self
        rot, _ = lab_to_isb(self, mapping, markers=markers)
        return apply_rotation(self, rot)

    def event_times(self, label: str, context: str) -> np.ndarray:
        """Times (s) of the events with this label and context, sorted.

        Examples
        --------
        >>> t = Trial({}, 100.0, np.arange(3) / 100,
        ...           events=[Event("Foot Strike", "Left", 0.01)])
        >>> t.event_times("Foot Strike", "Left")
        array([0.01])
        """
        return np.sort(
            np.array([e.time for e in self.events if e.label == label and e.context == context])
        )
