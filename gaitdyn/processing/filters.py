"""Zero-lag filtering, differentiation and resampling, batched over every column.

Time is on the first axis; any trailing shape (markers ``(N, 3)``, stacks ``(N, k, 3)``) is
processed in one call, never sample by sample.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import interpolate, ndimage, signal

from gaitdyn.errors import InputShapeError
from gaitdyn.processing.derivatives import central_difference, spline_derivative
from gaitdyn.processing.runs import runs

__all__ = ["butter", "butter_gain", "derivative", "frame_means", "resample", "resample_to_points"]


def _as2d(x):
    x = np.asarray(x, dtype=float)
    if x.ndim == 0:
        raise InputShapeError("expected an array with time on the first axis, got a scalar")
    return x.reshape(x.shape[0], -1), x.shape


def _corrected_cutoff(cutoff, rate, order, passes):
    """Single-pass cutoff (Hz) that puts the ``passes``-pass −3 dB point at ``cutoff``."""
    c = (2.0 ** (1.0 / passes) - 1.0) ** (1.0 / (2.0 * order))
    return rate / np.pi * np.arctan(np.tan(np.pi * cutoff / rate) / c)


def butter_gain(freq, /, rate, *, cutoff=6.0, order=2, correct=True):
    """Analytic amplitude gain of :func:`butter` at ``freq`` (Hz).

    The forward–backward pass squares the single-pass digital Butterworth magnitude
    ``1 / sqrt(1 + (tan(pi f / fs) / tan(pi fc' / fs))**(2 order))``.

    Examples
    --------
    >>> round(float(butter_gain(6.0, 100.0, cutoff=6.0)), 6)  # -3 dB at the cutoff
    0.707107
    """
    fc = _corrected_cutoff(cutoff, rate, order, 2) if correct else cutoff
    ratio = np.tan(np.pi * np.asarray(freq, float) / rate) / np.tan(np.pi * fc / rate)
    return 1.0 / (1.0 + ratio ** (2 * order))


@functools.lru_cache(maxsize=64)
def _design(order: int, cutoff: float, rate: float) -> np.ndarray:
    """The low-pass Butterworth's second-order sections, designed once per order, cutoff and rate,
    not at every call (a trial filters with the same few designs dozens of times); callers copy them."""
    return signal.butter(order, cutoff, btype="low", fs=rate, output="sos")


def butter(x, /, rate, *, cutoff=6.0, order=2, correct=True, nan_policy="raise"):
    """Zero-lag low-pass Butterworth filter (forward and backward pass).

    Parameters
    ----------
    x : array_like, shape (N, ...)
        Signal, time on the first axis; all other axes are filtered at once.
    rate : float
        Sampling rate (Hz).
    cutoff : float, optional
        Cut-off frequency (Hz) of the combined two-pass filter, default 6 Hz.
    order : int, optional
        Order of the single-pass filter, default 2. The forward–backward pass doubles the
        effective order (a 2nd-order design gives a 4th-order zero-lag response) and lowers the
        −3 dB point; with ``correct=True`` the design cutoff is raised by
        ``C = (2**(1/2) - 1)**(1/(2 order))`` (Robertson & Dowling 2003; Winter 2009, §3.4.4.3),
        pre-warped: ``fc' = fs/pi * arctan(tan(pi fc / fs) / C)``, so the filtered signal is
        exactly −3 dB (gain 1/√2) at ``cutoff``.
    correct : bool, optional
        Apply the two-pass correction above (default True).
    nan_policy : {'raise', 'omit'}, optional
        NaN in ``x`` raises :class:`InputShapeError` (fill gaps first), or with ``'omit'`` each
        finite run of each column is filtered on its own and NaN stay NaN.

    Returns
    -------
    ndarray
        Filtered signal, same shape as ``x``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 2, 0.01)
    >>> y = butter(np.sin(2 * np.pi * t) + np.sin(2 * np.pi * 30 * t), 100.0, cutoff=6.0)
    >>> bool(np.abs(y - np.sin(2 * np.pi * t))[50:150].max() < 0.01)
    True
    """
    x2, shape = _as2d(x)
    if not 0 < cutoff < rate / 2:
        raise InputShapeError(f"cutoff {cutoff} Hz must lie between 0 and rate/2 = {rate / 2} Hz")
    fc = _corrected_cutoff(cutoff, rate, order, 2) if correct else cutoff
    if fc >= rate / 2:
        raise InputShapeError(f"corrected cutoff {fc:.3g} Hz reaches Nyquist; lower the cutoff")
    sos = _design(int(order), float(fc), float(rate)).copy()  # scipy's filter wants a writable array
    padlen = 3 * (2 * len(sos) + 1)
    finite = np.isfinite(x2)
    if finite.all():
        if x2.shape[0] <= padlen:
            raise InputShapeError(f"{x2.shape[0]} samples are too few to filter (need > {padlen})")
        return signal.sosfiltfilt(sos, x2, axis=0).reshape(shape)
    if nan_policy != "omit":
        raise InputShapeError(
            "the signal to low-pass filter has missing (NaN) samples; fill the gaps first "
            "(gaitdyn moments fills marker gaps up to --max-gap seconds)"
        )
    out = np.full_like(x2, np.nan)
    good = finite.all(axis=0)
    if good.any():
        out[:, good] = signal.sosfiltfilt(sos, x2[:, good], axis=0)
    for j in np.flatnonzero(~good):  # loop over columns and runs, not samples
        for a, last in runs(finite[:, j]):
            seg = x2[a:last + 1, j]
            out[a:last + 1, j] = signal.sosfiltfilt(sos, seg, padlen=min(padlen, len(seg) - 1))
    return out.reshape(shape)


def derivative(x, /, rate, *, order=1, method="gradient"):
    """Time derivative of a signal sampled at a constant rate (Hz).

    A rate-based front end to :mod:`gaitdyn.processing.derivatives`: ``'gradient'`` is its
    ``central_difference`` (second-order central differences applied ``order`` times),
    ``'spline'`` its quintic ``spline_derivative``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 101)
    >>> bool(np.allclose(derivative(t**2, 100.0), 2 * t))
    True
    """
    if order not in (1, 2):
        raise InputShapeError(f"derivative order must be 1 or 2, got {order}")
    if method == "gradient":
        return central_difference(x, 1.0 / rate, nu=order)
    if method == "spline":
        return spline_derivative(x, 1.0 / rate, nu=order)
    raise InputShapeError(f"unknown derivative method {method!r}: use 'gradient' or 'spline'")


def resample_to_points(x, ratio, /):
    """Bring analog-rate samples to the point rate by a centred boxcar mean.

    Point frame ``i`` is simultaneous with analog sample ``i * ratio`` (C3D convention). The
    mean runs over one point period centred on that sample (``ratio`` samples for odd ratios;
    ``ratio + 1`` samples with half weights at both ends for even ratios), so it adds no delay
    and acts as an anti-alias filter with its first zero at the point rate. The ends repeat the
    edge values. A non-integer ratio falls back to linear interpolation of the boxcar output;
    samples at times of their own: :func:`frame_means`.

    Parameters
    ----------
    x : array_like, shape (M, ...)
        Analog-rate signal.
    ratio : float
        Analog rate / point rate.

    Returns
    -------
    ndarray, shape (ceil(M / ratio), ...)

    Examples
    --------
    >>> import numpy as np
    >>> resample_to_points(np.arange(20.0), 10)
    array([ 1.25, 10.  ])
    """
    x2, shape = _as2d(x)
    r = int(round(ratio))
    if r <= 1 and abs(ratio - 1) < 1e-9:
        return x2.reshape(shape).copy()
    if r % 2:
        w = np.ones(r)
    else:
        w = np.ones(r + 1)
        w[[0, -1]] = 0.5
    smooth = ndimage.convolve1d(x2, w / w.sum(), axis=0, mode="nearest")
    if abs(ratio - r) < 1e-9:
        out = smooth[::r]
    else:
        idx = np.arange(0, x2.shape[0], ratio)
        out = interpolate.interp1d(np.arange(x2.shape[0]), smooth, axis=0)(idx)
    return out.reshape((out.shape[0],) + shape[1:])


def frame_means(source_time, values, time) -> np.ndarray:
    """Means of ``values`` (sampled at ``source_time``) over each frame of ``time``: ``t ± dt / 2``.

    The trapezoidal integral of ``values``, interpolated at the frames' edges, over each frame's
    width (clipped to the samples' span): the boxcar of :func:`resample_to_points` for samples
    whose times are not a whole multiple of the frames' (an OpenSim force file beside its TRC);
    linear in the number of samples. A frame of zero width (outside the samples) takes the
    interpolated value.

    Parameters
    ----------
    source_time : ndarray, shape (M,)
        Increasing, s.
    values : ndarray, shape (M, K)
    time : ndarray, shape (N,)
        Evenly spaced frame times, s.

    Returns
    -------
    ndarray, shape (N, K)

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 1001)
    >>> frame_means(t, np.column_stack([t, t**2]), np.array([0.25, 0.5, 0.75]))[1].round(5).tolist()
    [0.5, 0.25521]

    (the mean of ``t^2`` over 0.375-0.625 s: ``(0.625^3 - 0.375^3) / 3 / 0.25``).
    """
    values = np.asarray(values, float)
    cumulative = np.concatenate([np.zeros((1, values.shape[1])), np.cumsum(
        0.5 * (values[1:] + values[:-1]) * np.diff(source_time)[:, None], axis=0)])
    half = 0.5 * (float(np.median(np.diff(time))) if len(time) > 1 else 0.0)
    lo = np.clip(time - half, source_time[0], source_time[-1])
    hi = np.clip(time + half, source_time[0], source_time[-1])
    width = hi - lo
    edges = [np.column_stack([np.interp(x, source_time, c) for c in cumulative.T]) for x in (lo, hi)]
    with np.errstate(divide="ignore", invalid="ignore"):
        means = (edges[1] - edges[0]) / width[:, None]
    flat = width <= 0
    if flat.any():
        means[flat] = np.column_stack([np.interp(time[flat], source_time, v) for v in values.T])
    return means


def resample(x, /, rate, *, new_rate, kind="linear"):
    """Resample a signal to another rate by interpolation (no anti-alias filtering).

    Low-pass with :func:`butter` first when ``new_rate < rate``; for analog → point rate use
    :func:`resample_to_points`.

    Examples
    --------
    >>> import numpy as np
    >>> resample(np.arange(5.0), 10.0, new_rate=20.0)
    array([0. , 0.5, 1. , 1.5, 2. , 2.5, 3. , 3.5, 4. ])
    """
    x2, shape = _as2d(x)
    t = np.arange(x2.shape[0]) / rate
    tn = np.arange(0, t[-1] * (1 + 1e-12), 1.0 / new_rate)
    out = interpolate.interp1d(t, x2, axis=0, kind=kind)(tn)
    return out.reshape((len(tn),) + shape[1:])
