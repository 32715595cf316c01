"""A synthetic gait lab: a physically consistent walking trial of a ``body7`` subject.

How the trial is made (ISB world: X forward, Y up, Z to the right; SI units)

1. *Pelvis path.* The mid-hip point (the root of ``body7``) moves at the mean speed ``v`` plus
   fore-aft and vertical oscillations in the first :data:`HARMONICS` harmonics of the step
   frequency ``f = cadence / 60`` (``x = v t + sum_k a_k sin(2 pi k psi) + b_k cos(2 pi k psi)``,
   ``y`` alike about ``y0``, ``psi = f (t - t_hs)``). The design starts from one fore-aft
   harmonic of :data:`FORE_AFT_BW` body weights and a vertical one of :data:`VERTICAL_AMP`,
   lowest in mid double support; the HAT leans :data:`TRUNK_MEAN_DEG` forward with a
   :data:`TRUNK_AMP_DEG` oscillation. :func:`fit_pelvis` then chooses the harmonics, ``y0`` and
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
   that cancels them (:func:`kinematics`), so that the centre of pressure, which the fore-aft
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

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from gaitdyn.anthropometry.scaling import segment_parameters
from gaitdyn.datasets.gait import GRAVITY, JOINTS, SIDES, TOE_OFF, Gait, kinematics
from gaitdyn.datasets.ground import check_cop, fit_pelvis, split_grf, total_wrench
from gaitdyn.datasets.lab import marker_table, walkway_plates
from gaitdyn.errors import InputShapeError
from gaitdyn.models.loading import load
from gaitdyn.models.subject import body7
from gaitdyn.trajectory import Trajectory

__all__ = ["SyntheticTrial", "generate_trial"]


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

    def trajectory(self) -> Trajectory:
        """The true motion as a replayable :class:`~gaitdyn.trajectory.Trajectory` (point rate).

        Each foot's ground reaction and centre of pressure act on its ``sole_<side>`` frame; NaN
        where the foot is unloaded.

        Examples
        --------
        >>> traj = generate_trial(n_cycles=1, noise_mm=0.0).trajectory()
        >>> traj.q.shape[1], sorted(traj.forces)
        (10, ['sole_l', 'sole_r'])
        """
        loaded = {s: np.isfinite(self.cop[s][:, 0]) for s in SIDES}
        forces = {f"sole_{s}": np.where(loaded[s][:, None], self.grf[s], np.nan) for s in SIDES}
        cops = {f"sole_{s}": np.where(loaded[s][:, None], self.cop[s], np.nan) for s in SIDES}
        return Trajectory(self.urdf, self.time, self.q, forces=forces, cops=cops)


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
    gait = Gait(segs, half, speed, cadence, t_hs0)
    fit_pelvis(gait, model, data, mass)
    n_pts = int(round(n_cycles * period * rate))
    n_fine = n_pts * analog_ratio
    h = 1.0 / fine_rate
    n = n_fine
    q, v, a, feet = kinematics(gait, model, data, np.arange(n) * h)
    total = total_wrench(model, data, q, v, a)
    lam, grf, cop, _, _ = split_grf(gait, model, q, total, feet)
    check_cop(gait, cop, feet, speed, cadence)
    zfoot = {"r": half, "l": -half}
    for s in SIDES:
        cop[s][:, 2] = np.where(lam[s] > 0, zfoot[s], np.nan)
    joint_names = [f"{j}_{s}" for s in SIDES for j in JOINTS]
    iq = {nm: model.joints[model.getJointId(nm)].idx_q for nm in joint_names}
    iv = {nm: model.joints[model.getJointId(nm)].idx_v for nm in joint_names}

    tau_full = _joint_moments(model, data, q, v, a, grf, cop, lam)
    tau_fine = np.stack([tau_full[:, iv[nm]] for nm in joint_names], -1)

    idx = np.arange(n_pts) * analog_ratio  # point-rate samples
    time = idx * h
    markers = _markers(model, data, q[idx], marker_table(segs, half), noise_mm, seed)
    events, strikes = _events(gait, int(n_cycles), n_pts / rate)
    plates, analogs = walkway_plates(gait, strikes, grf, cop, zfoot, n, h)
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


def _joint_moments(model, data, q, v, a, grf, cop, lam):
    """Pinocchio's ``rnea`` with each foot's GRF applied at its CoP: (n, nv), root part first."""
    foot_joint = {s: model.getJointId(f"ankle_{s}") for s in SIDES}
    tau_full = np.zeros((len(q), model.nv))
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for i in range(len(q)):
        pin.forwardKinematics(model, data, q[i])
        for s in SIDES:
            fx, fyy = grf[s][i, 0], grf[s][i, 1]
            xc = cop[s][i, 0] if lam[s][i] > 0 else 0.0
            fw = pin.Force(np.array([fx, fyy, 0.0]), np.array([0.0, 0.0, xc * fyy]))
            fext[foot_joint[s]] = data.oMi[foot_joint[s]].actInv(fw)
        tau_full[i] = pin.rnea(model, data, q[i], v[i], a[i], fext)
    return tau_full


def _markers(model, data, q, table, noise_mm, seed):
    """Marker positions (ISB, m) at the configurations ``q`` plus Gaussian noise of ``noise_mm``."""
    fids = {lab: model.getFrameId(fr) for lab, (fr, _) in table.items()}
    markers = {lab: np.zeros((len(q), 3)) for lab in table}
    for k, qk in enumerate(q):
        pin.framesForwardKinematics(model, data, qk)
        for lab, (_, off) in table.items():
            markers[lab][k] = data.oMf[fids[lab]].act(np.asarray(off, float))
    rng = np.random.default_rng(seed)
    return {lab: m + rng.normal(0.0, noise_mm * 1e-3, m.shape) for lab, m in markers.items()}


def _events(gait, n_cycles, t_end):
    """Foot strikes and offs inside ``[0, t_end)`` s, and up to 6 central complete strikes for plates."""
    events, strikes = [], []
    for s, ctx in (("r", "Right"), ("l", "Left")):
        for k in range(-2, n_cycles + 2):
            ths = gait.strike_time(s, k)
            tto = ths + TOE_OFF * gait.period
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
    return events, strikes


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
