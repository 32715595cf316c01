"""The contact rule: a plate's load starts and ends smoothly after low-pass filtering.

Rule (used for every plate, C3D or OpenSim force file):

1. the wrench (force and its moment about a fixed point) is set to zero where the raw plate is
   unloaded (normal force at or below the plate's threshold, 20 N by default): what the plate
   reads between contacts is noise, and the centre of pressure is meaningless there;
2. that wrench is low-pass filtered (zero-lag Butterworth, :func:`gaitdyn.processing.filters.butter`,
   the same cutoff as the markers);
3. the filtered wrench is applied over each run of samples where its normal force exceeds
   ``floor`` (default 5 % of the threshold, 1 N) and that holds a raw contact, and is zero
   elsewhere (the filter's ringing ahead of a contact can exceed ``floor`` for a sample or two:
   those runs are no contact).

So the load rises from zero before the plate's strike event and returns to zero after its foot
off, over the filter's response (about ``1 / (2 cutoff)``: 80 ms at 6 Hz), instead of being
switched on at the threshold: at 6 Hz a switch at 20 N raw made the filtered force jump by 46-63 N
and the hip moment by about 0.2 N m/kg at heel strike. The step left at ``floor`` is at most
``floor`` newtons. The impulse of the contact is kept (a zero-lag filter keeps the integral).
"""

from __future__ import annotations

import numpy as np

from gaitdyn.processing.filters import butter

__all__ = ["FLOOR_FRACTION", "filter_wrench", "response_time"]

#: The filtered load is applied where its normal force exceeds this fraction of the threshold.
FLOOR_FRACTION = 0.05


def response_time(cutoff: float | None) -> float:
    """How long before a strike the filtered load of a contact may rise, s: ``1 / (2 cutoff)``.

    0 without a filter (``cutoff`` None). The markers' filter at the same cutoff spreads the
    strike's deceleration over the same time, which the filtered load balances; where a foot
    strikes off the plates, the moments of that leg over this time before its strike lack it.

    Examples
    --------
    >>> round(response_time(6.0), 4), response_time(None)
    (0.0833, 0.0)
    """
    return 0.0 if cutoff is None else 0.5 / float(cutoff)


def filter_wrench(force, moment, normal, rate, cutoff, threshold):
    """Filter a plate's wrench by the contact rule of this module.

    Parameters
    ----------
    force, moment : ndarray, shape (N, 3)
        Force on the subject (N) and its moment about a fixed point (N m), at ``rate``.
    normal : array_like, shape (3,)
        Plate normal, towards the subject (a loaded plate has ``force @ normal > 0``).
    rate, cutoff : float
        Sampling rate and low-pass cutoff, Hz.
    threshold : float
        Raw normal force (N) at or below which the plate is unloaded.

    Returns
    -------
    force, moment : ndarray, shape (N, 3)
        Filtered, zero where the filtered normal force is at most ``floor``.
    floor : float
        ``FLOOR_FRACTION × threshold`` (N): the threshold of the filtered plate.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(200) / 100.0
    >>> fy = np.where((t > 0.5) & (t < 1.2), 700.0, 3.0)  # 3 N of noise off the plate
    >>> f = np.column_stack([0 * t, fy, 0 * t])
    >>> ff, mm, floor = filter_wrench(f, np.zeros_like(f), [0, 1, 0], 100.0, 6.0, 20.0)
    >>> bool(ff[:30, 1].max() == 0.0), floor  # the noise is gone
    (True, 1.0)
    >>> on = np.flatnonzero(ff[:, 1] > 0)
    >>> bool(ff[on[0], 1] < 10.0 and ff[on[-1], 1] < 10.0)  # switched on and off near zero, not at 20 N
    True
    """
    normal = np.asarray(normal, float)
    raw_off = ~(force @ normal > threshold)
    f = np.where(raw_off[:, None], 0.0, force)
    m = np.where(raw_off[:, None], 0.0, moment)
    f, m = butter(f, rate, cutoff=cutoff), butter(m, rate, cutoff=cutoff)
    floor = FLOOR_FRACTION * threshold
    on = f @ normal > floor
    run = np.cumsum(np.r_[on[0], on[1:] & ~on[:-1]]) * on  # 1, 2, ... per run of contact, 0 off it
    touched = np.zeros(run.max() + 1, bool)
    touched[run[~raw_off]] = True  # a run is a contact only where the raw plate was loaded in it
    touched[0] = False
    off = ~touched[run]
    f[off], m[off] = 0.0, 0.0
    return f, m, floor
