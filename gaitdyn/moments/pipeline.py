"""Motion capture in, joint moments out: the job behind ``gaitdyn moments``.

Steps (each a library call of :mod:`gaitdyn.mocap` or :mod:`gaitdyn.dynamics`):

1. read the trial (C3D) and rotate it into ISB axes (vertical from the plates, walking direction
   from the pelvis markers);
2. body mass and height: the arguments, else the file's PROCESSING values, else (mass only) from
   the plates: twice the vertical impulse of one clean stance over the gait cycle's duration
   (each foot carries half the body weight's impulse over a stride);
3. landmarks from the marker set, marker gaps filled up to ``max_gap`` (a longer gap is an error
   naming the markers and frames), a zero-lag Butterworth low-pass on markers and on the plates'
   wrench (force and moment about the plate centre, from which the centre of pressure and free
   moment are then found) at the same cutoff (default 6 Hz: the same cutoff for forces as for
   markers avoids impact artefacts in the moments);
4. a subject model: the anthropometric table scaled to the markers' segment lengths
   (:func:`gaitdyn.moments.planar.scale_to_landmarks`);
5. absolute segment angles -> q, v, a (central differences);
6. each plate's load goes to the foot standing on it; its centre of pressure is moved with the
   foot, from the measured ankle to the model's (the lever arm about the ankle is the measured
   one even where the rigid model's ankle sits a few mm away from the marker's);
7. inverse dynamics (Pinocchio RNEA) -> joint moments, reactions, segment accelerations;
8. gait events (plates, and Zeni's marker method where a foot is off the plates), cycles
   normalised to 0-100 %; kinetics only over cycles whose stance lies on a plate.

Sign conventions of the outputs: clinical angles (hip flexion +, knee flexion +, ankle
dorsiflexion +, degrees), net internal moments named after their positive direction
(``hip_r_extension_moment_Nm``, ``knee_r_extension_moment_Nm``,
``ankle_r_plantarflexion_moment_Nm``; also per kg of body mass), joint reaction forces of the
proximal segment on the distal one in ISB axes, ground reactions on the foot.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from gaitdyn.anthropometry import MASS_RANGE, check_subject, segment_parameters
from gaitdyn.dynamics import ContactLoad, InverseDynamics, clinical_moments, planar_state, q_to_segments
from gaitdyn.errors import NoGaitCycleError, SubjectParameterError
from gaitdyn.mocap import gaps, markersets
from gaitdyn.mocap.events import gait_cycles, plate_events, zeni_events
from gaitdyn.mocap.frames import apply_rotation, lab_to_isb
from gaitdyn.mocap.kinematics import angle_from_vertical, joint_angles, segment_angles
from gaitdyn.mocap.opensim import grf_from_table, read_sto
from gaitdyn.mocap.trial import Event, Trial, centre_of_pressure
from gaitdyn.models import body7, leg3, load
from gaitdyn.moments.contacts import FootLoads, assign_plates
from gaitdyn.moments.outputs import OPENSIM_COORDINATES
from gaitdyn.moments.planar import SIDES, model_segment_angles, scale_to_landmarks
from gaitdyn.processing import filters

MODELS = ("body7", "leg3")
GRAVITY = (0.0, -9.80665, 0.0)


@dataclass
class MomentsResult:
    """Everything :func:`compute_moments` found; :mod:`gaitdyn.moments.outputs` writes it.

    Attributes
    ----------
    time : ndarray, shape (N,)
        s.
    columns : dict of str to ndarray, shape (N,)
        The time series of ``moments.csv``: clinical angles (deg), moments (N m, N m/kg),
        reaction forces (N), ground reactions (N, m); names carry units and signs.
    models : dict of str to (str, pinocchio.Model)
        URDF text and model per name (``body7``, or ``leg3_r``/``leg3_l``).
    states : dict of str to PlanarState
        q, v, a of each model.
    inverse : dict of str to InverseDynamicsResult
    loads : dict of side to FootLoads
    landmarks : dict
    events : list of Event
    cycles : dict of side to list of (start s, end s, kinetics_ok)
    mass, height : float
        kg, m.
    mass_source : str
        ``argument``, ``file`` or ``plates``.
    params : SubjectParameters
        The table scaled to the markers.
    sides : tuple of str
        The legs reported (``Right``, ``Left``).
    model_cops : dict of side to ndarray, shape (N, 3)
        Each foot's centre of pressure as applied to the model (moved with the ankle, step 6).
    notes : list of str
        What was chosen or skipped, for the user.
    """

    time: np.ndarray
    columns: dict
    models: dict
    states: dict
    inverse: dict
    loads: dict
    landmarks: dict
    events: list
    cycles: dict
    mass: float
    height: float
    mass_source: str
    params: object
    sides: tuple
    model_cops: dict
    notes: list = field(default_factory=list)


def _filter_plate(plate, rate, cutoff):
    """Low-pass a plate's wrench (force and moment about a fixed point), then find its CoP.

    The wrench is linear in the loads, so its low-pass is the low-pass of what the foot did;
    filtering the centre of pressure instead (a ratio of moment to force) would distort it
    where the force rises from and falls to zero. The plate counts as loaded where it was before
    filtering and its filtered normal force is still above the threshold, so contacts never
    start earlier than the plate's own events.
    """
    if cutoff is None:
        return plate
    force = filters.butter(plate.force, rate, cutoff=cutoff)
    moment = filters.butter(plate.moment, rate, cutoff=cutoff)
    centre, normal = plate.centre, plate.normal
    if not np.isfinite(centre).all():  # no corners (an OpenSim file): the floor through the CoP
        centre = np.nanmean(plate.cop, axis=0) if np.isfinite(plate.cop).any() else np.zeros(3)
    cop, free = centre_of_pressure(force, moment - np.cross(centre, force), centre, normal, plate.cop_threshold)
    unloaded = ~np.isfinite(plate.cop).all(axis=1)  # before filtering: what the filter smeared stays off
    cop[unloaded], free[unloaded] = np.nan, np.nan
    return dataclasses.replace(plate, force=force, moment=moment, free_moment=free, cop=cop)


def _mass_from_plates(loads: dict[str, FootLoads], time, events) -> float | None:
    """Body mass from one clean stance: 2 x vertical impulse / stride time / g."""
    dt = float(np.median(np.diff(time)))
    for side, foot in loads.items():
        strikes = sorted(e.time for e in events if e.label == "Foot Strike" and e.context == side)
        for _, a, b, clean in foot.contacts:
            if not clean:
                continue
            later = [s for s in strikes if s > time[b]]
            earlier = [s for s in strikes if s <= time[a] + 2 * dt]
            if not later or not earlier:
                continue
            stride = later[0] - earlier[-1]
            impulse = np.trapezoid(foot.force[a:b + 1, 1], dx=dt)
            return float(2 * impulse / stride / 9.80665)
    return None


def _events(trial: Trial, lm: dict, sides) -> tuple[list[Event], list[str]]:
    """Plate events, plus Zeni's marker events where no plate event is near (0.15 s)."""
    notes = []
    plate = plate_events(trial) if trial.forceplates else []
    pelvis = 0.5 * (lm["Right"]["hip"] + lm["Left"]["hip"]) if "Left" in lm and "Right" in lm else lm[sides[0]]["hip"]
    out = list(plate)
    for side in sides:
        for e in zeni_events(trial.time, lm[side]["heel"], lm[side]["toe"], pelvis, side=side):
            near = [p for p in plate if p.label == e.label and p.context == side and abs(p.time - e.time) < 0.15]
            if not near:
                out.append(e)
    if not plate:
        notes.append("no plate events: gait events from marker kinematics (Zeni et al. 2008)")
    return sorted(out, key=lambda e: e.time), notes


