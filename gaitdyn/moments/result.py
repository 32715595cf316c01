"""What a moments job returns: :class:`MomentsResult`, with its gait cycles as :class:`Cycle` records."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitdyn.conventions import ANGLE_SIGNS, MOMENT_SIGNS, Side, column_name
from gaitdyn.errors import InputShapeError

__all__ = ["Cycle", "MomentsResult"]


@dataclass(frozen=True)
class Cycle:
    """One gait cycle: from a foot strike of ``side`` to its next.

    Attributes
    ----------
    side : Side
    start, end : float
        s, on the trial's clock.
    foot_off : float or None
        s, the side's foot off within the cycle; None when none was found.
    on_plate : bool
        Whether the whole stance (strike to foot off, within 30 ms) is one clean plate contact:
        only such cycles have kinetics.
    stride_ok : bool
        False when the cycle lasts more than 10 % off the trial's median stride
        (:func:`gaitdyn.mocap.events.stride_outliers`: a missed or misplaced event); such a
        cycle is left out of the means and SDs.
    kinetic_end : float or None
        s: the cycle's kinetics hold up to here. None: to its end. Where its next strike lands
        off the plates, the filter's response before that strike
        (:func:`gaitdyn.mocap.plate_filter.response_time`) earlier: over that time a measured
        contact's filtered load would already act, and the filtered markers carry the strike's
        deceleration either way. The kinetic curves are NaN after it.
    """

    side: Side
    start: float
    end: float
    foot_off: float | None
    on_plate: bool
    stride_ok: bool = True
    kinetic_end: float | None = None

    @property
    def kinetics_until(self) -> float:
        """s: :attr:`kinetic_end`, or the end where the next strike is on a plate."""
        return self.end if self.kinetic_end is None else self.kinetic_end

    @property
    def duration(self) -> float:
        """s."""
        return self.end - self.start

    @property
    def foot_off_percent(self) -> float | None:
        """The foot off in percent of the cycle (the stance's share of it); None when none was found.

        Examples
        --------
        >>> Cycle(Side.RIGHT, 1.0, 2.2, 1.72, True).foot_off_percent
        60.0
        """
        return None if self.foot_off is None else round(100.0 * (self.foot_off - self.start) / self.duration, 9)

    def mask(self, time: np.ndarray) -> np.ndarray:
        """The frames of ``time`` (s) inside the cycle, ends included."""
        return (time >= self.start) & (time <= self.end)


@dataclass
class MomentsResult:
    """Everything :func:`~gaitdyn.moments.pipeline.compute_moments` found; :meth:`save` writes it.

    Attributes
    ----------
    time : ndarray, shape (N,)
        s.
    columns : dict of str to ndarray, shape (N,)
        The time series of ``moments.csv``: clinical angles (deg), moments (N m, N m/kg),
        reaction forces (N), ground reactions (N, m), named by
        :func:`gaitdyn.conventions.column_name` (units and signs in the name).
    models : dict of str to (str, pinocchio.Model)
        URDF text and model per name (``body7``, or ``leg3_r``/``leg3_l``).
    states : dict of str to PlanarState
        q, v, a of each model.
    inverse : dict of str to InverseDynamicsResult
    loads : dict of Side to FootLoads
        The ground reaction on each foot as measured (ISB axes).
    landmarks : dict
    events : list of Event
    cycles : tuple of Cycle
        Every side's gait cycles, by side then time.
    mass, height : float
        kg, m.
    mass_source : str
        ``argument``, ``file`` or ``plates``.
    params : SubjectParameters
        The table scaled to the markers.
    sides : tuple of Side
        The legs reported.
    model_cops : dict of Side to ndarray, shape (N, 3)
        Each foot's centre of pressure as applied to the model (moved with the ankle).
    notes : list of str
        What was chosen or skipped, for the user.
    options : MomentsOptions or None
        The settings the job ran with (None for the OpenSim-files path).
    source : Path or None
        The trial file read, if any.
    """

    time: np.ndarray
    columns: dict
    models: dict
    states: dict
    inverse: dict
    loads: dict
    landmarks: dict
    events: list
    cycles: tuple
    mass: float
    height: float
    mass_source: str
    params: object
    sides: tuple
    model_cops: dict
    notes: list = field(default_factory=list)
    options: object = None
    source: object = None

    def column(self, subject: str, side, quantity: str, unit: str) -> np.ndarray:
        """One time series by what it is (see :func:`gaitdyn.conventions.column_name`).

        Raises
        ------
        InputShapeError
            The result has no such column (e.g. a side that was not reported).
        """
        name = column_name(subject, side, quantity, unit)
        if name not in self.columns:
            raise InputShapeError(f"the result has no column {name!r} (sides: "
                                  f"{', '.join(s.value for s in self.sides)})")
        return self.columns[name]

    def moment(self, joint: str, side, *, per_kg: bool = False) -> np.ndarray:
        """The net internal moment of a joint, shape (N,), named by its positive direction.

        Hip and knee: extension positive; ankle: plantarflexion positive
        (:data:`gaitdyn.conventions.MOMENT_SIGNS`). N m, or N m/kg with ``per_kg``.

        Examples
        --------
        >>> result.moment("knee", "r", per_kg=True).max()  # doctest: +SKIP
        """
        if joint not in MOMENT_SIGNS:
            raise InputShapeError(f"joint must be one of {', '.join(MOMENT_SIGNS)}, got {joint!r}")
        word = MOMENT_SIGNS[joint][0]
        return self.column(joint, side, f"{word}_moment", "Nm_per_kg" if per_kg else "Nm")

    def angle(self, joint: str, side) -> np.ndarray:
        """The clinical joint angle, degrees: hip flexion, knee flexion, ankle dorsiflexion positive."""
        if joint not in ANGLE_SIGNS:
            raise InputShapeError(f"joint must be one of {', '.join(ANGLE_SIGNS)}, got {joint!r}")
        return self.column(joint, side, ANGLE_SIGNS[joint][0], "deg")

    def cycles_of(self, side, *, on_plate: bool | None = None) -> tuple[Cycle, ...]:
        """The gait cycles of one side, optionally only those with (or without) kinetics."""
        side = Side.parse(side)
        return tuple(c for c in self.cycles if c.side is side and (on_plate is None or c.on_plate == on_plate))

    def save(self, folder) -> dict:
        """Write the result's data files (and ``settings.json``) into ``folder``, replaced whole.

        See :func:`gaitdyn.moments.outputs.write_outputs`; plots are drawn by :mod:`gaitdyn.viz`.
        """
        from gaitdyn.moments.outputs import write_outputs

        return write_outputs(self, folder)
