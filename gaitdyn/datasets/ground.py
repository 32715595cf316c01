"""Ground reactions of the prescribed gait and the pelvis fit that makes them plausible (ISB axes, SI).

Steps 1 and 4 of :mod:`gaitdyn.datasets.synthetic`: the total external wrench from Pinocchio's
``rnea`` (:func:`total_wrench`), its split between the feet (:func:`split_grf`), the least-squares
choice of the pelvis harmonics (:func:`fit_pelvis`) and the refusal of a gait whose centre of
pressure leaves its foot (:func:`check_cop`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from gaitdyn.datasets.gait import (
    COP_MARGIN,
    FY_TOL,
    GRAVITY,
    HARMONICS,
    MAX_REACH,
    PELVIS_SWAY,
    SIDES,
    TOE_OFF,
    VERTICAL_AMP,
    kinematics,
    total_wrench,
)
from gaitdyn.dynamics.batch import center_of_mass
from gaitdyn.errors import ModelError


def fit_pelvis(gait, model, data, mass, n=200):
    """Choose the pelvis path so that the centre of pressure rolls along the feet.

    Least squares over one stride (``n`` samples) in the pelvis's fore-aft harmonics, its
    vertical harmonics, ``y0`` and ``e`` (the heel's lead on the mean pelvis path at heel
    strike). Residuals: the CoP shift of :func:`split_grf` (1 cm), the largest hip-ankle distance
    over thigh + shank minus :data:`MAX_REACH` (3.3e-4), and the total vertical force minus
    its step-frequency target (:data:`FY_TOL` body weights, so that it keeps its two-hump
    shape). Bounded (module docstring, step 1). Updates ``gait``.
    """
    k_h = HARMONICS
    t = gait.t_hs0 + np.arange(n) * (gait.period / n)
    weight = mass * GRAVITY
    w = 2 * math.pi * gait.f
    psi_ds = 0.5 * (TOE_OFF - 0.5) / 0.5
    target = weight * (1 + VERTICAL_AMP * w**2 / GRAVITY * np.cos(w * (t - gait.t_hs0) - 2 * math.pi * psi_ds))

    def unpack(z):
        gait.cx, gait.cy = z[:2 * k_h].reshape(k_h, 2), z[2 * k_h:4 * k_h].reshape(k_h, 2)
        gait.y0, gait.e = z[-2], z[-1]

    def residuals(z):
        unpack(z)
        (px, py, _), _, _ = gait.pelvis(t)
        hip = np.stack([px, py], -1)
        reach = max(np.linalg.norm(gait.foot(s, t)[0] - hip, axis=1).max() for s in SIDES) / (gait.l1 + gait.l2)
        try:
            q, v, a, feet = kinematics(gait, model, data, t)
        except ModelError:
            return np.full(2 * n + 1, 1e3)
        total = total_wrench(model, data, q, v, a)
        shift = split_grf(gait, model, q, total, feet)[3]
        return np.concatenate([shift / 0.01, [(reach - MAX_REACH) / 3.3e-4],
                               (total[:, 1] - target) / (FY_TOL * weight)])

    z0 = np.concatenate([gait.cx.ravel(), gait.cy.ravel(), [gait.y0, gait.e]])
    # keep the search among walking gaits: pelvis oscillations of centimetres, its height within
    # a few centimetres of the design, the heel landing ahead of the pelvis but within a step
    lo = np.concatenate([np.full(4 * k_h, -PELVIS_SWAY), [gait.y0 - 0.08, 0.0]])
    hi = np.concatenate([np.full(4 * k_h, PELVIS_SWAY), [gait.y0 + 0.05, gait.step]])
    sol = least_squares(residuals, np.clip(z0, lo, hi), bounds=(lo, hi), x_scale=0.01, diff_step=1e-4,
                        max_nfev=200)
    unpack(sol.x)
    return sol


def split_grf(gait, model, q, total, feet):
    """Share the total wrench between the feet (module docstring, step 4).

    Returns ``lam``, ``grf``, ``cop`` (z = 0) per foot, the CoP ``shift`` common to both feet
    (m) and the fore-aft ``rest`` (N) that the CoM-pointing forces leave of the total.
    """
    n = q.shape[0]
    lam, xnom = {}, {}
    ds = TOE_OFF - 0.5
    for s in SIDES:
        _, p, xh = feet[s]
        up = 0.5 - 0.5 * np.cos(math.pi * np.clip(p / ds, 0.0, 1.0))
        down = 1 - (0.5 - 0.5 * np.cos(math.pi * np.clip((p - 0.5) / ds, 0.0, 1.0)))
        lam[s] = np.where(p < ds, up, np.where(p < 0.5, 1.0, np.where(p < TOE_OFF, down, 0.0)))
        xnom[s] = xh + gait.lf * np.clip(p / TOE_OFF, 0, 1)
    fy = total[:, 1]
    shift = (total[:, 2] - sum(lam[s] * fy * xnom[s] for s in SIDES)) / fy
    # fore-aft: each foot's force points from its CoP towards the whole-body CoM, and the part of
    # the total that this leaves is shared like the vertical force
    com = center_of_mass(model, q).position
    xc = {s: xnom[s] + shift for s in SIDES}
    toward = {s: lam[s] * fy * (com[:, 0] - xc[s]) / com[:, 1] for s in SIDES}
    rest = total[:, 0] - sum(toward.values())
    grf, cop = {}, {}
    for s in SIDES:
        grf[s] = np.stack([toward[s] + lam[s] * rest, lam[s] * fy, np.zeros(n)], -1)
        cop[s] = np.stack([np.where(lam[s] > 0, xc[s], np.nan), np.zeros(n), np.zeros(n)], -1)
    return lam, grf, cop, shift, rest


def check_cop(gait, cop, feet, speed, cadence):
    """Raise when the fitted gait puts a centre of pressure off its foot (beyond :data:`COP_MARGIN`)."""
    for s in SIDES:
        _, p, xh = feet[s]
        x = cop[s][:, 0]
        loaded = np.isfinite(x)
        off = np.maximum(xh - x, x - (xh + gait.lf))[loaded]
        if off.size and off.max() > COP_MARGIN:
            i = np.flatnonzero(loaded)[np.argmax(off)]
            raise ModelError(
                f"synthetic gait: at {speed} m/s and {cadence} steps/min the whole-body dynamics put "
                f"the {s} foot's centre of pressure {100 * off.max():.1f} cm off the foot at "
                f"{100 * p[i]:.0f} % of its cycle; the generator is tuned near the defaults "
                f"(1.2 m/s, 100 steps/min)")