def _cycles(events, loads, time, sides) -> dict:
    out = {}
    for side in sides:
        try:
            cyc = gait_cycles(events, side)
        except NoGaitCycleError:
            out[side] = []
            continue
        offs = sorted(e.time for e in events if e.label == "Foot Off" and e.context == side)
        rows = []
        for t0, t1 in cyc:
            off = next((t for t in offs if t0 < t < t1), None)
            ok = False
            if off is not None:
                for _, a, b, clean in loads[side].contacts:
                    if clean and time[a] <= t0 + 0.03 and time[b] >= off - 0.03:
                        ok = True
            rows.append((float(t0), float(t1), ok))
        out[side] = rows
    return out


def _ankle_positions(model, q, frame):
    data = model.createData()
    fid = model.getFrameId(frame)
    out = np.empty((len(q), 3))
    for i, qi in enumerate(q):
        pin.forwardKinematics(model, data, qi)
        out[i] = pin.updateFramePlacement(model, data, fid).translation
    return out


def foot_contact(model, q, lm_side, foot: FootLoads, k: str) -> ContactLoad:
    """The foot's ground load as a :class:`ContactLoad` on ``foot_<k>`` of ``model``.

    The centre of pressure is moved by the offset between the model's ankle (frame ``ajc_<k>`` at
    configurations ``q``) and the measured one (``lm_side["ankle"]``), so that its lever arm about
    the ankle is the measured one.
    """
    shift = np.zeros((len(q), 3))
    shift[:, :2] = _ankle_positions(model, q, f"ajc_{k}")[:, :2] - lm_side["ankle"][:, :2]
    cop = foot.cop + shift
    cop[:, 2] = 0.0
    return ContactLoad(f"foot_{k}", force=foot.force, cop=cop, moment=foot.free_moment)


