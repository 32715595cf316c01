"""A synthetic gait lab: a physically consistent walking trial of a ``body7`` subject.

How the trial is made (ISB world: X forward, Y up, Z to the right; SI units)

1. *Pelvis path.* The mid-hip point (the root of ``body7``) moves at the mean speed ``v`` with a
   fore-aft and a vertical oscillation at the step frequency ``f = cadence / 60``:
   ``x = v t + A_x sin(2 pi (psi - PHASE_X))`` and ``y = y0 - A_y cos(2 pi (psi - psi_ds))``, with
   ``psi = f (t - t_hs)`` the step phase and ``psi_ds`` the middle of double support (the pelvis is
   lowest there and highest in mid single support). ``A_x`` is set so that the pelvis's own
   fore-aft acceleration is :data:`FORE_AFT_BW` body weights; ``y0`` so that the hip-ankle
   distance reaches :data:`MAX_REACH` x (thigh + shank) at heel strike and at toe-off. The HAT
   leans :data:`TRUNK_MEAN_DEG` forward with a :data:`TRUNK_AMP_DEG` oscillation.
2. *Feet.* Each stance foot rolls without slipping: it lands with its sole at
   :data:`HEEL_STRIKE_DEG` (toes up) and rotates about its heel point (``heel_s``) to flat at
   :data:`FOOT_FLAT` of the cycle, lies flat, then from :data:`HEEL_RISE` rotates about its toe
   tip (``toe_s``) to :data:`TOE_OFF_DEG` at toe-off (:data:`TOE_OFF`). Each rotation is a quintic
   smoothstep (C2, zero rate at both ends), so the pivot hand-overs are C2 too. The swing ankle
   follows a minimum-jerk path from its toe-off place to its next heel-strike place plus a
   clearance bump ``64 h s^3 (1 - s)^3``, the foot angle a minimum-jerk interpolation.
3. *Joint angles* by planar two-link inverse kinematics of each leg (knee flexed backwards), the
   ankle angle the one that gives the prescribed foot angle. ``q`` is built on a 1 kHz grid (the
   analog rate); velocities and accelerations are central differences of the smooth path (the
   HAT angle's are analytic). ``COM_ITERATIONS > 0`` would move the pelvis so that the whole-body
   CoM follows the analytic path; it is 0 (off) because the legs then run out of reach.
4. *Ground reaction.* The total external wrench is the root (floating-base) part of
   ``pin.rnea(q, v, a)`` (the rate of change of momentum minus gravity). Split rule: each foot
   carries the fraction ``lambda_s`` of the vertical force, a quintic smoothstep from the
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
from scipy.optimize import brentq

from gaitdyn.anthropometry.scaling import segment_parameters
from gaitdyn.dynamics.batch import center_of_mass
from gaitdyn.errors import InputShapeError, ModelError
from gaitdyn.models.loading import load
from gaitdyn.models.subject import body7

__all__ = ["SyntheticTrial", "generate_trial", "write_trial", "isb_to_lab", "lab_to_isb_matrix"]

GRAVITY = 9.80665
SIDES = ("r", "l")
JOINTS = ("hip", "knee", "ankle")
JOINT_ORDER = tuple(f"{j}_{s}" for s in SIDES for j in JOINTS)
#: Fixed-point iterations that make the whole-body CoM follow the analytic path.
COM_ITERATIONS = 0
#: Gait-cycle fractions: foot flat (end of the heel rocker), heel rise, toe-off.
FOOT_FLAT, HEEL_RISE, TOE_OFF = 0.09, 0.36, 0.62
#: Foot (sole) angle from the floor at heel strike and toe-off, deg (toes up +).
HEEL_STRIKE_DEG, TOE_OFF_DEG = 15.0, -48.0
#: Pelvis vertical oscillation amplitude (m) and fore-aft acceleration amplitude (body weights).
VERTICAL_AMP, FORE_AFT_BW = 0.022, 0.08
#: Phase of the fore-aft oscillation (step cycles after heel strike).
PHASE_X = 0.01
#: Hip-ankle distance at heel strike and toe-off, as a fraction of thigh + shank.
MAX_REACH = 0.985
#: HAT angle (deg, + = leaning back): mean and amplitude of a step-frequency oscillation.
TRUNK_MEAN_DEG, TRUNK_AMP_DEG = -2.0, 1.0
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


def _s5(x):
    """Quintic smoothstep and its first two derivatives (per unit x), x clipped to [0, 1]."""
    x = np.clip(x, 0.0, 1.0)
    return (x**3 * (10 - 15 * x + 6 * x**2), 30 * x**2 * (1 - x) ** 2,
            60 * x * (1 - x) * (1 - 2 * x))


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
        self.ax = FORE_AFT_BW * GRAVITY / w**2
        self.psi_ds = 0.5 * (TOE_OFF - 0.5) / 0.5  # middle of double support, step cycles
        self.y0 = 1.0
        self.e = 0.0
        self._solve_geometry()

    # pelvis ---------------------------------------------------------------------------------
    def pelvis(self, t):
        """x, y, theta and their first and second time derivatives (arrays of shape (3, n))."""
        t = np.asarray(t, float)
        w = 2 * math.pi * self.f
        ph = w * (t - self.t_hs0)
        sx = ph - 2 * math.pi * PHASE_X
        sy = ph - 2 * math.pi * self.psi_ds
        st = ph
        amp_t = math.radians(TRUNK_AMP_DEG)
        pos = np.stack([self.speed * t + self.ax * np.sin(sx),
                        self.y0 - VERTICAL_AMP * np.cos(sy),
                        math.radians(TRUNK_MEAN_DEG) + amp_t * np.sin(st)])
        vel = np.stack([self.speed + self.ax * w * np.cos(sx), VERTICAL_AMP * w * np.sin(sy),
                        amp_t * w * np.cos(st)])
        acc = np.stack([-self.ax * w**2 * np.sin(sx), VERTICAL_AMP * w**2 * np.cos(sy),
                        -amp_t * w**2 * np.sin(st)])
        return pos, vel, acc

    # feet -----------------------------------------------------------------------------------
    def strike_time(self, side, k):
        return self.t_hs0 + (np.asarray(k, float) + (0.5 if side == "l" else 0.0)) * self.period

    def heel_place(self, side, k):
        return self.pelvis(np.atleast_1d(self.strike_time(side, k)))[0][0] + self.e

    def _stance_pose(self, xh, p):
        """Ankle (x, y) and foot angle of a stance foot whose heel landed at xh, phase p."""
        p = np.asarray(p, float)
        s1 = _s5(p / FOOT_FLAT)[0]
        s2 = _s5((p - HEEL_RISE) / (TOE_OFF - HEEL_RISE))[0]
        phi = math.radians(HEEL_STRIKE_DEG) * (1 - s1) + math.radians(TOE_OFF_DEG) * s2
        R = _rot(phi)
        heel_piv = np.stack([np.full_like(p, xh), np.zeros_like(p)], -1)
        toe_piv = heel_piv + [self.lf, 0.0]
        from_heel = heel_piv + R @ np.array([self.xa, self.ha])
        from_toe = toe_piv + R @ np.array([self.xa - self.lf, self.ha])
        ankle = np.where((p < HEEL_RISE)[:, None], from_heel, from_toe)
        return ankle, phi

    def foot(self, side, t):
        """Ankle position (n, 2), foot angle (n,), stance flag, stance phase and heel place."""
        t = np.asarray(t, float)
        u = (t - self.strike_time(side, 0)) / self.period
        k = np.floor(u).astype(int)
        p = u - k
        ankle = np.zeros((t.size, 2))
        phi = np.zeros(t.size)
        xh = self.heel_place(side, k)
        stance = p < TOE_OFF
        a_st, f_st = self._stance_pose(xh, np.where(stance, p, 0.0))
        xh_next = self.heel_place(side, k + 1)
        a0, f0 = self._stance_pose(xh, np.full(t.size, TOE_OFF))
        a1, f1 = self._stance_pose(xh_next, np.zeros(t.size))
        tau = (p - TOE_OFF) / (1 - TOE_OFF)
        s = _s5(tau)[0][:, None]
        tc = np.clip(tau, 0, 1)
        bump = 64 * CLEARANCE * tc**3 * (1 - tc) ** 3
        a_sw = a0 + s * (a1 - a0) + np.stack([np.zeros_like(bump), bump], -1)
        f_sw = f0 + s[:, 0] * (f1 - f0)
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

        e = brentq(unbalance, -0.1, 0.5)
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
                   speed: float = 1.3, cadence: float = 110, n_cycles: int = 3, rate: int = 100,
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
        The gait asks the legs to reach further than they can.

    Examples
    --------
    >>> tr = generate_trial(n_cycles=1, noise_mm=0.0)
    >>> tr.q.shape[1], len(tr.joint_names), round(tr.params["step_length"], 3)
    (10, 6, 0.709)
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
    n_pts = int(round(n_cycles * period * rate))
    n_fine = n_pts * analog_ratio
    h = 1.0 / fine_rate
    tg = np.arange(-1, n_fine + 1) * h  # one padding sample each side for differences

    (x, y, th), _, _ = gait.pelvis(tg)
    feet_pose = {s: gait.foot(s, tg) for s in SIDES}
    iq_ = {nm: model.joints[model.getJointId(nm)].idx_q for nm in JOINT_ORDER}

    def config(hip):
        ang = {}
        for s in SIDES:
            ankle, phi = feet_pose[s][:2]
            a_t, a_s = _leg_ik(gait.l1, gait.l2, hip, ankle)
            ang[f"hip_{s}"], ang[f"knee_{s}"], ang[f"ankle_{s}"] = a_t - th, a_s - a_t, phi - a_s
        qq = np.zeros((tg.size, model.nq))
        qq[:, 0], qq[:, 1], qq[:, 2], qq[:, 3] = hip[:, 0], hip[:, 1], np.cos(th), np.sin(th)
        for nm, g in ang.items():
            qq[:, iq_[nm]] = g
        return qq

    # The analytic path is the CoM's (plus a constant offset): iterate the pelvis so that the
    # whole-body CoM follows it, which removes the limbs' jerks from the total force.
    target = np.stack([x, y], -1)
    hip = target.copy()
    for it in range(COM_ITERATIONS + 1):
        qg = config(hip)
        if it == COM_ITERATIONS:
            break
        com = np.array([pin.centerOfMass(model, data, qi)[:2] for qi in qg])
        off = com - hip
        if it == 0:
            mean_off = off.mean(axis=0)
        hip = target + mean_off - off
        hip[:, 1] = target[:, 1]  # vertical: the pelvis keeps its analytic path (leg reach)
    feet = {s: feet_pose[s][2:] for s in SIDES}
    sl = slice(1, -1)
    n = n_fine
    q = qg[sl].copy()
    v = np.zeros((n, model.nv))
    a = np.zeros((n, model.nv))
    xd, yd = ((qg[2:, k] - qg[:-2, k]) / (2 * h) for k in (0, 1))
    xdd, ydd = ((qg[2:, k] - 2 * qg[1:-1, k] + qg[:-2, k]) / h**2 for k in (0, 1))
    _, (_, _, thd), (_, _, thdd) = gait.pelvis(tg[sl])
    c, sn = q[:, 2], q[:, 3]
    # root velocity in the root frame and its time derivative
    v[:, 0] = c * xd + sn * yd
    v[:, 1] = -sn * xd + c * yd
    v[:, 2] = thd
    a[:, 0] = c * xdd + sn * ydd + thd * (-sn * xd + c * yd)
    a[:, 1] = -sn * xdd + c * ydd + thd * (-c * xd - sn * yd)
    a[:, 2] = thdd
    joint_names = [f"{j}_{s}" for s in SIDES for j in JOINTS]
    iq = {nm: model.joints[model.getJointId(nm)].idx_q for nm in joint_names}
    iv = {nm: model.joints[model.getJointId(nm)].idx_v for nm in joint_names}
    for nm in joint_names:
        g = qg[:, iq[nm]]
        v[:, iv[nm]] = (g[2:] - g[:-2]) / (2 * h)
        a[:, iv[nm]] = (g[2:] - 2 * g[1:-1] + g[:-2]) / h**2

    # total external wrench from the floating base
    total = np.zeros((n, 3))
    for i in range(n):
        tr = pin.rnea(model, data, q[i], v[i], a[i])[:3]  # root frame: Fx, Fy, Mz at the root
        fxw = q[i, 2] * tr[0] - q[i, 3] * tr[1]
        fyw = q[i, 3] * tr[0] + q[i, 2] * tr[1]
        total[i] = (fxw, fyw, tr[2] + q[i, 0] * fyw - q[i, 1] * fxw)  # moment about the origin

    # split between the feet
    lam = {}
    ds = TOE_OFF - 0.5
    for s in SIDES:
        stance, p, _ = feet[s]
        p = p[sl]
        up = _s5(p / ds)[0]
        down = 1 - _s5((p - 0.5) / ds)[0]
        lam[s] = np.where(p < ds, up, np.where(p < 0.5, 1.0, np.where(p < TOE_OFF, down, 0.0)))
    xnom = {s: feet[s][2][sl] + gait.lf * np.clip(feet[s][1][sl] / TOE_OFF, 0, 1) for s in SIDES}
    fy = total[:, 1]
    shift = (total[:, 2] - sum(lam[s] * fy * xnom[s] for s in SIDES)) / fy
    zfoot = {"r": half, "l": -half}
    grf, cop = {}, {}
    # fore-aft split: each foot's force points from its CoP towards the whole-body CoM, and the
    # part of the total that this leaves is shared like the vertical force
    com = center_of_mass(model, q).position
    xc = {s: xnom[s] + shift for s in SIDES}
    toward = {s: lam[s] * fy * (com[:, 0] - xc[s]) / com[:, 1] for s in SIDES}
    rest = total[:, 0] - sum(toward.values())
    for s in SIDES:
        fx = toward[s] + lam[s] * rest
        grf[s] = np.stack([fx, lam[s] * total[:, 1], np.zeros(n)], -1)
        cop[s] = np.stack([np.where(lam[s] > 0, xc[s], np.nan), np.zeros(n), np.full(n, zfoot[s])], -1)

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
                fore_aft_amplitude=gait.ax, vertical_amplitude=VERTICAL_AMP,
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
