"""A synthetic gait lab: a physically consistent walking trial of a ``body7`` subject.

How the trial is made (ISB world: X forward, Y up, Z to the right; SI units)

1. *Pelvis path.* The mid-hip point (the root of ``body7``) moves at the mean speed ``v`` plus
   fore-aft and vertical oscillations in the first :data:`HARMONICS` harmonics of the step
   frequency ``f = cadence / 60`` (``x = v t + sum_k a_k sin(2 pi k psi) + b_k cos(2 pi k psi)``,
   ``y`` alike about ``y0``, ``psi = f (t - t_hs)``). The design starts from one fore-aft
   harmonic of :data:`FORE_AFT_BW` body weights and a vertical one of :data:`VERTICAL_AMP`,
   lowest in mid double support; the HAT leans :data:`TRUNK_MEAN_DEG` forward with a
   :data:`TRUNK_AMP_DEG` oscillation. :func:`_fit_pelvis` then chooses the harmonics, ``y0`` and
   the heel's lead ``e`` on the mean pelvis path by least squares over one stride: the centre
   of pressure must roll from heel to toe (step 4's common CoP shift, 1 cm), the total vertical
   force must follow ``m g (1 + A_y (2 pi f)^2 / g cos(...))`` (:data:`FY_TOL` body weights),
   and the largest hip-ankle distance is :data:`MAX_REACH` x (thigh + shank); each coefficient
   stays within :data:`PELVIS_SWAY`, ``y0`` within -8/+5 cm of the design.
2. *Feet.* Each stance foot rolls without slipping: it lands with its sole at
   :data:`HEEL_STRIKE_DEG` (toes up), already turning toes-down at :data:`HEEL_STRIKE_RATE` x
   the heel rocker's mean rate, rotates about its heel point (``heel_s``) to flat at
   :data:`FOOT_FLAT` of the cycle, lies flat, then from :data:`HEEL_RISE` rotates about its toe
   tip (``toe_s``) to :data:`TOE_OFF_DEG` at toe-off (:data:`TOE_OFF`), still turning at
   :data:`TOE_OFF_RATE` x the toe rocker's mean rate. Each rotation is a quintic Hermite. The
   swing is a quintic Hermite in ankle position and foot angle from the toe-off state
   (position, rate, acceleration) to the heel-strike state, plus a clearance bump
   ``64 h u^3 (1 - u)^3``: the foot's path is C2 throughout.
3. *Joint angles* by planar two-link inverse kinematics of each leg (knee flexed backwards), the
   ankle angle the one that gives the prescribed foot angle, over one stride. Every coordinate
   is then band-limited: expanded in stride harmonics, only those below
   :data:`KINEMATIC_BAND_HZ` kept (human walking kinematics have almost all their power below
   6 Hz; Winter 2009, ch. 2), and the leg's harmonics are adjusted by Gauss-Newton so that the
   stance heel and toe stay where they landed (:func:`_refine_contacts`; ~1 mm). The joint
   angles' nonlinear map to the segments' positions still puts harmonics above the band into
   the whole-body fore-aft momentum; the pelvis gets the sub-millimetre fore-aft translation
   that cancels them (:func:`_kinematics`), so that the centre of pressure, which the fore-aft
   force moves through its moment at the height of the centre of mass, stays smooth. ``q``,
   ``v`` and ``a`` are the sums of the harmonics and their analytic derivatives on the 1 kHz
   grid. A gait whose dynamics put a centre of pressure more than :data:`COP_MARGIN` off its
   foot is refused (:class:`~gaitdyn.errors.ModelError`).
4. *Ground reaction.* The total external wrench is the root (floating-base) part of
   ``pin.rnea(q, v, a)`` (the rate of change of momentum minus gravity). Split rule: each foot
   carries the fraction ``lambda_s`` of the vertical force, a half-cosine ramp from the
   trailing to the leading foot between a heel strike and the contralateral toe-off
   (``lambda_r + lambda_l = 1``); its fore-aft force is that of a force pointing from its CoP to
   the whole-body CoM, ``F_y,s (x_com - x_cop,s) / y_com``, plus the share ``lambda_s`` of what
   the two such forces leave of the total (so the leading foot brakes while the trailing one
   pushes, and the sum is exact). Centre of pressure rule: on the floor (y = 0), each foot's CoP is
   its nominal point ``x_heel_strike + foot_length * p / TOE_OFF`` (heel at heel strike, toe tip at
   toe-off) plus one shift common to both feet that closes the moment balance; in single
   support this is the unique CoP ``x = M_z / F_y`` (moment about the floor origin). Free moments
   are zero (planar).
5. *Ground truth.* Joint moments are ``pin.rnea(q, v, a, fext)`` with each foot's GRF applied at
   its CoP (``fext`` in the foot joint's local frame); the root part of that (the residual, ~0)
   is kept as :attr:`SyntheticTrial.residual`.
6. *Markers*: a Plug-in-Gait set on the model (pelvis markers placed so that the Harrington
   regression returns the model's hip joint centres; knee, ankle markers laterally from ``kjc_s``,
   ``ajc_s``; heel and toe markers at ``heel_s``, ``toe_s``; shoulders on each side of ``sjc``),
   with Gaussian noise, sampled at the point rate.
7. *Lab file.* The C3D is Z-up: ``lab X = ISB X``, ``lab Y = -ISB Z``, ``lab Z = ISB Y``
   (:func:`isb_to_lab`). A walkway of Type-2 plates, one under each complete foot strike in the
   trial (one foot per plate), top surface at lab z = 0, plate axes x = lab X, y = -lab Y,
   z = down (AMTI), transducer origin :data:`PLATE_DEPTH` below the surface centre
   (FORCE_PLATFORM:ORIGIN = (0, 0, -depth): from the transducer to the surface, plate axes).
   Channels per plate Fx, Fy, Fz (N) and Mx, My, Mz (N·mm): the force ON the plate and its moment
   about the transducer origin, in plate axes, at the analog rate.

Sign conventions: joint angles as in :mod:`gaitdyn.models.subject` (hip flexion +, knee
extension +, ankle dorsiflexion +); joint moments are Pinocchio's ``tau``: the moment of the
proximal on the distal segment about +Z (counter-clockwise seen from the right), so ``hip`` + is
a flexor, ``knee`` + an extensor and ``ankle`` + a dorsiflexor moment. The GRF is the force ON the
subject.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.optimize import brentq, least_squares

from gaitdyn.anthropometry.scaling import segment_parameters
from gaitdyn.conventions import GRAVITY
from gaitdyn.dynamics.batch import center_of_mass
from gaitdyn.errors import InputShapeError, ModelError
from gaitdyn.models.loading import load
from gaitdyn.models.subject import body7

__all__ = ["SyntheticTrial", "generate_trial", "write_trial", "isb_to_lab", "lab_to_isb_matrix"]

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
#: Top of the pelvis's momentum-smoothing harmonics (Hz), see :func:`_kinematics`.
SMOOTH_MOMENTUM_HZ = 25.0
#: Weights of the contact refinement: contact-point error (m) against joint-angle change (rad).
CONTACT_TOL, ANGLE_TOL = 0.0005, math.radians(1.0)
#: HAT angle (deg, + = leaning back): mean and amplitude of a step-frequency oscillation.
TRUNK_MEAN_DEG, TRUNK_AMP_DEG = -2.0, 1.0
#: How far (m) a centre of pressure may leave its foot (heel to toe tip) before the gait is refused.
COP_MARGIN = 0.03
#: Swing-ankle clearance bump height (m).
CLEARANCE = 0.045
#: Plate size (m, along X and across) and transducer depth below the surface (m).
PLATE_LENGTH, PLATE_WIDTH, PLATE_DEPTH = 0.60, 0.40, 0.040
#: Rotation taking ISB vectors to the Z-up lab: ``v_lab = ISB_TO_LAB @ v_isb``.
ISB_TO_LAB = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_PLATE_CHANNELS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


def isb_to_lab(xyz):
    """ISB coordinates (X forward, Y up, Z right) to the Z-up lab of the C3D file.

    Parameters
    ----------
    xyz : array_like, shape (..., 3)
        Points or vectors in ISB axes (any unit).

    Returns
    -------
    ndarray, shape (..., 3)
        ``(X, -Z, Y)``: lab X forward, lab Y to the left, lab Z up.

    Examples
    --------
    >>> isb_to_lab([1.0, 2.0, 3.0])
    array([ 1., -3.,  2.])
    """
    return np.asarray(xyz, dtype=float) @ ISB_TO_LAB.T


def lab_to_isb_matrix() -> np.ndarray:
    """The rotation ``R`` with ``v_isb = R @ v_lab`` for the files :func:`write_trial` writes.

    Examples
    --------
    >>> lab_to_isb_matrix() @ isb_to_lab([1.0, 2.0, 3.0])
    array([1., 2., 3.])
    """
    return ISB_TO_LAB.T.copy()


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


@dataclass
class SyntheticTrial:
    """A synthetic walking trial and its ground truth (ISB axes, SI units).

    Attributes
    ----------
    time : ndarray, shape (N,)
        Point (marker) frame times, s (``i / rate``).
    q, v, a : ndarray, shape (N, nq), (N, nv), (N, nv)
        Pinocchio configuration, velocity and acceleration of ``body7`` (model order, see
        ``q_names``); root ``[x, y, cos theta, sin theta]``, root velocity in the root frame.
    q_names, v_names : list of str
    joint_names : list of str
        ``hip_r, knee_r, ankle_r, hip_l, knee_l, ankle_l``.
    joint_angles : ndarray, shape (N, 6)
        Joint angles (rad) in ``joint_names`` order (hip flexion +, knee extension +, ankle
        dorsiflexion +).
    tau : ndarray, shape (N, 6)
        Net joint moments (N·m), Pinocchio's tau, in ``joint_names`` order (proximal on distal
        about +Z, CCW positive).
    residual : ndarray, shape (N, 3)
        Root part of the inverse dynamics with the GRFs applied (N, N, N·m): ~0.
    grf : dict of str to ndarray, shape (N, 3)
        Ground reaction force ON the subject per foot (``'r'``, ``'l'``), N.
    cop : dict of str to ndarray, shape (N, 3)
        Centre of pressure per foot on the floor (y = 0, z = the foot's z), m; NaN when unloaded.
    markers : dict of str to ndarray, shape (N, 3)
        Noisy marker positions, m, ISB axes.
    plates : list of dict
        Per plate: ``corners`` (4, 3) lab m, ``origin`` (3,) plate axes m, ``centre`` (3,) lab m,
        ``side``, ``strike_time`` s, ``channels`` dict label -> (N * ratio,) analog values.
    analog_time : ndarray, shape (N * ratio,)
    analogs : dict of str to ndarray
        Analog channels in file units (N, N·mm).
    events : list of tuple
        ``(label, context, time)``, e.g. ``('Foot Strike', 'Right', 0.22)``.
    params : dict
        Subject, gait and construction parameters (speed, cadence, step length, y0 …).
    urdf : str
        The ``body7`` URDF the truth was computed with.
    fine : dict
        The same quantities on the 1 kHz internal grid: ``time``, ``q``, ``v``, ``a``, ``grf``,
        ``cop``, ``tau``, ``total`` (total external wrench ``[Fx, Fy, Mz]`` about the origin).
    """

    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    q_names: list
    v_names: list
    joint_names: list
    joint_angles: np.ndarray
    tau: np.ndarray
    residual: np.ndarray
    grf: dict
    cop: dict
    markers: dict
    plates: list
    analog_time: np.ndarray
    analogs: dict
    events: list
    params: dict
    urdf: str
    fine: dict = field(default_factory=dict, repr=False)

    @property
    def rate(self) -> float:
        """Point rate, Hz."""
        return float(self.params["rate"])


class _Gait:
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


def _kinematics(gait, model, data, t):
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
    fx = np.fft.rfft(_total_wrench(model, data, q, v, a)[:, 0])[: k_all + 1] / m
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


def _fit_pelvis(gait, model, data, mass, n=200):
    """Choose the pelvis path so that the centre of pressure rolls along the feet.

    Least squares over one stride (``n`` samples) in the pelvis's fore-aft harmonics, its
    vertical harmonics, ``y0`` and ``e`` (the heel's lead on the mean pelvis path at heel
    strike). Residuals: the CoP shift of :func:`_split` (1 cm), the largest hip-ankle distance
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
            q, v, a, feet = _kinematics(gait, model, data, t)
        except ModelError:
            return np.full(2 * n + 1, 1e3)
        total = _total_wrench(model, data, q, v, a)
        shift = _split(gait, model, q, total, feet)[3]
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


def _total_wrench(model, data, q, v, a):
    """Total external wrench ``[Fx, Fy, Mz]`` (world axes, moment about the origin) per frame."""
    total = np.zeros((q.shape[0], 3))
    for i in range(q.shape[0]):
        tr = pin.rnea(model, data, q[i], v[i], a[i])[:3]  # root frame: Fx, Fy, Mz at the root
        fxw = q[i, 2] * tr[0] - q[i, 3] * tr[1]
        fyw = q[i, 3] * tr[0] + q[i, 2] * tr[1]
        total[i] = (fxw, fyw, tr[2] + q[i, 0] * fyw - q[i, 1] * fxw)
    return total


def _split(gait, model, q, total, feet):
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


def _check_cop(gait, cop, feet, speed, cadence):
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


def _check_inputs(height, mass, speed, cadence, n_cycles, rate, analog_ratio, noise_mm):
    checks = [
        (1.3 <= height <= 2.2, f"height {height} m outside 1.3-2.2 m"),
        (30 <= mass <= 150, f"mass {mass} kg outside 30-150 kg"),
        (0.8 <= speed <= 1.8, f"speed {speed} m/s outside 0.8-1.8 m/s"),
        (80 <= cadence <= 140, f"cadence {cadence} steps/min outside 80-140"),
        (int(n_cycles) == n_cycles and 1 <= n_cycles <= 20, "n_cycles must be an integer 1-20"),
        (int(rate) == rate and 50 <= rate <= 500, "rate must be an integer 50-500 Hz"),
        (int(analog_ratio) == analog_ratio and 1 <= analog_ratio <= 50,
         "analog_ratio must be an integer 1-50"),
        (noise_mm >= 0, "noise_mm must be >= 0"),
    ]
    for ok, msg in checks:
        if not ok:
            raise InputShapeError(f"generate_trial: {msg}")


def _marker_table(segs, half):
    """Marker -> (frame, offset in that frame), ISB-sided (right = +Z)."""
    pw = (half * 1000 - 7.3) / 0.33 / 1000  # Harrington: z = 0.33 PW + 7.3 mm = hip half-width
    pd = 0.160
    ax = (0.24 * pd * 1000 + 9.9) / 1000  # mid-ASIS ahead of the HJC (pelvis frame)
    ay = (0.30 * pw * 1000 + 10.9) / 1000  # and above it
    l1, l2 = segs["thigh"].length, segs["shank"].length
    table = {
        "LASI": ("hat", (ax, ay, -pw / 2)), "RASI": ("hat", (ax, ay, pw / 2)),
        "LPSI": ("hat", (ax - pd, ay, -0.045)), "RPSI": ("hat", (ax - pd, ay, 0.045)),
        "C7": ("sjc", (-0.07, 0.06, 0.0)),
        "LSHO": ("sjc", (0.0, 0.0, -0.18)), "RSHO": ("sjc", (0.0, 0.0, 0.18)),
    }
    for s, sign in (("R", 1.0), ("L", -1.0)):
        lo = s.lower()
        table.update({
            f"{s}THI": (f"thigh_{lo}", (0.01, -0.55 * l1, sign * 0.07)),
            f"{s}KNE": (f"kjc_{lo}", (0.0, 0.0, sign * 0.05)),
            f"{s}TIB": (f"shank_{lo}", (0.01, -0.55 * l2, sign * 0.05)),
            f"{s}ANK": (f"ajc_{lo}", (0.0, 0.0, sign * 0.035)),
            f"{s}HEE": (f"heel_{lo}", (0.0, 0.0, 0.0)),
            f"{s}TOE": (f"toe_{lo}", (0.0, 0.0, 0.0)),
        })
    return table


def generate_trial(height: float = 1.80, mass: float = 72.6, sex: str = "male", *,
                   speed: float = 1.2, cadence: float = 100, n_cycles: int = 3, rate: int = 100,
                   analog_ratio: int = 10, noise_mm: float = 1.0, seed: int = 0) -> SyntheticTrial:
    """Generate a physically consistent synthetic walking trial of a ``body7`` subject.

    Parameters
    ----------
    height, mass : float
        Subject height (m) and mass (kg).
    sex : {"male", "female"}
    speed : float, keyword-only
        Mean walking speed, m/s.
    cadence : float, keyword-only
        Steps per minute; the step length is ``speed / (cadence / 60)``.
    n_cycles : int, keyword-only
        Trial duration in gait cycles (strides).
    rate : int, keyword-only
        Marker (point) rate, Hz.
    analog_ratio : int, keyword-only
        Analog samples per point frame (the internal grid runs at ``rate * analog_ratio``).
    noise_mm : float, keyword-only
        Standard deviation of the Gaussian marker noise per coordinate, mm.
    seed : int, keyword-only
        Seed of the noise generator (the trial is deterministic).

    Returns
    -------
    SyntheticTrial

    Raises
    ------
    InputShapeError
        A parameter outside the accepted range.
    ModelError
        The gait asks the legs to reach further than they can, or its dynamics put a centre
        of pressure off the foot (far from the defaults, e.g. 1.4 m/s at 115 steps/min).

    Examples
    --------
    >>> tr = generate_trial(n_cycles=1, noise_mm=0.0)
    >>> tr.q.shape[1], len(tr.joint_names), round(tr.params["step_length"], 3)
    (10, 6, 0.72)
    >>> bool(abs(tr.residual).max() < 1e-6)
    True
    """
    _check_inputs(height, mass, speed, cadence, n_cycles, rate, analog_ratio, noise_mm)
    params = segment_parameters(height, mass, sex)
    segs, half = params.segments, params.hip_half_width
    urdf = body7(params)
    model, data, _ = load(urdf)
    fine_rate = rate * analog_ratio
    f_step = cadence / 60.0
    period = 2.0 / f_step
    t_hs0 = 0.2 * period
    gait = _Gait(segs, half, speed, cadence, t_hs0)
    _fit_pelvis(gait, model, data, mass)
    n_pts = int(round(n_cycles * period * rate))
    n_fine = n_pts * analog_ratio
    h = 1.0 / fine_rate
    n = n_fine
    q, v, a, feet = _kinematics(gait, model, data, np.arange(n) * h)
    total = _total_wrench(model, data, q, v, a)
    lam, grf, cop, _, _ = _split(gait, model, q, total, feet)
    _check_cop(gait, cop, feet, speed, cadence)
    zfoot = {"r": half, "l": -half}
    for s in SIDES:
        cop[s][:, 2] = np.where(lam[s] > 0, zfoot[s], np.nan)
    joint_names = [f"{j}_{s}" for s in SIDES for j in JOINTS]
    iq = {nm: model.joints[model.getJointId(nm)].idx_q for nm in joint_names}
    iv = {nm: model.joints[model.getJointId(nm)].idx_v for nm in joint_names}

    # ground truth with the GRFs applied
    foot_joint = {s: model.getJointId(f"ankle_{s}") for s in SIDES}
    tau_full = np.zeros((n, model.nv))
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for i in range(n):
        pin.forwardKinematics(model, data, q[i])
        for s in SIDES:
            fx, fyy = grf[s][i, 0], grf[s][i, 1]
            xc = cop[s][i, 0] if lam[s][i] > 0 else 0.0
            fw = pin.Force(np.array([fx, fyy, 0.0]), np.array([0.0, 0.0, xc * fyy]))
            fext[foot_joint[s]] = data.oMi[foot_joint[s]].actInv(fw)
        tau_full[i] = pin.rnea(model, data, q[i], v[i], a[i], fext)
    tau_fine = np.stack([tau_full[:, iv[nm]] for nm in joint_names], -1)

    # point-rate samples
    idx = np.arange(n_pts) * analog_ratio
    time = idx * h
    mk_table = _marker_table(segs, half)
    fids = {lab: model.getFrameId(fr) for lab, (fr, _) in mk_table.items()}
    markers = {lab: np.zeros((n_pts, 3)) for lab in mk_table}
    for k, i in enumerate(idx):
        pin.framesForwardKinematics(model, data, q[i])
        for lab, (_, off) in mk_table.items():
            markers[lab][k] = data.oMf[fids[lab]].act(np.asarray(off, float))
    rng = np.random.default_rng(seed)
    for lab in markers:
        markers[lab] = markers[lab] + rng.normal(0.0, noise_mm * 1e-3, markers[lab].shape)

    # events and plates
    t_end = n_pts / rate
    events = []
    strikes = []
    for s, ctx in (("r", "Right"), ("l", "Left")):
        for k in range(-2, int(n_cycles) + 2):
            ths = gait.strike_time(s, k)
            tto = ths + TOE_OFF * period
            if 0 <= ths < t_end:
                events.append(("Foot Strike", ctx, float(ths)))
            if 0 <= tto < t_end:
                events.append(("Foot Off", ctx, float(tto)))
            if ths >= 0.05 and tto <= t_end - 0.05:
                strikes.append((ths, s, k))
    events.sort(key=lambda e: e[2])
    strikes.sort()
    if len(strikes) > 6:
        cut = (len(strikes) - 6) // 2
        strikes = strikes[cut:cut + 6]
    plates, analogs = _plates(gait, strikes, grf, cop, zfoot, n, h)
    analog_time = np.arange(n) * h

    jn = np.stack([q[:, iq[nm]] for nm in joint_names], -1)
    info = dict(height=height, mass=mass, sex=sex, speed=speed, cadence=cadence,
                n_cycles=int(n_cycles), rate=int(rate), analog_ratio=int(analog_ratio),
                noise_mm=noise_mm, seed=seed, period=period, step_length=gait.step,
                stance_fraction=TOE_OFF, pelvis_y0=gait.y0, heel_ahead=gait.e,
                pelvis_x_harmonics=gait.cx.tolist(), pelvis_y_harmonics=gait.cy.tolist(),
                foot_length=gait.lf, hip_half_width=half, gravity=GRAVITY)
    pick = {s: grf[s][idx] for s in SIDES}
    return SyntheticTrial(
        time=time, q=q[idx], v=v[idx], a=a[idx],
        q_names=_coord_names(model, "q"), v_names=_coord_names(model, "v"),
        joint_names=joint_names, joint_angles=jn[idx], tau=tau_fine[idx],
        residual=tau_full[idx, :3], grf=pick, cop={s: cop[s][idx] for s in SIDES},
        markers=markers, plates=plates, analog_time=analog_time, analogs=analogs,
        events=events, params=info, urdf=urdf,
        fine=dict(time=analog_time, q=q, v=v, a=a, grf=grf, cop=cop, tau=tau_fine, total=total,
                  stance={s: lam[s] > 0 for s in SIDES}),
    )


def _coord_names(model, kind):
    names = []
    for j in range(1, model.njoints):
        nm = model.names[j]
        if nm == "root":
            names += (["root_x", "root_y", "root_cos", "root_sin"] if kind == "q"
                      else ["root_vx", "root_vy", "root_wz"])
        else:
            names.append(nm)
    return names


def _plates(gait, strikes, grf, cop, zfoot, n, h):
    """Plate geometry and analog channels (force ON the plate, moment about the transducer)."""
    r_pl = np.diag([1.0, -1.0, -1.0])  # plate axes in the lab: x = X, y = -Y, z = down
    plates, analogs = [], {}
    t = np.arange(n) * h
    length = min(PLATE_LENGTH, gait.step - 0.01)
    for j, (ths, s, k) in enumerate(strikes):
        xh = float(gait.heel_place(s, k)[0])
        centre = isb_to_lab([xh + gait.lf / 2, 0.0, zfoot[s]])
        a2, b2 = length / 2, PLATE_WIDTH / 2
        corners = centre + np.array([[a2, -b2, 0], [-a2, -b2, 0], [-a2, b2, 0], [a2, b2, 0]])
        origin = np.array([0.0, 0.0, -PLATE_DEPTH])  # transducer -> surface centre, plate axes
        transducer = centre - r_pl @ origin
        on = (t >= ths - 1e-9) & (t <= ths + TOE_OFF * gait.period + 1e-9)
        g_lab = isb_to_lab(np.where(on[:, None], grf[s], 0.0))
        c_lab = isb_to_lab(np.where(on[:, None], np.nan_to_num(cop[s]), 0.0))
        f_on = -g_lab
        m_lab = np.cross(c_lab - transducer, f_on)
        m_lab[~on] = 0.0
        f_pl, m_pl = f_on @ r_pl, m_lab @ r_pl * 1000.0  # r_pl is symmetric: R^T v = v @ R
        chans = {}
        for i, lab in enumerate(_PLATE_CHANNELS):
            vals = (f_pl if i < 3 else m_pl)[:, i % 3]
            chans[f"{lab}{j + 1}"] = vals
        analogs.update(chans)
        plates.append(dict(corners=corners, origin=origin, centre=centre, side=s,
                           strike_time=float(ths), channels=chans, length=length,
                           width=PLATE_WIDTH))
    return plates, analogs


def _param_int(c, group, name, values, shape=None):
    from ezc3d import ezc3d as ez

    arr = np.asarray(values, dtype=int)
    shape = list(arr.shape) if shape is None else list(shape)
    par = ez.Parameter(name)
    par.set(ez.VecInt([int(x) for x in arr.reshape(-1, order="F")]), shape or [1])
    c._storage["parameters"].add_parameter(group, par)


def _param_float(c, group, name, values):
    from ezc3d import ezc3d as ez

    arr = np.asarray(values, dtype=float)
    par = ez.Parameter(name)
    par.set(ez.VecDouble([float(x) for x in arr.reshape(-1, order="F")]), list(arr.shape) or [1])
    c._storage["parameters"].add_parameter(group, par)


def _param_str(c, group, name, values):
    from ezc3d import ezc3d as ez

    par = ez.Parameter(name)
    vals = [values] if isinstance(values, str) else list(values)
    if isinstance(values, str):
        par.set(values)
    else:
        par.set(ez.VecString(vals), [len(vals)])
    c._storage["parameters"].add_parameter(group, par)


def _build_c3d(trial: SyntheticTrial):
    import ezc3d

    c = ezc3d.c3d()
    labels = list(trial.markers)
    n = len(trial.time)
    pts = np.ones((4, len(labels), n))
    for i, lab in enumerate(labels):
        pts[:3, i, :] = isb_to_lab(trial.markers[lab]).T * 1000.0
    c["parameters"]["POINT"]["RATE"]["value"] = [float(trial.rate)]
    c["parameters"]["POINT"]["LABELS"]["value"] = labels
    c["parameters"]["POINT"]["DESCRIPTIONS"]["value"] = [""] * len(labels)
    _param_str(c, "POINT", "UNITS", "mm")
    c["data"]["points"] = pts
    alabels = list(trial.analogs)
    ratio = trial.params["analog_ratio"]
    c["parameters"]["ANALOG"]["RATE"]["value"] = [float(trial.rate * ratio)]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = alabels
    c["parameters"]["ANALOG"]["DESCRIPTIONS"]["value"] = [""] * len(alabels)
    units = ["N" if lab[:2] in ("Fx", "Fy", "Fz") else "Nmm" for lab in alabels]
    _param_str(c, "ANALOG", "UNITS", units)
    _param_float(c, "ANALOG", "SCALE", np.ones(len(alabels)))
    _param_int(c, "ANALOG", "OFFSET", np.zeros(len(alabels)))
    _param_float(c, "ANALOG", "GEN_SCALE", [1.0])
    c["data"]["analogs"] = np.stack([trial.analogs[lab] for lab in alabels])[None, :, :]
    npl = len(trial.plates)
    _param_int(c, "FORCE_PLATFORM", "USED", [npl])
    _param_int(c, "FORCE_PLATFORM", "TYPE", [2] * npl)
    _param_int(c, "FORCE_PLATFORM", "ZERO", [1, 0])
    corners = np.stack([p["corners"].T * 1000.0 for p in trial.plates], -1)  # (3, 4, npl)
    _param_float(c, "FORCE_PLATFORM", "CORNERS", corners)
    _param_float(c, "FORCE_PLATFORM", "ORIGIN",
                 np.stack([p["origin"] * 1000.0 for p in trial.plates], -1))
    chan = np.array([[6 * j + i + 1 for j in range(npl)] for i in range(6)])  # (6, npl)
    _param_int(c, "FORCE_PLATFORM", "CHANNEL", chan)
    ev = trial.events
    _param_int(c, "EVENT", "USED", [len(ev)])
    _param_str(c, "EVENT", "CONTEXTS", [e[1] for e in ev])
    _param_str(c, "EVENT", "LABELS", [e[0] for e in ev])
    _param_str(c, "EVENT", "DESCRIPTIONS", ["" for _ in ev])
    _param_str(c, "EVENT", "SUBJECTS", ["synthetic" for _ in ev])
    _param_float(c, "EVENT", "TIMES", np.array([[0.0] * len(ev), [e[2] for e in ev]]))
    _param_int(c, "EVENT", "ICON_IDS", [0] * len(ev))
    _param_int(c, "EVENT", "GENERIC_FLAGS", [0] * len(ev))
    _param_float(c, "PROCESSING", "Bodymass", [trial.params["mass"]])
    _param_float(c, "PROCESSING", "Height", [trial.params["height"] * 1000.0])
    return c


def _truth_csv(trial: SyntheticTrial) -> str:
    cols = ["time_s", "root_x_m", "root_y_m", "root_theta_rad"]
    cols += [f"{nm}_rad" for nm in trial.joint_names]
    cols += [f"{nm}_tau_Nm" for nm in trial.joint_names]
    for s in SIDES:
        cols += [f"grf_{s}_x_N", f"grf_{s}_y_N", f"cop_{s}_x_m"]
    theta = np.arctan2(trial.q[:, 3], trial.q[:, 2])
    table = [trial.time, trial.q[:, 0], trial.q[:, 1], theta, *trial.joint_angles.T, *trial.tau.T]
    for s in SIDES:
        table += [trial.grf[s][:, 0], trial.grf[s][:, 1], trial.cop[s][:, 0]]
    arr = np.stack(table, -1)
    head = [
        "# gaitdyn synthetic walking trial: ground truth (ISB axes: X forward, Y up, Z right; SI)",
        "# joint angles: hip flexion +, knee extension + (clinical flexion = -knee), ankle "
        "dorsiflexion +",
        "# *_tau_Nm: Pinocchio tau, net moment of the proximal on the distal segment about +Z "
        "(CCW seen from the right): hip + flexor, knee + extensor, ankle + dorsiflexor",
        "# grf_*: ground reaction force ON the subject per foot (N); cop_*: centre of pressure "
        "x on the floor y = 0 (m), empty when unloaded",
        ",".join(cols),
    ]
    lines = [",".join("" if not np.isfinite(x) else f"{x:.9g}" for x in row) for row in arr]
    return "\n".join(head + lines) + "\n"


def write_trial(trial: SyntheticTrial, out_dir) -> dict:
    """Write the trial as ``synthetic_walk.c3d`` and ``truth.csv`` in a new or replaced folder.

    Parameters
    ----------
    trial : SyntheticTrial
    out_dir : str or Path
        Folder to create (or replace); its parent must exist. Written whole or not at all.

    Returns
    -------
    dict of str to Path
        ``{'c3d': ..., 'truth': ..., 'urdf': ...}``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "walk"
    >>> paths = write_trial(generate_trial(n_cycles=1), out)
    >>> sorted(p.name for p in paths.values())
    ['body7.urdf', 'synthetic_walk.c3d', 'truth.csv']
    """
    from gaitdyn.io import output_dir

    out_dir = Path(out_dir)
    c = _build_c3d(trial)
    with output_dir(out_dir) as tmp:
        c.write(str(tmp / "synthetic_walk.c3d"))
        (tmp / "truth.csv").write_text(_truth_csv(trial))
        (tmp / "body7.urdf").write_text(trial.urdf)
    return {"c3d": out_dir / "synthetic_walk.c3d", "truth": out_dir / "truth.csv",
            "urdf": out_dir / "body7.urdf"}
