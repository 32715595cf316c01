"""Sagittal joint-angle and foot-pitch patterns of normal adult walking, as smooth periodic curves.

Phase ``p`` runs from 0 (the side's heel strike) to 1 (its next heel strike); toe-off is at
:data:`TOE_OFF` = 0.62 and the contralateral heel strike at 0.5.

Sources
    ``hip`` (thigh relative to the HAT, flexion +) and ``knee`` (clinical flexion +) are
    6-harmonic Fourier series fitted by gaitdyn (least squares, residual < 0.4 deg) to key points
    read off the mean curves of normal adults at natural cadence in Winter D.A. (1991), *The
    Biomechanics and Motor Control of Human Gait*, 2nd ed., Waterloo Press (Fig. 2.x sagittal
    angles; also Winter 2009, *Biomechanics and Motor Control of Human Movement*, 4th ed., App. A).
    The hip curve is the thigh angle from an upright trunk: the clinical hip angle less the
    ~8-10 deg anterior pelvic tilt. The key points are approximate (read from the published
    curves), not the published numbers themselves.

    The foot's absolute pitch (sole angle from the floor, toe up +) is a C2 quintic Hermite
    spline through key points of Winter's foot-segment angle: heel rocker from +16 deg at heel
    strike to foot flat at 8 %, flat to heel rise at 34 %, toe-down to -50 deg at toe-off and a
    minimum of -56 deg in early swing. The ankle angle is what makes the foot follow that pitch
    (``ankle = pitch - theta_HAT - hip - knee``); :func:`ankle_dorsiflexion` reports it.
"""

from __future__ import annotations

import numpy as np

#: Toe-off as a fraction of the gait cycle (stance 62 %).
TOE_OFF = 0.62
#: Foot flat (end of the heel rocker) and heel rise, as fractions of the cycle.
FOOT_FLAT, HEEL_RISE = 0.08, 0.34

#: Thigh angle relative to the HAT (deg): a0 and (a_k, b_k) of a0 + sum a_k cos(2 pi k p) + b_k sin(2 pi k p).
HIP_FOURIER = (9.063, ((16.938, -1.502), (-2.591, -2.586), (-0.632, 0.981), (-0.175, -0.072),
                       (-0.215, 0.242), (-0.237, -0.038)))
#: Clinical knee flexion (deg), same form.
KNEE_FLEXION_FOURIER = (24.071, ((-1.796, -21.881), (-14.025, 5.857), (-2.024, 3.071), (-0.94, 0.916),
                                 (-0.305, 0.251), (-0.01, 0.203)))
#: HAT (trunk) absolute angle (deg, + = leaning back): a mean forward lean with a small
#: twice-per-stride oscillation (Thorstensson et al. 1984: 2-4 deg range).
TRUNK_MEAN_DEG, TRUNK_AMP_DEG = -3.0, 1.0

#: Foot pitch key points: (phase, pitch deg, slope deg per cycle or None for a centred difference).
FOOT_PITCH_KNOTS = (
    (0.00, 16.0, None),
    (FOOT_FLAT, 0.0, 0.0),
    (HEEL_RISE, 0.0, 0.0),
    (0.50, -16.0, None),
    (TOE_OFF, -50.0, None),
    (0.68, -56.0, 0.0),
    (0.85, -4.0, None),
    (0.95, 18.0, 0.0),
)


def fourier(coeffs, p, *, scale: float = 1.0):
    """A Fourier series in degrees and its phase derivatives, returned in radians.

    Parameters
    ----------
    coeffs : tuple
        ``(a0, ((a1, b1), (a2, b2), ...))`` in degrees.
    p : array_like
        Phase (cycles).
    scale : float, keyword-only
        Multiplies the oscillating part (not ``a0``).

    Returns
    -------
    tuple of ndarray
        Value (rad), first and second derivatives with respect to phase (rad/cycle, rad/cycle^2).

    Examples
    --------
    >>> y, dy, ddy = fourier((10.0, ((5.0, 0.0),)), [0.0, 0.5])
    >>> np.round(np.degrees(y), 6)
    array([15.,  5.])
    """
    p = np.asarray(p, dtype=float)
    a0, harmonics = coeffs
    y, dy, ddy = np.full_like(p, a0), np.zeros_like(p), np.zeros_like(p)
    for k, (a, b) in enumerate(harmonics, start=1):
        w = 2 * np.pi * k
        c, s = np.cos(w * p), np.sin(w * p)
        y += scale * (a * c + b * s)
        dy += scale * w * (-a * s + b * c)
        ddy += -scale * w * w * (a * c + b * s)
    return np.radians(y), np.radians(dy), np.radians(ddy)


