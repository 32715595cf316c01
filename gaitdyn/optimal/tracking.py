"""Tracking gait: follow the joint angles of Winter's stride at a requested speed, with an effort term.

The reference is the one stride of Winter (2009) Table A.1 (right heel strike at frame 28 to the
next at frame 97, toe-off at frame 70): hip, knee and ankle angles and the trunk (HAT) angle of
the right side from the markers (6 Hz low-pass, as in Winter's own processing), as functions of
the percentage of the stride. A symmetric gait's trunk angle repeats every half stride, so the
trunk reference is the half-periodic part of Winter's rib-cage-to-hip angle, and hip flexion is
the thigh's angle from it. Only that stride is tracked, so other normative sets remain an
independent check. The angles are tracked against the *phase* of the half stride, so the
reference is time-scaled to whatever stride time the solution picks; the duration is bounded to
±20 % of a target: the given stride time, or by default the cadence at which the reference's
angles on this subject's segments walk at the requested speed without the stance foot sliding
(:func:`reference_guess`).

The cost is ``mean_t sum_j ((q_j - ref_j) / 0.1 rad)^2`` over the six joints and the trunk (HAT)
angle (Winter's trunk made half-stride periodic, as a symmetric gait's must be), plus the pelvis
height that the reference angles imply with the lowest contact point on the ground
(``((y - y_ref) / 2 cm)^2``: the angles alone are tracked as well by hopping), an effort term
``effort * mean_t sum_j (tau_j / (m g * 1 m))^2`` (``effort = 15`` by default: at 1.3 m/s,
weights 1 / 5 / 15 gave hip extensor peaks of 2.4 / 1.9 / 1.5 N m/kg and propulsion peaks of
0.05 / 0.09 / 0.13 BW), the contact-force-rate regulariser of
:meth:`~gaitdyn.optimal.collocation.Collocation.force_rate`, the no-slip penalty of
:meth:`~gaitdyn.optimal.collocation.Collocation.slipping` and the torque-rate regulariser of
:meth:`~gaitdyn.optimal.collocation.Collocation.torque_rate`, weighted per joint
(:data:`TORQUE_RATE`: hip 40, knee 120, ankle 20). A muscle's torque cannot rise or fall in a few
milliseconds. With one weight of 5 for every joint the knee torque swung by 29 N m within 30 ms
of toe-off, as the released foot snapped into dorsiflexion, at up to 2,000 N m/s; with 20 the
largest rate was 1,000 N m/s, but the knee torque still dipped by 18 N m and recovered within
40 ms of toe-off, which is 62 % of what a 6 Hz low-pass of the true knee moment misses (3.9 % of
its peak) and kept the demo's 6 Hz recovery of the knee at 4.6 %; a uniform 50 / 100 grew the
first vertical peak to 1.24 / 1.34 BW. Weighting the knee's rate six times and the hip's twice
the ankle's (the knee carries the smallest torques of the three: 0.5 against 0.8 and 1.3 N m/kg
peaks, so the same N m/s is a faster change for it) leaves that low-pass 1.8 % short of the
true knee moment, and the demo's recovery at hip 2.9, knee 2.7, ankle 1.9 % of peak; every
tracking figure of issue 14 still holds (1.3 m/s: stance 58.4 %, vertical peaks 1.21 / 1.14 BW,
valley 0.79 BW, braking / propulsion 0.13 / 0.17 BW, knee / hip extensor and ankle
plantarflexor peaks 0.50 / 0.76 / 1.34 N m/kg, RMS 1.6 / 2.5 / 1.2 deg). Knee weights 4 / 5 / 6
/ 8 (hip 1-3) gave knee recoveries of 2.3-2.8 %, the hip 2.6-3.2 % (its marker noise: four noise
seeds differ by 0.4 %).

The half stride is solved on 160 nodes (h = 3.2 ms at 1.3 m/s), in two meshes: first on
40 nodes from the reference's angles, then on 160 from that solution (:func:`~gaitdyn.optimal.solving.refined_guess`); a
cold start on 160 nodes reaches IPOPT's iteration limit. 40 nodes alone do not resolve the
stiff contact of the light foot: an ABA forward simulation driven by their torques leaves the
solution by 15.7° within 0.2 s (4.5° at 80 nodes, 1.0° at 120, 0.31° at 160; measured before the
heel constraint and the torque-rate weights above, with which 160 nodes give 0.76°), and the ground
reactions between their nodes miss the body's rate of momentum by 2.2 % BW RMS. The finer mesh
also shows what the coarse one hid: the heel reaches the ground with its forward velocity spent
and slides back at up to 2 cm/s as it loads, a propulsive blip of 3 % BW for about 8 ms before
the braking phase (Winter's heel marker still moves forward at 0.3-0.4 m/s at heel strike), a
second zero crossing of the fore-aft force in stance. So the ground force on the heel points is
constrained to braking (:meth:`~gaitdyn.optimal.collocation.Collocation.brake_on_heels`): the
blip goes, and the other figures barely move (at 1.3 m/s, torque-rate weight 5: stance 59.2 against 59.3 %, vertical
peaks 1.19 / 1.20 against 1.19 / 1.20 BW, braking and propulsion peaks 0.11 / 0.15 BW both
ways, angle RMS within 0.05 deg).

Examples
--------
>>> from gaitdyn.anthropometry import segment_parameters
>>> sol = solve_tracking(segment_parameters(1.80, 72.6, "male"), 1.3)  # doctest: +SKIP
>>> sol.stats["status"]                                                 # doctest: +SKIP
'Solve_Succeeded'
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.interpolate import CubicSpline

from gaitdyn.errors import FileFormatError, ModelError
from gaitdyn.mocap.kinematics import joint_angles, segment_angles, segment_lengths
from gaitdyn.mocap.markersets import landmarks
from gaitdyn.mocap.winter import read_winter_table
from gaitdyn.optimal.collocation import Collocation, HalfStride
from gaitdyn.optimal.solution import WalkingSolution
from gaitdyn.optimal.solving import make_solution, pelvis_height, solve_from
from gaitdyn.processing.filters import butter

#: Winter (2009) Table A.1 events, 1-based frames: right heel strike, right toe-off, next heel strike.
WINTER_EVENTS = (28, 70, 97)

JOINTS = ("hip", "knee", "ankle")
#: Weights of the torque-rate regulariser per joint (both sides; see the module docstring).
TORQUE_RATE = {"hip": 40.0, "knee": 120.0, "ankle": 20.0}


@dataclass(frozen=True)
class GaitReference:
    """Joint angles over one stride of the right leg, from right heel strike.

    Attributes
    ----------
    percent : numpy.ndarray, shape (M,)
        0 to 100 % of the stride.
    angles : dict of str to numpy.ndarray, shape (M,)
        ``hip``, ``knee``, ``ankle`` in Pinocchio's convention (rad: hip flexion, knee extension,
        ankle dorsiflexion positive) and ``hat``, the trunk's absolute angle (rad, CCW).
    stride_time : float
        s.
    speed : float
        m/s.
    leg_length : float
        Hip to ankle, m (thigh + shank).
    stance : float
        Stance fraction of the stride.
    """

    percent: np.ndarray
    angles: dict
    stride_time: float
    speed: float
    leg_length: float
    stance: float

    def at(self, phase) -> dict:
        """Angles (rad) at stride phases in [0, 1) (periodic cubic spline)."""
        x = self.percent / 100.0
        out = {}
        for name, y in self.angles.items():
            y = y.copy()
            y[-1] = y[0] = 0.5 * (y[0] + y[-1])
            out[name] = CubicSpline(x, y, bc_type="periodic")(np.mod(phase, 1.0))
        return out

    def derivative(self, phase, order: int) -> dict:
        """d^order angle / d(phase)^order (rad per stride^order) at stride phases."""
        x = self.percent / 100.0
        out = {}
        for name, y in self.angles.items():
            y = y.copy()
            y[-1] = y[0] = 0.5 * (y[0] + y[-1])
            out[name] = CubicSpline(x, y, bc_type="periodic")(np.mod(phase, 1.0), order)
        return out


def winter_reference(path: str | os.PathLike) -> GaitReference:
    """The stride of Winter (2009) Table A.1 as a :class:`GaitReference` (see the module docstring).

    The ankle angle is measured from the heel -> toe marker line, offset by that line's
    inclination while the foot lies flat (:func:`foot_flat_angle`: 0.3 deg, over 14-22 % of the
    stride), so that 0 is the model's neutral (sole at right angles to the shank). A mean over a
    fixed 20-40 % (-2.0 deg) would include the heel's rise from about 22 %: it dorsiflexes the
    whole reference by 2.4 deg, and the model's forefoot then reaches the ground only at 30 % of
    the stride instead of 14 %.
    """
    trial = read_winter_table(Path(path))
    hs, to, hs2 = (e - 1 for e in WINTER_EVENTS)
    if len(trial.time) <= hs2:
        raise FileFormatError(f"{path}: {len(trial.time)} frames, Winter's stride needs {hs2 + 1}")
    rate = trial.point_rate
    mk = {k: butter(v, rate, cutoff=6.0) for k, v in trial.markers.items()}
    lm = landmarks(mk)
    seg = segment_angles(lm)
    stride = slice(hs, hs2 + 1)
    pct = np.linspace(0.0, 100.0, hs2 - hs + 1)
    offset = foot_flat_angle(seg["foot"][stride], pct)
    hat = seg["trunk"][stride].copy()
    hat[-1] = hat[0] = 0.5 * (hat[0] + hat[-1])
    spline = CubicSpline(pct / 100.0, hat, bc_type="periodic")
    hat_sym = 0.5 * (hat + spline(np.mod(pct / 100.0 + 0.5, 1.0)))  # a symmetric gait's trunk: half-periodic
    # hip flexion from that symmetric trunk: the rib-cage-to-trochanter line also swings with the
    # thigh (the skin marker), and measuring from it would shrink the thigh's range and the stride
    seg_stride = {k: v[stride] for k, v in seg.items()}
    j = joint_angles(seg_stride, reference=hat_sym, ankle_offset=offset)
    angles = {"hip": j["hip_flexion"], "knee": -j["knee_flexion"], "ankle": j["ankle_dorsiflexion"], "hat": hat_sym}
    lengths = segment_lengths(lm)
    hip_x = mk["RIGHT HIP"][:, 0]
    duration = float(trial.time[hs2] - trial.time[hs])
    return GaitReference(pct, angles, duration, float((hip_x[hs2] - hip_x[hs]) / duration),
                         float(np.median(lengths["thigh"] + lengths["shank"])), (to - hs) / (hs2 - hs))


def foot_flat_angle(foot: np.ndarray, percent: np.ndarray, *, window: float = 7.0, within: float = 40.0) -> float:
    """The foot segment's angle while it lies flat: its median over the stillest ``window`` % of the stride.

    Among the windows of ``window`` % that start in the first ``within`` % of the stride (from heel
    strike), the one over which the foot's angle changes least.

    Parameters
    ----------
    foot : numpy.ndarray, shape (M,)
        The foot segment's angle over one stride from heel strike, rad.
    percent : numpy.ndarray, shape (M,)
        0-100 % of the stride, evenly spaced.

    Returns
    -------
    float
        rad.

    Examples
    --------
    >>> pct = np.linspace(0.0, 100.0, 101)
    >>> foot = np.where(pct < 10, 0.3 * (1 - pct / 10), 0.0) - np.where(pct > 30, 0.01 * (pct - 30), 0.0)
    >>> foot_flat_angle(foot + 0.02, pct)  # flat from 10 to 30 %, at 0.02 rad
    0.02
    """
    width = max(2, int(round(window / (percent[1] - percent[0]))) + 1)
    windows = np.lib.stride_tricks.sliding_window_view(foot[:int(np.searchsorted(percent, within))], width)
    return float(np.median(windows[int(np.argmin(np.ptp(windows, axis=1)))]))


def stance_advance(problem: HalfStride, s: np.ndarray) -> np.ndarray:
    """Pelvis x (m, from 0) at which the right foot's lowest contact point does not slide.

    ``s`` holds the angles on the nodes of a half stride whose stance leg is the right one; between
    two nodes the pelvis advances by the backward travel, relative to the pelvis, of the right
    contact point that is the lower one at the first node.
    """
    s0 = s.copy()
    s0[:, :2] = 0.0
    _, _, _, points = problem.evaluate(s0, np.zeros_like(s0), np.zeros_like(s0))
    right = [i for i, f in enumerate(problem.frames) if f.endswith("_r")]
    x, y = points[:, [2 * i for i in right]], points[:, [2 * i + 1 for i in right]]
    low = np.argmin(y[:-1], axis=1)
    k = np.arange(len(low))
    step = x[k, low] - x[k + 1, low]
    return np.concatenate([[0.0], np.cumsum(step)])


def reference_guess(problem: HalfStride, reference: GaitReference, speed: float, duration: float | None = None):
    """Initial guess from the reference angles: ``(s, sd, sdd, duration)`` on the nodes.

    The pelvis advances so that the right (stance) foot does not slide (:func:`stance_advance`);
    without ``duration`` that advance over ``speed`` sets it, otherwise the advance is scaled to
    ``speed * duration``.
    """
    n, tree = problem.n_nodes, problem.tree
    phase = np.linspace(0.0, 0.5, n)
    s = np.zeros((n, problem.ns))
    for side, shift in (("r", 0.0), ("l", 0.5)):
        a = reference.at(phase + shift)
        for joint in JOINTS:
            s[:, tree.segment_index(f"{joint}_{side}")] = a[joint]
    s[:, 2] = reference.at(phase)["hat"]
    x = stance_advance(problem, s)
    if duration is None:
        duration = float(x[-1] / speed)
    s[:, 0] = x * (speed * duration / x[-1])
    s[:, 1] = pelvis_height(problem, s)
    t = np.linspace(0.0, duration, n)
    sd = np.gradient(s, t, axis=0)
    sdd = np.gradient(sd, t, axis=0)
    return s, sd, sdd, duration


def solve_tracking(params, speed: float, *, reference: GaitReference | str | os.PathLike | None = None,
                   stride_time: float | None = None, n_nodes: int = 160, coarse: int | None = 40, effort: float = 15.0,
                   smoothness: float = 0.3, support: float = 5.0, torque_rate: float | dict | None = None,
                   heel_brakes: bool = True, problem: HalfStride | None = None,
                   verbose: bool = False) -> WalkingSolution:
    """Solve the tracking gait of a ``body7`` subject (see the module docstring).

    Parameters
    ----------
    params : SubjectParameters
        From :func:`gaitdyn.anthropometry.segment_parameters`.
    speed : float
        m/s.
    reference : GaitReference or path, optional
        Default: Winter's Table A.1 at ``../shared/data/winter/WinterTableA1.txt`` of the project
        (or ``$GAITDYN_WINTER``); a path is read with :func:`winter_reference`.
    stride_time : float, optional
        Target stride time, s (the solution stays within ±20 %); default from the reference's
        geometry at ``speed`` (:func:`reference_guess`).
    n_nodes : int
        Collocation nodes of the half stride (160: h = 3.2 ms at 1.3 m/s, which resolves the
        stiff contact: see the module docstring).
    coarse : int, optional
        Mesh refinement: the problem is first solved on ``coarse`` nodes from the reference's
        angles, then on ``n_nodes`` from that solution
        (:func:`~gaitdyn.optimal.solving.refined_guess`). ``None``, or not fewer than ``n_nodes``:
        one solve from the reference's angles.
    effort : float
        Weight of the effort term.
    smoothness, support : float
        Weights of the contact-force-rate regulariser and of the double-support term
        (:func:`double_support`).
    torque_rate : float or dict, optional
        Weight of the torque-rate regulariser: one for every joint, or ``{"hip": w, "knee": w,
        "ankle": w}``; default :data:`TORQUE_RATE` (see the module docstring); 0: none.
    heel_brakes : bool
        The ground force on each heel point brakes and never propels
        (:meth:`~gaitdyn.optimal.collocation.Collocation.brake_on_heels`; see the module docstring).
    problem : HalfStride, optional
        A prebuilt problem of the same model (reuses its compiled node function).
    verbose : bool
        Print IPOPT's iterations (one line each).

    Returns
    -------
    WalkingSolution
        Its ``stats``: IPOPT's on the final mesh, and under ``"coarse"`` those of the first one.
    """
    from gaitdyn.models import body7, load

    urdf = body7(params)
    if problem is None:
        problem = HalfStride(load(urdf).model, n_nodes=n_nodes)
    if not isinstance(reference, GaitReference):
        reference = winter_reference(reference if reference is not None else default_winter_path())
    if stride_time is not None and not (np.isfinite(stride_time) and 0.6 <= stride_time <= 2.0):
        raise ModelError(f"stride time must be 0.6-2.0 s, got {stride_time!r}")
    guess = reference_guess(problem, reference, speed, None if stride_time is None else stride_time / 2.0)
    half = guess[3]
    if not 0.3 <= half <= 1.0:
        raise ModelError(f"the reference's stride at {speed} m/s lasts {2 * half:.2f} s: outside 0.6-2.0 s")
    col = Collocation(problem, speed, (0.8 * half, 1.2 * half))
    n = problem.n_nodes
    phase = np.linspace(0.0, 0.5, n)
    rows, refs, weights = [], [], []
    for side, shift in (("r", 0.0), ("l", 0.5)):
        a = reference.at(phase + shift)
        for joint in JOINTS:
            rows.append(problem.tree.segment_index(f"{joint}_{side}"))
            refs.append(a[joint])
            weights.append(1.0)
    rows.append(2)
    refs.append(reference.at(phase)["hat"])
    weights.append(1.0)
    ref = ca.DM(np.array(refs))
    w = ca.DM(np.sqrt(weights))
    err = (col.S[rows, :] - ref) / 0.1
    track = col.time_mean((err * ca.repmat(w, 1, n)) ** 2)
    work = col.time_mean((col.tau / problem.weight) ** 2)
    # the pelvis height that the reference angles imply with a foot on the ground: without it the
    # angles alone are tracked as well by hopping
    height = col.time_mean(((col.S[1, :] - ca.DM(guess[0][:, 1]).T) / 0.02) ** 2)
    first = None
    if coarse is not None and coarse < n:
        first = solve_tracking(params, speed, reference=reference, stride_time=stride_time, n_nodes=coarse,
                               coarse=None, effort=effort, smoothness=smoothness, support=support,
                               torque_rate=torque_rate, heel_brakes=heel_brakes, verbose=verbose)
    objective = track + height + effort * work + smoothness * col.force_rate() + col.slipping()
    if support:
        objective += support * double_support(col, reference.stance - 0.5)
    rates = TORQUE_RATE if torque_rate is None else torque_rate
    if not isinstance(rates, dict):
        rates = dict.fromkeys(JOINTS, float(rates))
    if set(rates) != set(JOINTS):
        raise ModelError(f"torque_rate weights must name {', '.join(JOINTS)}, got {', '.join(map(str, rates))}")
    weights = [rates[name.rsplit("_", 1)[0]] for name in problem.tree.joint_names]
    if any(weights):
        objective += col.torque_rate(weights)
    if heel_brakes:
        col.brake_on_heels()
    values, stats = solve_from(col, objective, guess, first, verbose=verbose)
    return make_solution("tracking", urdf, col, values, stats)


def double_support(col: Collocation, trailing_off: float, load: float = 0.3):
    """Mean squared shortfall of the trailing (left) foot's load below a ramp over the double support.

    From the half stride's start (the right strike) to ``trailing_off`` (the reference's
    contralateral toe-off, in strides), the left foot should still carry at least
    ``load * (1 - phase / trailing_off)`` body weights; the shortfall is counted in units of 0.1 BW.
    The reference's own timing, not a force pattern from elsewhere.
    """
    n = col.problem.n_nodes
    phase = np.linspace(0.0, 0.5, n)
    floor = ca.DM(np.clip(load * (1.0 - phase / trailing_off), 0.0, None)).T * col.problem.weight
    short = ca.fmax(0.0, floor - col.vertical_force("l")) / (0.1 * col.problem.weight)
    return col.time_mean(short**2)


def default_winter_path() -> Path:
    """Winter's Table A.1: ``$GAITDYN_WINTER``, else ``../shared/data/winter/WinterTableA1.txt``."""
    env = os.environ.get("GAITDYN_WINTER")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2].parent / "shared" / "data" / "winter" / "WinterTableA1.txt"


