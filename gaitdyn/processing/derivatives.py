"""Time derivatives of sampled positions (time on the first axis).

Two documented methods; both take positions that are already filtered (zero-lag Butterworth
filtering lives in :mod:`gaitdyn.processing.filters`):

``"central"``
    Second-order central differences. First derivative: :func:`numpy.gradient` (``(x[i+1] -
    x[i-1]) / 2h`` inside, second-order one-sided at the two ends). Second derivative: the same
    applied twice, i.e. ``(x[i+2] - 2 x[i] + x[i-2]) / 4h^2`` inside. Truncation errors ``h^2 x''' / 6``
    and ``h^2 x'''' / 3``; the wide stencil amplifies rounding noise 4 times less than the
    three-point ``(x[i+1] - 2 x[i] + x[i-1]) / h^2``, which matters for dense data stored with
    finite digits (the 10 kHz ISB benchmark: 4x smaller swing errors). The choice for dense,
    (nearly) noise-free data.
``"spline"``
    Derivatives of the interpolating B-spline of degree ``k`` (default 5, quintic) through the
    samples (:func:`scipy.interpolate.make_interp_spline`, not-a-knot ends). Smooth and of higher
    order for smooth data, but it interpolates every sample, noise included: filter first.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import make_interp_spline

from gaitdyn.errors import InputShapeError

METHODS = ("central", "spline")


def _time(x, t):
    x = np.asarray(x, dtype=float)
    if x.ndim == 0 or x.shape[0] < 4:
        raise InputShapeError(f"need at least 4 samples along the first axis, got shape {x.shape}")
    n = x.shape[0]
    if np.ndim(t) == 0:
        h = float(t)
        if not h > 0:
            raise InputShapeError(f"the sampling interval must be > 0 s, got {t!r}")
        tt = np.arange(n) * h
    else:
        tt = np.asarray(t, dtype=float)
        if tt.shape != (n,):
            raise InputShapeError(f"t has shape {tt.shape} but x has {n} samples")
        if not (np.diff(tt) > 0).all():
            raise InputShapeError("t must be strictly increasing")
    if not np.isfinite(x).all():
        bad = ~np.isfinite(x.reshape(n, -1)).all(axis=1)
        raise InputShapeError(f"x has NaN or infinite values at samples {np.flatnonzero(bad)[:10].tolist()} "
                              "(0-based): fill gaps before differentiating")
    return x, tt


def central_difference(x, t, *, nu: int = 1) -> np.ndarray:
    """First or second time derivative by second-order central differences.

    Parameters
    ----------
    x : array_like, shape (N, ...)
        Samples, time on the first axis (any unit U).
    t : float or array_like, shape (N,)
        The sampling interval (s) or the sample times (s, strictly increasing).
    nu : {1, 2}, keyword-only
        Order of the derivative.

    Returns
    -------
    numpy.ndarray
        Same shape as ``x``, in U/s (``nu=1``) or U/s^2 (``nu=2``).

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> central_difference(t**2, t)[[0, 5, 10]].round(12)
    array([0., 1., 2.])
    >>> central_difference(t**2, 0.1, nu=2)[[0, 5, 10]].round(10)  # exact for quadratics
    array([2., 2., 2.])
    """
    x, tt = _time(x, t)
    if nu == 1:
        return np.gradient(x, tt, axis=0, edge_order=2)
    if nu != 2:
        raise InputShapeError(f"nu must be 1 or 2, got {nu!r}")
    d1 = np.gradient(x, tt, axis=0, edge_order=2)
    return np.gradient(d1, tt, axis=0, edge_order=2)


def spline_derivative(x, t, *, nu: int = 1, k: int = 5) -> np.ndarray:
    """Time derivative of the interpolating B-spline of degree ``k`` through the samples.

    Parameters
    ----------
    x : array_like, shape (N, ...)
        Samples, time on the first axis (unit U); N > k.
    t : float or array_like, shape (N,)
        The sampling interval (s) or the sample times (s).
    nu : int, keyword-only
        Order of the derivative (``nu < k``).
    k : int, keyword-only
        Spline degree (5: quintic, the usual choice for accelerations; 3: cubic).

    Returns
    -------
    numpy.ndarray
        Same shape as ``x``, in U/s^nu.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> spline_derivative(t**3, t, nu=2)[[0, 5, 10]].round(10)
    array([0., 3., 6.])
    """
    x, tt = _time(x, t)
    if not 0 < nu < k:
        raise InputShapeError(f"need 0 < nu < k, got nu={nu!r}, k={k!r}")
    if x.shape[0] <= k:
        raise InputShapeError(f"a degree-{k} spline needs more than {k} samples, got {x.shape[0]}")
    return make_interp_spline(tt, x, k=k, axis=0).derivative(nu)(tt)


def differentiate(x, t, *, method: str = "central", k: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives of ``x`` by a named method (see the module docstring).

    Parameters
    ----------
    x : array_like, shape (N, ...)
        Samples, time on the first axis.
    t : float or array_like, shape (N,)
        The sampling interval (s) or the sample times (s).
    method : {"central", "spline"}, keyword-only
    k : int, keyword-only
        Spline degree, for ``method="spline"``.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``dx/dt`` and ``d2x/dt2``, each shaped like ``x``.

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0, 201)
    >>> d1, d2 = differentiate(np.sin(t), t, method="spline")
    >>> bool(np.allclose(d1, np.cos(t), atol=1e-8)), bool(np.allclose(d2, -np.sin(t), atol=1e-6))
    (True, True)
    """
    if method == "central":
        return central_difference(x, t, nu=1), central_difference(x, t, nu=2)
    if method == "spline":
        return spline_derivative(x, t, nu=1, k=k), spline_derivative(x, t, nu=2, k=k)
    raise InputShapeError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
