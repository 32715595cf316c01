"""The prescribed gait of the synthetic lab: pelvis path, rolling feet, leg kinematics (ISB axes, SI).

Steps 1-3 of :mod:`gaitdyn.datasets.synthetic`: :class:`Gait` holds the pelvis harmonics and the
feet's rockers and swing; :func:`kinematics` turns them into band-limited ``q``, ``v``, ``a`` of
``body7``. The constants below are the design of that gait.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from scipy.optimize import brentq

from gaitdyn.conventions import GRAVITY
from gaitdyn.errors import ModelError

SIDES = ("r", "l")
JOINTS = ("hip", "knee", "ankle")
JOINT_ORDER = tuple(f"{j}_{s}" for s in SIDES for j in JOINTS)
#: Gait-cycle fractions: foot flat (end of the heel rocker), heel rise, toe-off.
FOOT_FLAT, HEEL_RISE, TOE_OFF = 0.09, 0.36, 0.62
#: Foot (sole) angle from the floor at heel strike and toe-off, deg (toes up +).
HEEL_STRIKE_DEG, TOE_OFF_DEG = 15.0, -48.0
#: Foot rotation rate at toe-off, as a multiple of the toe rocker's mean rate.
TOE_OFF_RATE = 0.75
#: Foot rotation rate at heel strike, as a multiple of the heel rocker's mean rate.
HEEL_STRIKE_RATE = 1.0
#: Pelvis vertical oscillation amplitude (m) and fore-aft acceleration amplitude (body weights).
VERTICAL_AMP, FORE_AFT_BW = 0.022, 0.08
#: Phase of the fore-aft oscillation (step cycles after heel strike).
PHASE_X = 0.01
#: Largest hip-ankle distance over the stride (terminal swing), as a fraction of thigh + shank.
MAX_REACH = 0.985
#: Step-frequency harmonics of the pelvis path.
HARMONICS = 3
#: Bound on each pelvis harmonic coefficient in the fit, m.
PELVIS_SWAY = 0.05
#: Tolerance of the fit's total vertical force on its target, body weights.
FY_TOL = 0.02
#: Band of the kinematics (Hz): the stride harmonics below it are kept.
KINEMATIC_BAND_HZ = 5.5
#: Top of the pelvis's momentum-smoothing harmonics (Hz), see :func:`kinematics`.
SMOOTH_MOMENTUM_HZ = 25.0
#: Weights of the contact refinement: contact-point error (m) against joint-angle change (rad).
CONTACT_TOL, ANGLE_TOL = 0.0005, math.radians(1.0)
#: HAT angle (deg, + = leaning back): mean and amplitude of a step-frequency oscillation.
TRUNK_MEAN_DEG, TRUNK_AMP_DEG = -2.0, 1.0
#: How far (m) a centre of pressure may leave its foot (heel to toe tip) before the gait is refused.
COP_MARGIN = 0.03
#: Swing-ankle clearance bump height (m).
CLEARANCE = 0.045


def _hermite5(u, y0, d0, dd0, y1, d1, dd1):
    """Quintic Hermite on u in [0, 1] with value, first and second derivative (per unit u) at both ends.

    The arguments broadcast (scalars or arrays of points' coordinates along the last axis with
    ``u[..., None]``).
    """
    u2, u3 = u * u, u * u * u
    u4, u5 = u3 * u, u3 * u2
    return (y0 * (1 - 10 * u3 + 15 * u4 - 6 * u5) + d0 * (u - 6 * u3 + 8 * u4 - 3 * u5)
            + dd0 * 0.5 * (u2 - 3 * u3 + 3 * u4 - u5) + dd1 * 0.5 * (u3 - 2 * u4 + u5)
            + d1 * (-4 * u3 + 7 * u4 - 3 * u5) + y1 * (10 * u3 - 15 * u4 + 6 * u5))


def _rot(phi):
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


class Gait:
    """Prescribed pelvis and feet for one subject and gait (all times in s, lengths in m)."""

    def __init__(self, segs, hip_half, speed, cadence, t_hs0):
        self.l1, self.l2 = segs["thigh"].length, segs["shank"].length
        foot = segs["foot"]
        self.lf, self.xa, self.ha = foot.length, foot.ankle_from_heel, foot.ankle_height
        self.speed, self.f = speed, cadence / 60.0
        self.period = 2.0 / self.f
        self.step = speed / self.f
        self.t_hs0 = t_hs0  # first right heel strike
        self.half = hip_half
        w = 2 * math.pi * self.f
        ax = FORE_AFT_BW * GRAVITY / w**2
        cx, sx = math.cos(2 * math.pi * PHASE_X), math.sin(2 * math.pi * PHASE_X)
        psi_ds = 0.5 * (TOE_OFF - 0.5) / 0.5  # middle of double support, step cycles
        cy, sy = math.cos(2 * math.pi * psi_ds), math.sin(2 * math.pi * psi_ds)
        #: (sin, cos) coefficients of the step-frequency harmonics 1..HARMONICS, m
        self.cx = np.zeros((HARMONICS, 2))
        self.cy = np.zeros((HARMONICS, 2))
        self.cx[0] = ax * cx, -ax * sx
        self.cy[0] = -VERTICAL_AMP * sy, -VERTICAL_AMP * cy
        self.y0 = 1.0
        self.e = 0.0
        self._solve_geometry()

    # pelvis ---------------------------------------------------------------------------------
    def pelvis(self, t):
        """x, y, theta and their first and second time derivatives (arrays of shape (3, n))."""
        t = np.asarray(t, float)
        w = 2 * math.pi * self.f
        ph = w * (t - self.t_hs0)
        kk = np.arange(1, HARMONICS + 1)[:, None]
        sn, cs = np.sin(kk * ph), np.cos(kk * ph)
        out = []
        for c in (self.cx, self.cy):
            a, b = c[:, :1], c[:, 1:]
            out.append(((a * sn + b * cs).sum(0), (kk * w * (a * cs - b * sn)).sum(0),
                        (-((kk * w) ** 2) * (a * sn + b * cs)).sum(0)))
        (x, xd, xdd), (y, yd, ydd) = out
        amp_t = math.radians(TRUNK_AMP_DEG)
        pos = np.stack([self.speed * t + x, self.y0 + y, math.radians(TRUNK_MEAN_DEG) + amp_t * np.sin(ph)])
        vel = np.stack([self.speed + xd, yd, amp_t * w * np.cos(ph)])
        acc = np.stack([xdd, ydd, -amp_t * w**2 * np.sin(ph)])
        return pos, vel, acc

    # feet -----------------------------------------------------------------------------------
    def strike_time(self, side, k):
        return self.t_hs0 + (np.asarray(k, float) + (0.5 if side == "l" else 0.0)) * self.period

    def heel_place(self, side, k):
        """Heel position on the floor at strike k: ``e`` ahead of where the mean pelvis path is then."""
        return self.speed * np.atleast_1d(self.strike_time(side, k)) + self.e

    def _stance_pose(self, xh, p):
        """Ankle (x, y) and foot angle of a stance foot whose heel landed at xh, phase p."""
        p = np.asarray(p, float)
        w = np.clip(p / FOOT_FLAT, 0.0, 1.0)
        u = np.clip((p - HEEL_RISE) / (TOE_OFF - HEEL_RISE), 0.0, 1.0)
        phi_hs, phi_to = math.radians(HEEL_STRIKE_DEG), math.radians(TOE_OFF_DEG)
        phi = (_hermite5(w, phi_hs, -HEEL_STRIKE_RATE * phi_hs, 0, 0, 0, 0)
               + _hermite5(u, 0, 0, 0, phi_to, TOE_OFF_RATE * phi_to, 0))
        R = _rot(phi)
        heel_piv = np.stack([np.full_like(p, xh), np.zeros_like(p)], -1)
        toe_piv = heel_piv + [self.lf, 0.0]
        from_heel = heel_piv + R @ np.array([self.xa, self.ha])
        from_toe = toe_piv + R @ np.array([self.xa - self.lf, self.ha])
        ankle = np.where((p < HEEL_RISE)[:, None], from_heel, from_toe)
        return ankle, phi

    def _pivot_state(self, strike):
        """Ankle offset from the pivot (heel at strike, toe at toe-off), its first and second
        phase derivatives, the foot angle and its rate (per unit of cycle phase)."""
        if strike:
            phi = math.radians(HEEL_STRIKE_DEG)
            dphi, r0 = -HEEL_STRIKE_RATE * phi / FOOT_FLAT, np.array([self.xa, self.ha])
        else:
            phi = math.radians(TOE_OFF_DEG)
            dphi, r0 = TOE_OFF_RATE * phi / (TOE_OFF - HEEL_RISE), np.array([self.xa - self.lf, self.ha])
        r = _rot(phi) @ r0
        return r, dphi * np.array([-r[1], r[0]]), -dphi**2 * r, phi, dphi

    def foot(self, side, t):
        """Ankle position (n, 2), foot angle (n,), stance flag, stance phase and heel place.

        The swing is a quintic Hermite in ankle position and foot angle from the toe-off state
        (position, rate and acceleration of the rotation about the toe) to the next heel strike
        (at rest), plus a clearance bump ``64 h u^3 (1 - u)^3``: the foot's path is C2 throughout.
        """
        t = np.asarray(t, float)
        u = (t - self.strike_time(side, 0)) / self.period
        k = np.floor(u).astype(int)
        p = u - k
        xh = self.heel_place(side, k)
        stance = p < TOE_OFF
        a_st, f_st = self._stance_pose(xh, np.where(stance, p, 0.0))
        xh_next = self.heel_place(side, k + 1)
        r0, dr0, ddr0, f0, df0 = self._pivot_state(strike=False)
        r1, dr1, ddr1, f1, df1 = self._pivot_state(strike=True)
        a0 = np.stack([xh + self.lf, np.zeros_like(xh)], -1) + r0
        a1 = np.stack([xh_next, np.zeros_like(xh)], -1) + r1
        span = 1 - TOE_OFF
        w = np.clip((p - TOE_OFF) / span, 0, 1)
        a_sw = _hermite5(w[:, None], a0, dr0 * span, ddr0 * span**2, a1, dr1 * span, ddr1 * span**2)
        a_sw[:, 1] += 64 * CLEARANCE * w**3 * (1 - w) ** 3
        f_sw = _hermite5(w, f0, df0 * span, 0.0, f1, df1 * span, 0.0)
        ankle = np.where(stance[:, None], a_st, a_sw)
        phi = np.where(stance, f_st, f_sw)
        return ankle, phi, stance, p, xh

    # geometry -------------------------------------------------------------------------------
    def _reach(self, e, y0):
        self.e, self.y0 = e, y0
        t_hs = self.strike_time("r", 0)
        t_to = t_hs + TOE_OFF * self.period
        out = []
        for t, p in ((t_hs, 0.0), (t_to, TOE_OFF)):
            hip = self.pelvis(np.array([t]))[0][:2, 0]
            ankle, _ = self._stance_pose(self.heel_place("r", 0)[0], np.array([p]))
            out.append(np.linalg.norm(ankle[0] - hip) / (self.l1 + self.l2))
        return out

    def _max_reach(self, e, y0):
        self.e, self.y0 = e, y0
        t = self.strike_time("r", 1) + np.linspace(0.0, self.period, 241)
        ankle = self.foot("r", t)[0]
        hip = self.pelvis(t)[0][:2].T
        return np.linalg.norm(ankle - hip, axis=1).max() / (self.l1 + self.l2)

    def _solve_geometry(self):
        def y_for(e):
            return brentq(lambda y: self._max_reach(e, y) - MAX_REACH, 0.3,
                          2.0 * (self.l1 + self.l2), xtol=1e-6)

        def unbalance(e):
            y = y_for(e)
            hs, to = self._reach(e, y)
            return hs - to

        grid = np.linspace(0.0, self.step, 25)  # the heel lands between the hip and a step ahead
        ok = []
        for e in grid:
            try:
                ok.append((e, unbalance(e)))
            except ValueError:  # no pelvis height reaches MAX_REACH with this lead
                continue
        spacing = grid[1] - grid[0]
        pairs = [(a, b) for (a, fa), (b, fb) in zip(ok[:-1], ok[1:], strict=True)
                 if fa < 0 <= fb and b - a < 1.5 * spacing]  # a sign change between grid neighbours
        if not pairs:
            raise ModelError(f"synthetic gait: no heel placement balances the leg's reach at heel strike "
                             f"and toe-off for a {self.step:.2f} m step; change the speed or cadence")
        e = brentq(unbalance, *pairs[0], xtol=1e-6)
        self.y0 = y_for(e)
        self.e = e


def _leg_ik(l1, l2, hip, ankle):
    """Absolute thigh and shank angles (from -Y, CCW +) putting the ankle at ``ankle``."""
    d = ankle - hip
    dist = np.linalg.norm(d, axis=-1)
    if np.any(dist >= l1 + l2) or np.any(dist <= abs(l1 - l2)):
        raise ModelError(
            f"synthetic gait: the ankle is out of the leg's reach (hip-ankle up to "
            f"{dist.max():.3f} m, thigh + shank {l1 + l2:.3f} m); lower the speed or cadence"
        )
    gamma = np.arctan2(d[:, 0], -d[:, 1])
    b1 = np.arccos(np.clip((l1**2 + dist**2 - l2**2) / (2 * l1 * dist), -1, 1))
    b2 = np.arccos(np.clip((l2**2 + dist**2 - l1**2) / (2 * l2 * dist), -1, 1))
    return gamma + b1, gamma - b2


def _refine_contacts(gait, coef, phi, ts, iterations=4):
    """Adjust each leg's band-limited joint angles so that the stance foot keeps its contact.

    Gauss-Newton on the harmonics of hip, knee and ankle (``coef``, updated in place): the
    heel (heel strike to heel rise) and the toe tip (foot flat to toe-off) stay at their
    places on the floor (residuals in units of :data:`CONTACT_TOL`), the angles near their
    design (units of :data:`ANGLE_TOL`). ``phi`` is the harmonic basis at the times ``ts``.
    Each step solves the normal equations: the angle terms' Gram matrix is the same every time.
    """
    gram = phi.T @ phi / ANGLE_TOL**2
    reg = np.kron(np.eye(3), gram)
    th = phi @ coef["theta"]
    hip = np.stack([phi @ coef["x"] + gait.speed * ts, phi @ coef["y"]], -1)
    offsets = {"heel": np.array([-gait.xa, -gait.ha]), "toe": np.array([gait.lf - gait.xa, -gait.ha])}
    for s in SIDES:
        _, _, stance, p, xh = gait.foot(s, ts)
        names = [f"hip_{s}", f"knee_{s}", f"ankle_{s}"]
        design = [coef[nm].copy() for nm in names]
        targets = [("heel", stance & (p < HEEL_RISE), xh), ("toe", stance & (p >= FOOT_FLAT), xh + gait.lf)]
        for _ in range(iterations):
            h, k, an = (phi @ coef[nm] for nm in names)
            a1 = th + h
            a2 = a1 + k
            a3 = a2 + an
            rows, res = [], []
            for point, sel, x_target in targets:
                rr = _rot(a3[sel]) @ offsets[point]
                pos = (hip[sel] + gait.l1 * np.stack([np.sin(a1[sel]), -np.cos(a1[sel])], -1)
                       + gait.l2 * np.stack([np.sin(a2[sel]), -np.cos(a2[sel])], -1) + rr)
                jr = np.stack([-rr[:, 1], rr[:, 0]], -1)
                d2 = gait.l2 * np.stack([np.cos(a2[sel]), np.sin(a2[sel])], -1) + jr
                d1 = gait.l1 * np.stack([np.cos(a1[sel]), np.sin(a1[sel])], -1) + d2
                for axis in (0, 1):
                    rows.append(np.concatenate([(d[:, axis:axis + 1] * phi[sel]) for d in (d1, d2, jr)], 1))
                    err = pos[:, axis] - (x_target[sel] if axis == 0 else 0.0)
                    res.append(err)
            jac = np.concatenate(rows) / CONTACT_TOL
            r = np.concatenate(res) / CONTACT_TOL
            drift = np.concatenate([coef[nm] - d for nm, d in zip(names, design, strict=True)])
            step = np.linalg.solve(jac.T @ jac + reg, -(jac.T @ r + reg @ drift))
            for j, nm in enumerate(names):
                coef[nm] = coef[nm] + step[j * phi.shape[1]:(j + 1) * phi.shape[1]]


def kinematics(gait, model, data, t):
    """q, v, a of ``body7`` at the times ``t``, band-limited to :data:`KINEMATIC_BAND_HZ`.

    The design (pelvis from ``gait.pelvis``, each leg reaching its foot by planar IK) is sampled
    over one stride, each coordinate (the pelvis's fore-aft position less ``speed * t``) is
    expanded in stride harmonics, and the harmonics up to the band are summed with their
    analytic derivatives. The joint angles' nonlinear map to the segments' positions puts
    harmonics above the band into the whole-body fore-aft momentum, whose rate, acting at the
    height of the centre of mass, would shake the centre of pressure by centimetres. The pelvis
    gets the fore-aft translation (harmonics from :data:`KINEMATIC_BAND_HZ` to
    :data:`SMOOTH_MOMENTUM_HZ`, a fraction of a millimetre) whose ``M x''`` cancels them: the
    whole body translates rigidly with it, so the total fore-aft force loses exactly those
    harmonics.
    Also returns each foot's ``(stance flag, stance phase, heel place)``.
    """
    m = 512
    ts = gait.t_hs0 + np.arange(m) * (gait.period / m)
    (x, y, th), _, _ = gait.pelvis(ts)
    hip = np.stack([x, y], -1)
    design = {"x": x - gait.speed * ts, "y": y, "theta": th}
    for s in SIDES:
        ankle, phi = gait.foot(s, ts)[:2]
        a_t, a_s = _leg_ik(gait.l1, gait.l2, hip, ankle)
        design.update({f"hip_{s}": a_t - th, f"knee_{s}": a_s - a_t, f"ankle_{s}": phi - a_s})
    k_max = int(KINEMATIC_BAND_HZ * gait.period)
    k_all = int(SMOOTH_MOMENTUM_HZ * gait.period)
    w = 2 * math.pi / gait.period * np.arange(k_all + 1)
    low = {}  # harmonics 0..k_max: [re_0..re_k, im_1..im_k], sig = sum re cos(w t) - im sin(w t)
    for name, sig in design.items():
        c = np.fft.rfft(sig)[: k_max + 1] / m
        c[1:] *= 2
        low[name] = np.concatenate([c.real, c.imag[1:]])

    def basis(tt, order, k):
        """(cos, sin) parts of the order-th time derivative of harmonics 0..k at ``tt``."""
        arg = np.outer(np.asarray(tt, float) - gait.t_hs0, w[: k + 1])
        cs, sn, wk = np.cos(arg), np.sin(arg), w[: k + 1]
        return [(cs, -sn), (-sn * wk, -cs * wk), (-cs * wk**2, sn * wk**2)][order]

    cs0, sn0 = basis(ts, 0, k_max)
    _refine_contacts(gait, low, np.concatenate([cs0, sn0[:, 1:]], axis=1), ts)
    spectra = {}
    for name, z in low.items():
        c = np.zeros(k_all + 1, complex)
        c[: k_max + 1] = z[: k_max + 1]
        c[1: k_max + 1] += 1j * z[k_max + 1:]
        spectra[name] = c

    def state(tt):
        b = [basis(tt, k, k_all) for k in range(3)]
        series = {name: tuple(bc @ c.real + bs @ c.imag for bc, bs in b) for name, c in spectra.items()}
        return _assemble(gait, model, series, tt)

    q, v, a = state(ts)
    fx = np.fft.rfft(total_wrench(model, data, q, v, a)[:, 0])[: k_all + 1] / m
    mass = sum(inertia.mass for inertia in model.inertias)
    spectra["x"][k_max + 1:] = 2 * fx[k_max + 1:] / (mass * w[k_max + 1:] ** 2)  # M x'' = -Fx there
    q, v, a = state(t)
    feet = {s: gait.foot(s, t)[2:] for s in SIDES}
    return q, v, a, feet


def _assemble(gait, model, series, t):
    """Pinocchio ``q``, ``v``, ``a`` from each coordinate's (value, rate, acceleration) series."""
    n = len(t)
    q, v, a = np.zeros((n, model.nq)), np.zeros((n, model.nv)), np.zeros((n, model.nv))
    (x, xd, xdd), (y, yd, ydd), (th, thd, thdd) = series["x"], series["y"], series["theta"]
    x, xd = x + gait.speed * np.asarray(t, float), xd + gait.speed
    c, sn = np.cos(th), np.sin(th)
    q[:, 0], q[:, 1], q[:, 2], q[:, 3] = x, y, c, sn
    # root velocity in the root frame and its time derivative
    v[:, 0] = c * xd + sn * yd
    v[:, 1] = -sn * xd + c * yd
    v[:, 2] = thd
    a[:, 0] = c * xdd + sn * ydd + thd * (-sn * xd + c * yd)
    a[:, 1] = -sn * xdd + c * ydd + thd * (-c * xd - sn * yd)
    a[:, 2] = thdd
    for nm in JOINT_ORDER:
        joint = model.joints[model.getJointId(nm)]
        q[:, joint.idx_q], v[:, joint.idx_v], a[:, joint.idx_v] = series[nm]
    return q, v, a


def total_wrench(model, data, q, v, a):
    """Total external wrench ``[Fx, Fy, Mz]`` (world axes, moment about the origin) per frame."""
    total = np.zeros((q.shape[0], 3))
    for i in range(q.shape[0]):
        tr = pin.rnea(model, data, q[i], v[i], a[i])[:3]  # root frame: Fx, Fy, Mz at the root
        fxw = q[i, 2] * tr[0] - q[i, 3] * tr[1]
        fyw = q[i, 3] * tr[0] + q[i, 2] * tr[1]
        total[i] = (fxw, fyw, tr[2] + q[i, 0] * fyw - q[i, 1] * fxw)
    return total