def read_reference_csv(path: str | os.PathLike, stride_time: float, *, speed: float = float("nan"),
                       leg_length: float = float("nan")) -> GaitReference:
    """A tracking reference from a CSV of one stride from heel strike.

    Columns (header line required): ``percent``, ``hip_flexion_deg``, ``knee_flexion_deg``,
    ``ankle_dorsiflexion_deg`` and optionally ``trunk_deg`` (the trunk's absolute angle, CCW
    about +Z: backward lean positive; 0 when absent). Clinical signs; ``percent`` from 0 to 100.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "ref.csv"
    >>> _ = p.write_text("percent,hip_flexion_deg,knee_flexion_deg,ankle_dorsiflexion_deg\\n0,20,5,0\\n"
    ...                  "50,-10,10,10\\n75,10,60,-10\\n100,20,5,0\\n")
    >>> round(float(read_reference_csv(p, 1.1).angles["knee"][1]), 4)
    -0.1745
    """
    path = Path(path)
    try:
        table = np.genfromtxt(path, delimiter=",", names=True)
        pct = np.asarray(table["percent"], float)
        angles = {"hip": np.deg2rad(table["hip_flexion_deg"]), "knee": -np.deg2rad(table["knee_flexion_deg"]),
                  "ankle": np.deg2rad(table["ankle_dorsiflexion_deg"])}
        names = table.dtype.names
    except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:
        raise FileFormatError(f"{path}: not a reference CSV with percent, hip_flexion_deg, knee_flexion_deg, "
                              f"ankle_dorsiflexion_deg columns ({exc})") from exc
    angles["hat"] = np.deg2rad(table["trunk_deg"]) if "trunk_deg" in names else np.zeros_like(pct)
    if pct.ndim != 1 or pct.size < 4 or abs(pct[0]) > 1e-9 or abs(pct[-1] - 100.0) > 1e-9 or np.any(np.diff(pct) <= 0):
        raise FileFormatError(f"{path}: percent must rise from 0 to 100 over at least 4 rows")
    if not all(np.isfinite(a).all() for a in angles.values()):
        raise FileFormatError(f"{path}: angles must be finite numbers")
    return GaitReference(pct, {k: np.asarray(v, float) for k, v in angles.items()}, float(stride_time), speed,
                         leg_length, float("nan"))
