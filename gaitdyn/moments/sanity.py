"""The last check of a moments job: results that no walking human gives are refused, not written.

A wrong input that passed every reader's checks (a plate's calibration off by a factor, angles in
degrees read as radians) shows in the results as joint moments of tens of N·m/kg or angles past
a half turn. Normal walking peaks near 2 N·m/kg (hip and ankle; Winter 2009, table A.7) and
running or jumping below 5; :data:`MAX_MOMENT_PER_KG` leaves a wide margin, so only results
that are certainly wrong are refused.
"""

from __future__ import annotations

import numpy as np

from gaitdyn.conventions import parse_column
from gaitdyn.errors import ImplausibleResultError

__all__ = ["MAX_ANGLE_DEG", "MAX_MOMENT_PER_KG", "check_result_columns"]

MAX_MOMENT_PER_KG = 10.0  # N·m/kg
MAX_ANGLE_DEG = 180.0  # deg


def check_result_columns(time: np.ndarray, columns: dict, cause: str) -> None:
    """Raise :class:`~gaitdyn.errors.ImplausibleResultError` at the first implausible angle or moment.

    Parameters
    ----------
    time : ndarray, shape (N,)
        s.
    columns : dict of str to ndarray, shape (N,)
        Result columns named by :func:`gaitdyn.conventions.column_name`; those in ``deg`` must
        stay finite within ±:data:`MAX_ANGLE_DEG`, those in ``Nm_per_kg`` within
        ±:data:`MAX_MOMENT_PER_KG`.
    cause : str
        The inputs most likely at fault, for the message (``"the force-plate calibration"``).

    Examples
    --------
    >>> import numpy as np
    >>> check_result_columns(np.arange(2.0), {"knee_r_flexion_deg": np.array([5.0, 60.0])}, "the markers")
    >>> check_result_columns(np.arange(2.0), {"knee_r_extension_moment_Nm_per_kg": np.array([1.0, 40.0])},
    ...                      "the plates")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    gaitdyn.errors.ImplausibleResultError: knee_r_extension_moment_Nm_per_kg reaches 40 N·m/kg at 1.000 s ...
    """
    limits = {"deg": (MAX_ANGLE_DEG, "°"), "Nm_per_kg": (MAX_MOMENT_PER_KG, " N·m/kg")}
    for name, values in columns.items():
        unit = parse_column(name).unit
        if unit not in limits:
            continue
        limit, shown = limits[unit]
        v = np.asarray(values, float)
        bad = ~(np.abs(v) <= limit)  # NaN counts as bad
        if bad.any():
            k = int(np.argmax(bad))
            raise ImplausibleResultError(
                f"{name} reaches {v[k]:.3g}{shown} at {time[k]:.3f} s (a walking human stays within "
                f"±{limit:g}{shown}): check {cause}")