def _inverse(model, state, contacts, mass, columns):
    """Inverse dynamics of one model; its moment and reaction columns go into ``columns``."""
    result = InverseDynamics(model)(state.q, state.v, state.a, list(contacts))
    columns.update(clinical_moments(result, body_mass=mass))
    for j, jn in enumerate(result.reaction_joint_names):
        if jn != "root":
            for a, axis in enumerate("xy"):
                columns[f"{jn}_reaction_F{axis}_N"] = result.reaction_forces[:, j, a]
    return result


def compute_moments(
    trial,
    *,
    height: float | None = None,
    mass: float | None = None,
    sex: str = "male",
    table: str = "de_leva",
    model: str = "body7",
    markers=None,
    side: str = "both",
    cutoff: float | None = 6.0,
    max_gap: float = 0.1,
    cop_threshold: float = 20.0,
    hip_method: str = "harrington",
    lab_mapping=None,
    allow_no_plates: bool = False,
) -> MomentsResult:
    """Joint moments of a walking trial (see the module docstring for the steps).

    Parameters
    ----------
    trial : Trial or path
        A :class:`~gaitdyn.mocap.trial.Trial` or the path of a C3D file.
    height, mass : float, optional
        m and kg; default the file's PROCESSING values; mass else estimated from the plates.
    sex, table : str
        Anthropometry (:func:`gaitdyn.anthropometry.segment_parameters`).
    model : {"body7", "leg3"}
        ``leg3`` runs each side's leg alone (root at its own hip joint centre).
    markers : str, dict or path, optional
        Marker-set preset, map or JSON file; detected from the labels by default.
    side : {"both", "right", "left"}
        Which legs to report.
    cutoff : float or None
        Butterworth cutoff (Hz) for markers and forces; None: no filtering.
    max_gap : float
        Longest marker gap (s) to fill.
    allow_no_plates : bool
        Run with no ground reaction at all (swing-phase inverse dynamics); by default a trial
        without plate contact is an error.

    Returns
    -------
    MomentsResult

    Examples
    --------
    >>> r = compute_moments("walk.c3d", height=1.7, mass=70)  # doctest: +SKIP
    >>> r.columns["knee_r_extension_moment_Nm_per_kg"].max()  # doctest: +SKIP
    """
    if model not in MODELS:
        raise SubjectParameterError(f"model must be one of {', '.join(MODELS)}, got {model!r}")
    if side not in ("both", "right", "left"):
        raise SubjectParameterError(f"side must be both, right or left, got {side!r}")
    if not isinstance(trial, Trial):
        trial = Trial.from_c3d(trial, cop_threshold=cop_threshold)
    if trial.lab_to_isb is None or lab_mapping is not None:
        rotation, report = lab_to_isb(trial, lab_mapping)
        trial = apply_rotation(trial, rotation)
    else:
        report = "the trial is in ISB axes already"
    notes = [f"lab axes -> ISB: {report}"]
    ms = markersets.detect_markerset(trial.markers) if markers is None else markersets.load_markerset(markers)
    notes.append(f"marker set: {ms.name}")
    needed = markersets.used_labels(ms, trial.markers)
    filled, left = gaps.fill_gaps(trial.markers, trial.point_rate, max_gap=max_gap, labels=needed, edges="raise")
    trial = dataclasses.replace(trial, markers=filled)
    if left:  # runs at the start or end (no longer than max_gap): keep the frames where every marker is seen
        n0, t_start, t_end = trial.n_frames, trial.time[0], trial.time[-1]
        trial = gaps.trim_to_valid(trial, needed)
        notes.append(f"skipped {n0 - trial.n_frames} frame(s) where markers are missing: kept "
                     f"{trial.time[0]:.2f}-{trial.time[-1]:.2f} s of {t_start:.2f}-{t_end:.2f} s")
    lm = markersets.landmarks(trial.markers, ms, hip_method=hip_method)
    rate = trial.point_rate
    all_sides = tuple(s for s in ("Right", "Left") if s in lm)
    if cutoff is not None:
        for s in all_sides:
            lm[s] = {k: filters.butter(v, rate, cutoff=cutoff) for k, v in lm[s].items()}
        if lm.get("trunk") is not None:
            lm["trunk"] = filters.butter(lm["trunk"], rate, cutoff=cutoff)
    sides = all_sides if side == "both" else (side.capitalize(),)
    missing = [s for s in sides if s not in lm]
    if missing:
        raise SubjectParameterError(f"the marker set {ms.name!r} has no {', '.join(missing)} side")
    if model == "body7" and len(all_sides) < 2:
        raise SubjectParameterError("body7 needs both legs' markers; use --model leg3 for one leg")

    plates = [_filter_plate(p, rate, cutoff) for p in trial.forceplates]
    if allow_no_plates and not any(p.loaded.any() for p in plates):
        n = len(trial.time)
        loads = {s: FootLoads(np.zeros((n, 3)), np.full((n, 3), np.nan), np.zeros((n, 3))) for s in all_sides}
        notes.append("no plate contact: no ground reaction applied (swing-phase inverse dynamics only)")
    else:
        loads = assign_plates(plates, lm, rate, sides=all_sides)
    events, ev_notes = _events(trial, lm, all_sides)
    notes += ev_notes

    if mass is not None:
        mass_source = "argument"
    elif trial.subject_mass:
        mass, mass_source = float(trial.subject_mass), "file"
    else:
        mass, mass_source = _mass_from_plates(loads, trial.time, events), "plates"
        if mass is None:
            raise SubjectParameterError("no body mass given, none in the file, and no clean plate stance "
                                        "within a gait cycle to estimate it from: give --mass")
    if height is None:
        if not trial.subject_height:
            raise SubjectParameterError("no height given and none in the file: give --height (m)")
        height = float(trial.subject_height)
    check_subject(height, mass, sex, table)
    notes.append(f"body mass {mass:.2f} kg ({mass_source}), height {height:.3f} m")
    params = scale_to_landmarks(segment_parameters(height, mass, sex, table), lm, sides=all_sides)

    builds = [("body7", body7(params), all_sides)] if model == "body7" else [
        (f"leg3_{SIDES[s]}", leg3(params, side=SIDES[s]), (s,)) for s in sides]
    models, states, inverse, columns, model_cops = {}, {}, {}, {}, {}
    for name, urdf, legs in builds:
        pm = load(urdf, gravity=GRAVITY).model
        root, angles = model_segment_angles(lm, pm, side=legs[0])
        state = planar_state(pm, trial.time, root, angles)
        contacts = {s: foot_contact(pm, state.q, lm[s], loads[s], SIDES[s]) for s in legs}
        model_cops.update({s: c.cop for s, c in contacts.items()})
        models[name], states[name] = (urdf, pm), state
        inverse[name] = _inverse(pm, state, contacts.values(), mass, columns)
    keep = {SIDES[s] for s in sides}
    columns = {k: v for k, v in columns.items() if k.split("_")[1] in keep}
    angle_cols = {}
    hat = None
    if lm.get("trunk") is not None and len(all_sides) == 2:
        hat = angle_from_vertical(0.5 * (lm["Right"]["hip"] + lm["Left"]["hip"]), lm["trunk"])
    elif model == "body7":
        hat = np.zeros(len(trial.time))
    for s in sides:
        k = SIDES[s]
        ja = joint_angles(segment_angles(lm[s]), reference=hat)
        for name, val in ja.items():
            angle_cols[f"{name.split('_')[0]}_{k}_{name.split('_', 1)[1]}_deg"] = np.rad2deg(val)
        f, cop = loads[s].force, loads[s].cop
        for a, axis in enumerate("xyz"):
            columns[f"grf_{k}_F{axis}_N"] = f[:, a]
        for a, axis in enumerate("xz"):
            columns[f"cop_{k}_{axis}_m"] = cop[:, 2 * a]
    columns = {**angle_cols, **columns}
    cycles = _cycles(events, loads, trial.time, sides)
    for s in sides:
        ok = sum(c[2] for c in cycles[s])
        notes.append(f"{s}: {len(cycles[s])} gait cycle(s), {ok} with the stance on a plate (kinetics)")
    return MomentsResult(trial.time, columns, models, states, inverse, loads, lm, events, cycles, mass, height,
                         mass_source, params, sides, model_cops, notes)