_H = (  # quintic Hermite basis with zero end curvature, coefficients of t^0..t^5
    np.array([1, 0, 0, -10, 15, -6.0]),  # value at 0
    np.array([0, 1, 0, -6, 8, -3.0]),  # slope at 0
    np.array([0, 0, 0, -4, 7, -3.0]),  # slope at 1
    np.array([0, 0, 0, 10, -15, 6.0]),  # value at 1
)


def periodic_quintic(knots, p):
    """A periodic C2 quintic Hermite spline (zero curvature at the knots) and its derivatives.

    Parameters
    ----------
    knots : sequence of (phase, value, slope or None)
        Phases in [0, 1), increasing; a ``None`` slope is the centred difference of the
        neighbouring knots.
    p : array_like
        Phase (cycles).

    Returns
    -------
    tuple of ndarray
        Value, first and second derivatives with respect to phase, in the knots' unit.

    Examples
    --------
    >>> y, dy, _ = periodic_quintic([(0.0, 0.0, 0.0), (0.5, 1.0, 0.0)], [0.0, 0.25, 0.5])
    >>> np.round(y, 6)
    array([0. , 0.5, 1. ])
    """
    ph = np.array([k[0] for k in knots], dtype=float)
    val = np.array([k[1] for k in knots], dtype=float)
    n = len(ph)
    slope = np.empty(n)
    for i, k in enumerate(knots):
        if k[2] is not None:
            slope[i] = k[2]
        else:
            prev_p, next_p = ph[i - 1] - (1.0 if i == 0 else 0.0), ph[(i + 1) % n] + (1.0 if i == n - 1 else 0.0)
            slope[i] = (val[(i + 1) % n] - val[i - 1]) / (next_p - prev_p)
    p = np.mod(np.asarray(p, dtype=float), 1.0)
    i = np.searchsorted(ph, p, side="right") - 1
    j = (i + 1) % n
    h = np.where(j == 0, ph[0] + 1.0, ph[j]) - ph[i]
    t = (p - ph[i]) / h
    coef = (val[i, None] * _H[0] + (h * slope[i])[:, None] * _H[1] + (h * slope[j])[:, None] * _H[2]
            + val[j, None] * _H[3])
    powers = t[:, None] ** np.arange(6)
    d1 = coef[:, 1:] * np.arange(1, 6)
    d2 = d1[:, 1:] * np.arange(1, 5)
    y = np.sum(coef * powers, axis=1)
    dy = np.sum(d1 * powers[:, :5], axis=1) / h
    ddy = np.sum(d2 * powers[:, :4], axis=1) / h**2
    return y, dy, ddy


def foot_pitch(p):
    """The foot's absolute pitch (rad, toe up +) and its phase derivatives.

    Examples
    --------
    >>> y, _, _ = foot_pitch([0.0, 0.2, 0.62])
    >>> np.round(np.degrees(y), 3)
    array([ 16.,   0., -50.])
    """
    y, dy, ddy = periodic_quintic(FOOT_PITCH_KNOTS, p)
    return np.radians(y), np.radians(dy), np.radians(ddy)


def trunk_angle(p):
    """The HAT's absolute angle (rad, + = leaning back) and its phase derivatives (right-side phase).

    Examples
    --------
    >>> y, _, _ = trunk_angle([0.0])
    >>> round(float(np.degrees(y[0])), 3)
    -2.0
    """
    return fourier((TRUNK_MEAN_DEG, ((0.0, 0.0), (TRUNK_AMP_DEG, 0.0))), p)


def smoothstep(x, *, order: int = 5):
    """Smooth 0 -> 1 step on [0, 1] (quintic: C2, cubic: C1) and its derivatives.

    Examples
    --------
    >>> y, _, _ = smoothstep([0.0, 0.5, 1.0])
    >>> y.tolist()
    [0.0, 0.5, 1.0]
    """
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    if order == 3:
        return 3 * x**2 - 2 * x**3, 6 * x - 6 * x**2, 6 - 12 * x
    return 10 * x**3 - 15 * x**4 + 6 * x**5, 30 * x**2 - 60 * x**3 + 30 * x**4, 60 * x - 180 * x**2 + 120 * x**3
