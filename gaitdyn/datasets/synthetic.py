"""A synthetic gait lab: a walking trial of a ``body7`` subject recorded from an optimal-control gait.

How the trial is made (ISB world: X forward, Y up, Z to the right; SI units)

1. *Gait.* The periodic tracking gait of :mod:`gaitdyn.optimal` at the requested speed
   (:func:`~gaitdyn.datasets.walking.walking_solution`: the ``body7`` model of the subject follows
   Winter's stride with a small effort term, its feet on a smooth compliant ground with a heel and a
   forefoot contact point each; the step time is the solver's). Its symmetric half stride is
   mirrored and repeated for ``n_cycles`` strides (:meth:`~gaitdyn.optimal.solution.WalkingSolution.resample`),
   starting :data:`LEAD` of a stride before a right foot strike, on the analog grid
   (``rate * analog_ratio``).
2. *Ground reaction.* Each foot's force is the sum of its contact points' forces, and its centre of
   pressure the point of the floor (y = 0) about which they have no moment; below
   :data:`~gaitdyn.datasets.walking.LOADED_N` the foot is unloaded and its force dropped. Free
   moments are zero (planar).
3. *Ground truth.* Joint moments are ``pin.rnea(q, v, a, fext)`` with each foot's force applied at
   its centre of pressure: at the collocation nodes these are the solution's own torques (to 1e-6
   N·m, :func:`gaitdyn.optimal.verify.rnea_check`), and between them the moments of exactly the
   kinematics and forces the lab records. The root part of that inverse dynamics (the force and
   moment the pelvis would need from elsewhere, zero at the nodes) is kept as
   :attr:`SyntheticTrial.residual`: between the nodes it is what the interpolation leaves.
4. *Events*: foot strike and foot off where each foot's vertical force crosses
   :data:`~gaitdyn.conventions.CONTACT_N` (:func:`~gaitdyn.datasets.walking.foot_contacts`).
5. *Markers*: a Plug-in-Gait set on the model (pelvis markers placed so that the Harrington
   regression returns the model's hip joint centres; knee, ankle markers laterally from ``kjc_s``,
   ``ajc_s``; heel and toe markers at ``heel_s``, ``toe_s``; shoulders on each side of ``sjc``),
   with Gaussian noise, sampled at the point rate (:func:`~gaitdyn.datasets.lab.marker_table`).
6. *Lab file.* The C3D is Z-up: ``lab X = ISB X``, ``lab Y = -ISB Z``, ``lab Z = ISB Y``
   (:func:`isb_to_lab`). A walkway of Type-2 plates, one under each complete stance in the trial
   (up to six central ones; one foot per plate), top surface at lab z = 0, plate axes x = lab X,
   y = -lab Y, z = down (AMTI), transducer origin :data:`~gaitdyn.datasets.lab.PLATE_DEPTH` below the
   surface centre (FORCE_PLATFORM:ORIGIN = (0, 0, -depth): from the transducer to the surface, plate
   axes). Channels per plate Fx, Fy, Fz (N) and Mx, My, Mz (N·mm): the force ON the plate and its
   moment about the transducer origin, in plate axes, at the analog rate.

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
from gaitdyn.conventions import GRAVITY
from gaitdyn.datasets.lab import marker_table, walkway_plates
from gaitdyn.datasets.walking import LOADED_N, foot_contacts, walking_solution
from gaitdyn.errors import InputShapeError, ModelError
from gaitdyn.models.loading import load
from gaitdyn.trajectory import Trajectory

__all__ = ["SyntheticTrial", "generate_trial"]

SIDES = ("r", "l")
JOINTS = ("hip", "knee", "ankle")
#: Fraction of a stride recorded before the first right foot strike.
LEAD = 0.2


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


def _check_inputs(height, mass, speed, n_cycles, rate, analog_ratio, noise_mm):
    checks = [
        (1.3 <= height <= 2.2, f"height {height} m outside 1.3-2.2 m"),
        (30 <= mass <= 150, f"mass {mass} kg outside 30-150 kg"),
        (1.0 <= speed <= 1.6, f"speed {speed} m/s outside 1.0-1.6 m/s"),
        (int(n_cycles) == n_cycles and 1 <= n_cycles <= 20, "n_cycles must be an integer 1-20"),
        (int(rate) == rate and 50 <= rate <= 500, "rate must be an integer 50-500 Hz"),
        (int(analog_ratio) == analog_ratio and 1 <= analog_ratio <= 50,
         "analog_ratio must be an integer 1-50"),
        (noise_mm >= 0, "noise_mm must be >= 0"),
    ]
    for ok, msg in checks:
        if not ok:
            raise InputShapeError(f"generate_trial: {msg}")


def generate_trial(height: float = 1.80, mass: float = 72.6, sex: str = "male", *, speed: float = 1.3,
                   n_cycles: int = 3, rate: int = 100, analog_ratio: int = 10, noise_mm: float = 1.0,
                   seed: int = 0) -> SyntheticTrial:
    """A synthetic walking trial of a ``body7`` subject, recorded from its optimal-control gait.

    Parameters
    ----------
    height, mass : float
        Subject height (m) and mass (kg).
    sex : {"male", "female"}
    speed : float, keyword-only
        Mean walking speed, m/s (the cadence is the gait's own: the tracking solution's step time).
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
    FileFormatError
        A subject or speed other than the built-in one, and Winter's Table A.1 (which the gait
        tracks) cannot be found (:func:`~gaitdyn.datasets.walking.walking_solution`).
    ModelError
        The solved gait is not walking (a stance outside 50-70 % of the cycle), or too short a trial
        to have a complete stance.

    Examples
    --------
    >>> tr = generate_trial(n_cycles=1, noise_mm=0.0)
    >>> tr.q.shape[1], len(tr.joint_names), round(tr.params["step_length"], 3)
    (10, 6, 0.683)
    """
    _check_inputs(height, mass, speed, n_cycles, rate, analog_ratio, noise_mm)
    sol = walking_solution(float(height), float(mass), str(sex), float(speed))
    model, data, _ = load(sol.urdf)
    period = sol.stride_time
    fine_rate = rate * analog_ratio
    n_pts = int(round(n_cycles * period * rate))
    n = n_pts * analog_ratio
    smp = sol.resample(int(n_cycles) + 1, fine_rate, start=-LEAD * period)
    t_fine = np.arange(n) / fine_rate
    q, v, a = (x[:n] for x in smp.pinocchio())
    loads = smp.foot_loads()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    zfoot = {s: float(data.oMf[model.getFrameId(f"sole_{s}")].translation[2]) for s in SIDES}
    grf, cop = {}, {}
    for s in SIDES:
        f = loads.force[s][:n]
        on = f[:, 1] >= LOADED_N
        grf[s] = np.where(on[:, None], np.column_stack([f, np.zeros(n)]), 0.0)
        cop[s] = np.where(on[:, None], np.column_stack([loads.cop[s][:n], np.zeros(n), np.full(n, zfoot[s])]),
                          np.nan)
    contacts = foot_contacts(t_fine, {s: grf[s][:, 1] for s in SIDES})
    complete = [c for c in contacts if c.complete]
    plates, analogs = walkway_plates(_central(complete, t_fine[-1]), grf, cop, t_fine, sol.stride_length / 2)

    idx = np.arange(n_pts) * analog_ratio  # point-rate samples
    time = t_fine[idx]
    tau_full = _joint_moments(model, data, q[idx], v[idx], a[idx], {s: grf[s][idx] for s in SIDES},
                              {s: cop[s][idx] for s in SIDES})
    table = marker_table(segment_parameters(height, mass, sex).segments, abs(zfoot["r"]))
    joint_names = [f"{j}_{s}" for s in SIDES for j in JOINTS]
    iq = [model.joints[model.getJointId(nm)].idx_q for nm in joint_names]
    iv = [model.joints[model.getJointId(nm)].idx_v for nm in joint_names]
    stance = np.mean([c.off - c.strike for c in complete]) / period if complete else float("nan")
    if not 0.5 <= stance <= 0.7:
        raise ModelError(f"the solved gait of a {height} m, {mass} kg {sex} at {speed} m/s is not walking: stance "
                         f"{100 * stance:.0f} % of the cycle")
    info = dict(height=height, mass=mass, sex=sex, speed=speed, cadence=120.0 / period, n_cycles=int(n_cycles),
                rate=int(rate), analog_ratio=int(analog_ratio), noise_mm=noise_mm, seed=seed, period=period,
                step_length=sol.stride_length / 2, stance_fraction=float(stance), lead=LEAD,
                hip_half_width=abs(zfoot["r"]), gravity=GRAVITY, gait=f"{sol.kind} solution of gaitdyn.optimal",
                solver=dict(sol.stats))
    return SyntheticTrial(
        time=time, q=q[idx], v=v[idx], a=a[idx],
        q_names=_coord_names(model, "q"), v_names=_coord_names(model, "v"),
        joint_names=joint_names, joint_angles=q[idx][:, iq], tau=tau_full[:, iv],
        residual=tau_full[:, :3], grf={s: grf[s][idx] for s in SIDES}, cop={s: cop[s][idx] for s in SIDES},
        markers=_markers(model, data, q[idx], table, noise_mm, seed),
        plates=plates, analog_time=t_fine, analogs=analogs, events=_events(contacts), params=info, urdf=sol.urdf,
        fine=dict(time=t_fine, q=q, v=v, a=a, grf=grf, cop=cop, stance={s: grf[s][:, 1] > 0 for s in SIDES}),
    )


def _central(stances, t_end, most: int = 6):
    """The complete stances at least 50 ms inside the trial; the ``most`` central ones."""
    inside = [c for c in stances if c.strike >= 0.05 and c.off <= t_end - 0.05]
    cut = max(0, (len(inside) - most) // 2)
    return inside[cut:cut + most]


def _events(contacts):
    """``(label, context, time)`` of every strike and foot off within the samples, by time."""
    ctx = {"r": "Right", "l": "Left"}
    events = [("Foot Strike", ctx[c.side], c.strike) for c in contacts if np.isfinite(c.strike)]
    events += [("Foot Off", ctx[c.side], c.off) for c in contacts if np.isfinite(c.off)]
    return sorted(events, key=lambda e: e[2])


def _joint_moments(model, data, q, v, a, grf, cop):
    """Pinocchio's ``rnea`` with each foot's GRF applied at its CoP: (n, nv), root part first."""
    foot_joint = {s: model.getJointId(f"ankle_{s}") for s in SIDES}
    tau_full = np.zeros((len(q), model.nv))
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    for i in range(len(q)):
        pin.forwardKinematics(model, data, q[i])
        for s in SIDES:
            fx, fy = grf[s][i, 0], grf[s][i, 1]
            xc = cop[s][i, 0] if fy > 0 else 0.0
            fw = pin.Force(np.array([fx, fy, 0.0]), np.array([0.0, 0.0, xc * fy]))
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