def compute_moments_opensim(ik, grf, urdf, *, mass: float, cutoff: float | None = None) -> MomentsResult:
    """Joint moments from OpenSim files: coordinates (``ik.mot``) and ground reactions (``grf.mot``).

    The coordinates are those of the gaitdyn ``body7`` model in ``urdf`` under OpenSim's gait-model
    names (``pelvis_tilt`` = the HAT's angle, ``pelvis_tx``/``pelvis_ty`` = the mid-hip point,
    ``hip_flexion_r``, ``knee_angle_r`` (negative in flexion), ``ankle_angle_r``, ...), as
    :func:`gaitdyn.moments.outputs.write_outputs` writes them. The ground reactions (``r_``/``l_``
    or ``1_`` prefixed columns; the side from an ``r_``/``l_`` prefix, else the first foot is the
    right) act on the feet at their ``ground_force_p*``. With ``cutoff`` (Hz) the coordinates and
    forces are low-pass filtered first; by default they are taken as processed already.

    Examples
    --------
    >>> r = compute_moments_opensim("ik.mot", "grf.mot", "model.urdf", mass=70.0)  # doctest: +SKIP
    """
    lo, hi = MASS_RANGE
    if not (lo <= mass <= hi):
        raise SubjectParameterError(f"mass must be between {lo:g} and {hi:g} kg, got {mass!r}")
    ik_t, grf_t = read_sto(ik), read_sto(grf)
    text = urdf if str(urdf).lstrip().startswith("<") else open(urdf).read()
    pm = load(text, gravity=GRAVITY).model
    rate = (len(ik_t.time) - 1) / (ik_t.time[-1] - ik_t.time[0])
    vals = ik_t.angles_in_radians()
    q = np.empty((len(ik_t.time), pm.nq))
    th = vals["pelvis_tilt"]
    q[:, :4] = np.column_stack([vals["pelvis_tx"], vals["pelvis_ty"], np.cos(th), np.sin(th)])
    for j in range(2, pm.njoints):
        joint, k = pm.names[j].split("_")
        q[:, pm.idx_qs[j]] = vals[f"{OPENSIM_COORDINATES[joint]}_{k}"]
    root, angles = q_to_segments(pm, q)
    if cutoff is not None:
        root, angles = (filters.butter(x, rate, cutoff=cutoff) for x in (root, angles))
    state = planar_state(pm, ik_t.time, root, angles)
    plates = grf_from_table(grf_t)
    names = [c for c in grf_t.columns if c.endswith("ground_force_vx")]
    sides = [("Left" if "l_ground" in c else "Right") if ("l_ground" in c or "r_ground" in c) else
             ("Right", "Left")[i] for i, c in enumerate(names)]
    loads, contacts, columns = {}, [], {}
    for side, plate in zip(sides, plates, strict=True):
        force = filters.butter(plate.force, rate, cutoff=cutoff) if cutoff is not None else plate.force
        loaded = np.abs(force[:, 1]) > 0
        cop = np.where(loaded[:, None], plate.cop, np.nan)
        loads[side] = FootLoads(force, cop, np.nan_to_num(plate.free_moment))
        contacts.append(ContactLoad(f"foot_{SIDES[side]}", force=force, cop=cop, moment=loads[side].free_moment))
    result = _inverse(pm, state, contacts, mass, columns)
    return MomentsResult(ik_t.time, columns, {"body7": (text, pm)}, {"body7": state}, {"body7": result}, loads,
                         {}, [], {}, mass, float("nan"), "argument", None, tuple(loads),
                         {s: loads[s].cop for s in loads}, ["inputs: OpenSim coordinates and ground reactions"])
