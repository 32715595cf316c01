"""Checks of the OpenSim inputs of a moments job (``--ik``, ``--grf``) before any dynamics.

:func:`gaitdyn.mocap.opensim.read_sto` has checked each file's own structure (header, numbers,
time); here the values are checked against what a walking body and a force plate can give, and
the ground reactions are brought onto the coordinates' clock.
"""

from __future__ import annotations

import re

import numpy as np

from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.opensim import Table

__all__ = ["LOWPASS_KEY", "MAX_ANGLE_DEG", "MAX_FORCE", "MAX_POSITION", "MAX_TORQUE", "check_values", "ground_on",
           "lowpass_of"]

MAX_ANGLE_DEG = 360.0  # deg, a coordinate angle
MAX_POSITION = 100.0  # m, a translation or a centre of pressure
MAX_FORCE = 20e3  # N: no human load reaches it (about 25 body weights)
MAX_TORQUE = 20e3  # N·m
#: The ``ik.mot`` header key gaitdyn writes: the low-pass cutoff (Hz, or ``none``) of its coordinates.
LOWPASS_KEY = "gaitdyn_lowpass_hz"

#: Column kinds, first match wins (``ground_force_px`` is a position); other columns are angles.
_KINDS = (
    (re.compile(r"_p[xyz]$|_t[xyz]$"), MAX_POSITION, "m"),
    (re.compile(r"torque|moment"), MAX_TORQUE, "N·m"),
    (re.compile(r"force"), MAX_FORCE, "N"),
)


def _limit(column: str, in_degrees: bool) -> tuple[float, float, str]:
    """(limit in the file's unit, the limit as shown, the unit shown) of a column."""
    for pattern, limit, unit in _KINDS:
        if pattern.search(column):
            return limit, limit, unit
    return (MAX_ANGLE_DEG if in_degrees else np.deg2rad(MAX_ANGLE_DEG)), MAX_ANGLE_DEG, "°"


def check_values(table: Table, path) -> None:
    """Every cell finite and within what a body or a plate can give.

    Angles within ±360° (in the unit ``inDegrees`` declares: angles in degrees read as radians
    show here), translations and centres of pressure within ±100 m, forces within ±20 kN and
    torques within ±20 kN·m.

    Raises
    ------
    FileFormatError
        Naming the file, the column, the row (1-based, in the data) and the value.

    Examples
    --------
    >>> import numpy as np
    >>> check_values(Table(["knee_angle_r"], np.arange(2.0), np.array([[10.0], [1e300]]), {"inDegrees": "yes"}),
    ...              "ik.mot")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    gaitdyn.errors.FileFormatError: ik.mot: row 2, column 'knee_angle_r': 1e+300 is beyond ±360°...
    """
    for j, column in enumerate(table.columns):
        values = table.data[:, j]
        limit, shown, unit = _limit(column, table.in_degrees)
        bad = ~(np.abs(values) <= limit)
        if not bad.any():
            continue
        k = int(np.argmax(bad))
        what = "not a number" if not np.isfinite(values[k]) else f"beyond ±{shown:g}{'' if unit == '°' else ' '}{unit}"
        hint = " (is inDegrees right?)" if unit == "°" else ""
        raise FileFormatError(f"{path}: row {k + 1}, column {column!r}: {values[k]:.6g} is {what}{hint}")


def ground_on(time: np.ndarray, grf: Table, path) -> Table:
    """The ground-reaction table on the coordinates' clock ``time`` (s), linearly interpolated.

    Raises
    ------
    FileFormatError
        When the ground reactions do not cover ``time`` (half a sample of slack at each end).
    """
    if len(grf.time) == len(time) and np.allclose(grf.time, time, rtol=0, atol=1e-9):
        return grf
    slack = 0.5 * float(np.median(np.diff(time))) if len(time) > 1 else 0.0
    if len(grf.time) < 2 or grf.time[0] > time[0] + slack or grf.time[-1] < time[-1] - slack:
        span = f"{grf.time[0]:.3f}-{grf.time[-1]:.3f} s" if len(grf.time) else "no rows"
        raise FileFormatError(f"{path}: the ground reactions ({span}) do not cover the coordinates' "
                              f"{time[0]:.3f}-{time[-1]:.3f} s; give --grf and --ik of the same trial")
    data = np.column_stack([np.interp(time, grf.time, grf.data[:, j]) for j in range(grf.data.shape[1])])
    return Table(grf.columns, np.asarray(time, float).copy(), data, grf.header, grf.name)


def lowpass_of(table: Table, path) -> float | None:
    """The cutoff (Hz) that a coordinates file written by gaitdyn says it was filtered at.

    None when its :data:`LOWPASS_KEY` header line says ``none``, or when there is none (another
    program's file: how it was filtered is not known).

    Raises
    ------
    FileFormatError
        The header line holds neither a positive number nor ``none``.

    Examples
    --------
    >>> import numpy as np
    >>> lowpass_of(Table(["knee_angle_r"], np.zeros(1), np.zeros((1, 1)), {LOWPASS_KEY: "6"}), "ik.mot")
    6.0
    >>> lowpass_of(Table(["knee_angle_r"], np.zeros(1), np.zeros((1, 1))), "ik.mot") is None
    True
    """
    value = table.header.get(LOWPASS_KEY)
    if value is None or value.strip().lower() == "none":
        return None
    try:
        hz = float(value)
    except ValueError:
        hz = float("nan")
    if not (np.isfinite(hz) and hz > 0):
        raise FileFormatError(f"{path}: header {LOWPASS_KEY}={value!r}: must be a cutoff in Hz or none")
    return hz
