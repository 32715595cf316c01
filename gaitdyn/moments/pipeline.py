"""Motion capture in, joint moments out: the job behind ``gaitdyn moments``.

Steps (each a library call of :mod:`gaitdyn.mocap` or :mod:`gaitdyn.dynamics`):

1. read the trial (:func:`gaitdyn.mocap.readers.read_trial`) and rotate it into ISB axes
   (vertical from the plates, walking direction from the pelvis markers);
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
7. inverse dynamics (Pinocchio RNEA) -> joint moments, reactions, segment accelerations. The
   ground reaction enters by linearity, ``tau = RNEA(q, v, a) - J(q)^T w``; with the default
   ``load_filter="joint"`` each joint's share ``J(q)^T w`` is computed from the plates' unfiltered
   loads frame by frame and then low-passed at the cutoff, so that the moments are the true ones
   low-passed: on the synthetic gait lab's noise-free trial they equal its true moments filtered
   at 6 Hz to 1.1 % of the peak at the hip, 0.6 % at the knee and 0.14 % at the ankle. Filtering the
   wrench instead and applying it at the joints (``load_filter="wrench"``) multiplies the filtered
   lever arm ``x_cop - x_joint`` by the filtered force where both change: at heel strike the hip
   moves forward at walking speed as the load rises, and the product of the two low-passes
   misses the low-passed product by 10-16 N m there (3.3-3.4 % of the hip's peak and 4.4-4.5 % of
   the knee's over the cycle). Its moments are, in exchange, the inverse dynamics of the reported
   (filtered) ground reaction and kinematics, which ``grf.mot`` and ``ik.mot`` carry to OpenSim;
   with the default they differ from those by up to that much at heel strike and toe-off.
   The reported ground reaction and centre of pressure are the filtered wrench's either way;
8. gait events (plates; the file's own events where a foot is off the plates; Zeni's marker method
   where neither says), cycles normalised to 0-100 %; kinetics only over cycles whose stance lies
   on a plate, and NaN in a leg's kinetic time series over its stances off the plates and over
   the trial's first and last 1 / (2 cutoff) (:mod:`gaitdyn.moments.stances`).

The choices are one :class:`~gaitdyn.moments.options.MomentsOptions`; the result is a
:class:`~gaitdyn.moments.result.MomentsResult`. Sign conventions of the outputs
(:mod:`gaitdyn.conventions`): clinical angles (hip flexion +, knee flexion +, ankle
dorsiflexion +, degrees), net internal moments named after their positive direction
(``hip_r_extension_moment_Nm``, ``knee_r_extension_moment_Nm``,
``ankle_r_plantarflexion_moment_Nm``; also per kg of body mass), joint reaction forces of the
proximal segment on the distal one in ISB axes, ground reactions on the foot.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from gaitdyn.anthropometry import MASS_RANGE, check_subject, segment_parameters
from gaitdyn.conventions import (
    ANGLE_SIGNS,
    GRAVITY,
    GRAVITY_VECTOR,
    OPENSIM_COORDINATES,
    Side,
    column_name,
    parse_column,
    parse_joint,
)
from gaitdyn.dynamics import (
    ContactLoad,
    InverseDynamics,
    clinical_moments,
    frame_positions,
    planar_state,
    q_to_segments,
)
from gaitdyn.errors import FileFormatError, ModelError, NoGaitCycleError, SettingsError, SubjectParameterError
from gaitdyn.mocap import gaps, markersets
from gaitdyn.mocap.calibration import standing_mass, with_static
from gaitdyn.mocap.events import gait_cycles, plate_events, stride_outliers, unmatched, zeni_events
from gaitdyn.mocap.frames import apply_rotation, lab_to_isb
from gaitdyn.mocap.kinematics import angle_from_vertical, joint_angles, segment_angles
from gaitdyn.mocap.opensim import grf_from_table, read_sto
from gaitdyn.mocap.plate_filter import filter_wrench
from gaitdyn.mocap.readers import read_trial
from gaitdyn.mocap.trial import Event, Trial, centre_of_pressure
from gaitdyn.models import load, read_urdf
from gaitdyn.moments import opensim_inputs
from gaitdyn.moments.contacts import FootLoads, assign_plates, plate_cover
from gaitdyn.moments.options import MODELS, MomentsOptions
from gaitdyn.moments.planar import MODEL_KINDS, model_segment_angles, scale_to_landmarks
from gaitdyn.moments.result import Cycle, MomentsResult
from gaitdyn.moments.sanity import check_result_columns
from gaitdyn.moments.stances import force_contacts, kinetic_end, mask_off_plate
from gaitdyn.processing import filters

__all__ = ["MODELS", "MomentsResult", "compute_moments", "compute_moments_opensim", "foot_contact"]


def _filter_plate(plate, rate, cutoff):
    """Low-pass a plate's wrench by the contact rule of :mod:`gaitdyn.mocap.plate_filter`, then find its CoP.

    The wrench (force and moment about a fixed point) is linear in the loads, so its low-pass is
    the low-pass of what the foot did; filtering the centre of pressure instead (a ratio of moment
    to force) would distort it where the force rises from and falls to zero. The filtered load
    rises from zero before the plate's strike and returns to zero after its foot off (no step at
    the 20 N threshold); the filtered plate's threshold is the rule's floor (1 N). A plate its
    reader filtered already (an OpenSim force file, at its own rate) is left as it is.
    """
    if cutoff is None or plate.filtered_hz is not None:
        return plate
    normal = plate.normal
    force, moment, floor = filter_wrench(plate.force, plate.moment, normal, rate, cutoff, plate.cop_threshold)
    centre = plate.centre
    if not np.isfinite(centre).all():  # no corners (an OpenSim file): the floor through the CoP
        centre = np.nanmean(plate.cop, axis=0) if np.isfinite(plate.cop).any() else np.zeros(3)
    cop, free = centre_of_pressure(force, moment - np.cross(centre, force), centre, normal, floor)
    return dataclasses.replace(plate, force=force, moment=moment, free_moment=free, cop=cop, cop_threshold=floor,
                               filtered_hz=cutoff, unfiltered=plate)


def _mass_from_plates(loads: dict[str, FootLoads], time, events) -> float | None:
    """Body mass from one clean stance: 2 x vertical impulse / stride time / g."""
    dt = float(np.median(np.diff(time)))
    for side, foot in loads.items():
        strikes = sorted(e.time for e in events if e.label == "Foot Strike" and e.context == side)
        for _, a, b, clean in foot.contacts:
            if not clean:
                continue
            later = [s for s in strikes if s > time[b]]
            earlier = [s for s in strikes if s <= time[a] + 0.1]  # the filtered load starts up to ~1/(2 cutoff) early
            if not later or not earlier:
                continue
            stride = later[0] - earlier[-1]
            impulse = np.trapezoid(foot.force[a:b + 1, 1], dx=dt)
            return float(2 * impulse / stride / GRAVITY)
    return None


def _events(trial: Trial, lm: dict, sides) -> tuple[list[Event], list[str]]:
    """Plate events; then the file's own foot strikes and offs where no plate event is near (0.15 s); then
    Zeni's marker events where neither is (a lab's labelled events are its own, usually checked by hand)."""
    notes = []
    plate = plate_events(trial) if trial.forceplates else []
    kinds = {(label, side.value) for label in ("Foot Strike", "Foot Off") for side in sides}
    own = unmatched([e for e in trial.events if (e.label, e.context) in kinds], plate, window=0.15)
    known = plate + own
    pelvis = _mid_hip(lm) if len(sides) == 2 else lm[sides[0]]["hip"]
    out = list(known)
    for side in sides:
        out += unmatched(zeni_events(trial.time, lm[side]["heel"], lm[side]["toe"], pelvis, side=side.value), known,
                         window=0.15)
    if own:
        notes.append(f"{len(own)} gait event(s) from the file where no plate says")
    if not known:
        notes.append("no plate events: gait events from marker kinematics (Zeni et al. 2008)")
    return sorted(out, key=lambda e: e.time), notes


def _mid_hip(lm: dict) -> np.ndarray:
    return 0.5 * (lm[Side.RIGHT]["hip"] + lm[Side.LEFT]["hip"])


def _cycles(events, loads, time, sides, notes: list, unmeasured: dict) -> tuple[Cycle, ...]:
    """Every side's cycles; one more than 10 % off the median stride is flagged, with a note.

    A cycle on a plate whose next strike is off the plates has its kinetics end where that
    stance's NaN span (``unmeasured``: :func:`~gaitdyn.moments.stances.mask_off_plate`) begins, the
    filter's response before the strike (:attr:`Cycle.kinetic_end`), with a note.
    """
    out = []
    for side in sides:
        try:
            cyc = gait_cycles(events, side.value)
        except NoGaitCycleError:
            continue
        offs = np.sort([e.time for e in events if e.label == "Foot Off" and e.context == side])
        covered = plate_cover(loads[side], time)
        for t0, t1 in cyc:
            i = np.searchsorted(offs, t0, side="right")  # the first foot off after the strike, if before the next
            off = float(offs[i]) if i < len(offs) and offs[i] < t1 else None
            on = covered(t0, off)
            end = kinetic_end(unmeasured.get(side, []), t0, t1) if on else None
            if end is not None:
                notes.append(f"{side.value} cycle {t0:.2f}-{t1:.2f} s: its next strike is off the plates, its "
                             f"kinetics end {1000 * (t1 - end):.0f} ms before it ({end:.2f} s; the filter's response)")
            out.append(Cycle(side, float(t0), float(t1), off, on, kinetic_end=end))
    flags = stride_outliers([(c.start, c.end) for c in out])
    if out:
        median = float(np.median([c.duration for c in out]))
    for i, (c, bad) in enumerate(zip(out, flags, strict=True)):
        if bad:
            out[i] = dataclasses.replace(c, stride_ok=False)
            notes.append(f"{c.side.value} cycle {c.start:.2f}-{c.end:.2f} s lasts {c.duration:.2f} s, "
                         f"{100 * abs(c.duration / median - 1):.0f} % off the median stride {median:.2f} s: "
                         "left out of the means (check its events)")
    return tuple(out)


def foot_contact(model, q, lm_side, foot: FootLoads, k: str) -> ContactLoad:
    """The foot's ground load as a :class:`ContactLoad` on ``foot_<k>`` of ``model``.

    The centre of pressure is moved by the offset between the model's ankle (frame ``ajc_<k>`` at
    configurations ``q``) and the measured one (``lm_side["ankle"]``), so that its lever arm about
    the ankle is the measured one.
    """
    shift = np.zeros((len(q), 3))
    shift[:, :2] = frame_positions(model, q, f"ajc_{k}")[:, 0, :2] - lm_side["ankle"][:, :2]
    cop = foot.cop + shift
    cop[:, 2] = 0.0
    return ContactLoad(f"foot_{k}", force=foot.force, cop=cop, moment=foot.free_moment)


def _load_filter(options: MomentsOptions, rate: float):
    """The low-pass of the loads' share of each joint's moment (step 7), None without a cutoff or
    where the options filter the wrench instead."""
    if options.cutoff is None or options.load_filter != "joint":
        return None
    return lambda x: filters.butter(x, rate, cutoff=options.cutoff)


def _inverse(model, state, contacts, mass, columns, load_filter=None, unfiltered=()):
    """Inverse dynamics of one model; its moment and reaction columns go into ``columns``.

    With ``load_filter`` and the feet's ``unfiltered`` loads (one per contact), those loads' share
    of each joint's moment is computed frame by frame and then filtered (step 7); otherwise the
    (filtered) ``contacts`` are applied as they are.
    """
    contacts = list(contacts)
    if load_filter is not None and len(unfiltered) == len(contacts) > 0:
        result = InverseDynamics(model)(state.q, state.v, state.a, list(unfiltered), load_filter=load_filter)
    else:
        result = InverseDynamics(model)(state.q, state.v, state.a, contacts)
    columns.update(clinical_moments(result, body_mass=mass))
    for j, jn in enumerate(result.reaction_joint_names):
        if jn != "root":
            joint, side = parse_joint(jn)
            for a, axis in enumerate("xy"):
                columns[column_name(joint, side, f"reaction_F{axis}", "N")] = result.reaction_forces[:, j, a]
    return result


def _options(options: MomentsOptions | None, subject, keywords: dict) -> MomentsOptions:
    """The job's options: ``options`` (default ones), the old keywords, then the subject's size."""
    options = MomentsOptions() if options is None else options
    if not isinstance(options, MomentsOptions):
        raise SettingsError(f"options must be a MomentsOptions, got {type(options).__name__}")
    if keywords:
        options = options.replace(**keywords)
    if subject is not None:
        clash = [k for k in ("height", "mass") if getattr(options, k) not in (None, getattr(subject, k))]
        if clash:
            raise SubjectParameterError(f"{' and '.join(clash)} given both by the subject and the options: give one")
        options = options.replace(height=subject.height, mass=subject.mass, sex=subject.sex, table=subject.table)
    return options


def _calibrated(trial: Trial, options: MomentsOptions, notes: list) -> Trial:
    """The trial with the landmarks its static trial calibrates (same lab axes); the static's mass."""
    static = read_trial(options.static, cop_threshold=options.cop_threshold)
    trial, note = with_static(trial, static, options.markers)
    notes.append(note)
    if options.mass is None and trial.subject_mass is None:
        mass = standing_mass(static)
        if mass is not None:
            notes.append(f"body mass {mass:.2f} kg from the static trial's plates (mean vertical force / g)")
            trial = dataclasses.replace(trial, subject_mass=mass)
    return trial


def _to_isb(trial: Trial, mapping) -> tuple[Trial, str]:
    if trial.lab_to_isb is None or mapping is not None:
        rotation, report = lab_to_isb(trial, mapping)
        return apply_rotation(trial, rotation), report
    return trial, "the trial is in ISB axes already"


def _check_cutoff(cutoff, rate: float) -> None:
    if cutoff is not None and cutoff >= rate / 2:
        raise SettingsError(f"cutoff {cutoff:g} Hz must be below half the marker rate ({rate / 2:g} Hz)")


def _clean_landmarks(trial: Trial, options: MomentsOptions, notes: list) -> tuple[Trial, dict, object]:
    """Marker set, gaps filled (or the ends trimmed), landmarks, low-pass filtered: step 3."""
    ms = markersets.detect_markerset(trial.markers) if options.markers is None else \
        markersets.load_markerset(options.markers)
    notes.append(f"marker set: {ms.name}")
    needed = markersets.used_labels(ms, trial.markers)
    filled, left = gaps.fill_gaps(trial.markers, trial.point_rate, max_gap=options.max_gap, labels=needed,
                                  edges="raise")
    trial = dataclasses.replace(trial, markers=filled)
    if left:  # runs at the start or end (no longer than max_gap): keep the frames where every marker is seen
        n0, t_start, t_end = trial.n_frames, trial.time[0], trial.time[-1]
        trial = gaps.trim_to_valid(trial, needed)
        notes.append(f"skipped {n0 - trial.n_frames} frame(s) where markers are missing: kept "
                     f"{trial.time[0]:.2f}-{trial.time[-1]:.2f} s of {t_start:.2f}-{t_end:.2f} s")
    lm = markersets.landmarks(trial.markers, ms, hip_method=options.hip_method)
    _check_cutoff(options.cutoff, trial.point_rate)
    if options.cutoff is not None:
        for s in (s for s in Side if s in lm):
            lm[s] = {k: filters.butter(v, trial.point_rate, cutoff=options.cutoff) for k, v in lm[s].items()}
        if lm.get("trunk") is not None:
            lm["trunk"] = filters.butter(lm["trunk"], trial.point_rate, cutoff=options.cutoff)
    return trial, lm, ms


def _sides(lm: dict, options: MomentsOptions, ms) -> tuple[tuple[Side, ...], tuple[Side, ...]]:
    """The legs the markers give, and those to report."""
    all_sides = tuple(s for s in Side if s in lm)
    sides = all_sides if options.side == "both" else (Side.parse(options.side),)
    missing = [s.value for s in sides if s not in lm]
    if missing:
        raise SubjectParameterError(f"the marker set {ms.name!r} has no {', '.join(missing)} side")
    if MODEL_KINDS[options.model].whole_body and len(all_sides) < 2:
        raise SubjectParameterError(f"{options.model} needs both legs' markers; use --model leg3 for one leg")
    return all_sides, sides


def _foot_loads(trial: Trial, lm: dict, options: MomentsOptions, all_sides, notes: list) -> dict:
    """Each foot's ground reaction from the filtered plates (or none, when allowed): step 6."""
    plates = [_filter_plate(p, trial.point_rate, options.cutoff) for p in trial.forceplates]
    if options.allow_no_plates and not any(p.loaded.any() for p in plates):
        n = len(trial.time)
        notes.append("no plate contact: no ground reaction applied (swing-phase inverse dynamics only)")
        return {s: FootLoads(np.zeros((n, 3)), np.full((n, 3), np.nan), np.zeros((n, 3))) for s in all_sides}
    return assign_plates(plates, lm, trial.point_rate, sides=all_sides)


def _body_size(trial: Trial, loads, events, options: MomentsOptions) -> tuple[float, float, str]:
    """Mass (kg), height (m) and where the mass came from: step 2."""
    if options.mass is not None:
        mass, mass_source = options.mass, "argument"
    elif trial.subject_mass:
        mass, mass_source = float(trial.subject_mass), "file"
    else:
        mass, mass_source = _mass_from_plates(loads, trial.time, events), "plates"
        if mass is None:
            raise SubjectParameterError("no body mass given, none in the file, and no clean plate stance "
                                        "within a gait cycle to estimate it from: give --mass")
    height = options.height
    if height is None:
        if not trial.subject_height:
            raise SubjectParameterError("no height given and none in the file: give --height (m)")
        height = float(trial.subject_height)
    check_subject(height, mass, options.sex, options.table)
    return mass, height, mass_source


def _angle_columns(lm: dict, sides, whole_body: bool, n: int) -> dict:
    """Clinical joint angles (deg) of the reported legs, hip flexion from the HAT's line where known."""
    hat = None
    if lm.get("trunk") is not None and Side.LEFT in lm and Side.RIGHT in lm:
        hat = angle_from_vertical(_mid_hip(lm), lm["trunk"])
    elif whole_body:
        hat = np.zeros(n)
    out = {}
    for s in sides:
        ja = joint_angles(segment_angles(lm[s]), reference=hat)
        for joint, (word, _) in ANGLE_SIGNS.items():
            out[column_name(joint, s, word, "deg")] = np.rad2deg(ja[f"{joint}_{word}"])
    return out


def _ground_columns(loads, sides) -> dict:
    """Ground reaction (N) and centre of pressure (m) of the reported feet."""
    out = {}
    for s in sides:
        f, cop = loads[s].force, loads[s].cop
        for a, axis in enumerate("xyz"):
            out[column_name("grf", s, f"F{axis}", "N")] = f[:, a]
        for a, axis in enumerate("xz"):
            out[column_name("cop", s, axis, "m")] = cop[:, 2 * a]
    return out


def compute_moments(trial, subject=None, options: MomentsOptions | None = None, **keywords) -> MomentsResult:
    """Joint moments of a walking trial (see the module docstring for the steps).

    Parameters
    ----------
    trial : Trial or path
        A :class:`~gaitdyn.mocap.trial.Trial` or the path of a motion-capture file
        (:func:`gaitdyn.mocap.readers.read_trial`).
    subject : Subject, optional
        Height, mass, sex and table (:class:`gaitdyn.models.person.Subject`); default: the options'
        values, else the file's.
    options : MomentsOptions, optional
        Every other choice (model, sides, filtering, gaps, ...); default ``MomentsOptions()``.
    **keywords
        The fields of :class:`MomentsOptions` one by one (``cutoff=None``), applied over ``options``.

    Returns
    -------
    MomentsResult
        With ``options`` the settings the job ran with.

    Raises
    ------
    GaitdynError
        A subclass naming what was wrong: the file, markers, gaps, plates, subject or options.

    Examples
    --------
    >>> import gaitdyn as gd
    >>> r = gd.compute_moments("walk.c3d", gd.Subject(1.7, 70), gd.MomentsOptions(cutoff=8.0))  # doctest: +SKIP
    >>> r.moment("knee", "r", per_kg=True).max()  # doctest: +SKIP
    """
    options = _options(options, subject, keywords)
    source = None
    if not isinstance(trial, Trial):
        source = Path(trial)
        trial = read_trial(source, cop_threshold=options.cop_threshold, grf=options.grf, loads=options.loads,
                           cutoff=options.cutoff)
    elif options.grf is not None:
        raise SettingsError("grf names a force file for a TRC path; this trial was given already read")
    notes = []
    if options.static is not None:
        trial = _calibrated(trial, options, notes)
    trial, report = _to_isb(trial, options.lab_mapping)
    notes.insert(0, f"lab axes -> ISB: {report}")
    trial, lm, ms = _clean_landmarks(trial, options, notes)
    all_sides, sides = _sides(lm, options, ms)
    loads = _foot_loads(trial, lm, options, all_sides, notes)
    events, ev_notes = _events(trial, lm, all_sides)
    notes += ev_notes
    mass, height, mass_source = _body_size(trial, loads, events, options)
    notes.append(f"body mass {mass:.2f} kg ({mass_source}), height {height:.3f} m")
    params = scale_to_landmarks(segment_parameters(height, mass, options.sex, options.table), lm, sides=all_sides)

    kind = MODEL_KINDS[options.model]
    models, states, inverse, columns, model_cops = {}, {}, {}, {}, {}
    load_filter = _load_filter(options, trial.point_rate)
    for name, urdf, legs in kind.builds(params, all_sides, sides):
        pm = load(urdf, gravity=GRAVITY_VECTOR).model
        root, angles = model_segment_angles(lm, pm, side=legs[0])
        state = planar_state(pm, trial.time, root, angles)
        contacts = {s: foot_contact(pm, state.q, lm[s], loads[s], s.code) for s in legs}
        model_cops.update({s: c.cop for s, c in contacts.items()})
        models[name], states[name] = (urdf, pm), state
        unfiltered = [foot_contact(pm, state.q, lm[s], loads[s].unfiltered, s.code) for s in legs
                      if loads[s].unfiltered is not None]
        inverse[name] = _inverse(pm, state, contacts.values(), mass, columns, load_filter, unfiltered)
    if load_filter is not None and any(loads[s].unfiltered is not None for s in all_sides):
        notes.append(f"each joint's share of the ground reaction low-passed at {options.cutoff:g} Hz (the moments are "
                     "not the inverse dynamics of grf.mot; --load-filter wrench: they are)")
    columns = {k: v for k, v in columns.items() if parse_column(k).side in sides}
    columns = {**_angle_columns(lm, sides, kind.whole_body, len(trial.time)), **columns,
               **_ground_columns(loads, sides)}
    check_result_columns(trial.time, columns, "the force plates' calibration (FORCE_PLATFORM:CAL_MATRIX, "
                         "ANALOG:SCALE, OFFSET, GEN_SCALE) and the markers")
    columns, unmeasured = mask_off_plate(columns, inverse, trial.time, events, loads, sides, options.cutoff, notes)
    cycles = _cycles(events, loads, trial.time, sides, notes, unmeasured)
    for s in sides:
        mine = [c for c in cycles if c.side is s]
        on = [f"{c.start:.2f}-{c.end:.2f} s" for c in mine if c.on_plate and c.stride_ok]
        notes.append(f"{s.value}: {len(mine)} gait cycle(s), {len(on)} with the stance on a plate (kinetics)"
                     f"{': ' + ', '.join(on) if on else ''}")
    return MomentsResult(trial.time, columns, models, states, inverse, loads, lm, events, cycles, mass, height,
                         mass_source, params, sides, model_cops, notes, options, source)


def compute_moments_opensim(ik, grf, urdf, *, mass: float, cutoff: float | None = None) -> MomentsResult:
    """Joint moments from OpenSim files: coordinates (``ik.mot``) and ground reactions (``grf.mot``).

    The coordinates are those of the gaitdyn ``body7`` model in ``urdf`` under OpenSim's gait-model
    names (``pelvis_tilt`` = the HAT's angle, ``pelvis_tx``/``pelvis_ty`` = the mid-hip point,
    ``hip_flexion_r``, ``knee_angle_r`` (negative in flexion), ``ankle_angle_r``, ...), as
    :func:`gaitdyn.moments.outputs.write_outputs` writes them. The ground reactions (``r_``/``l_``
    or ``1_`` prefixed columns; the side from an ``r_``/``l_`` prefix, else the first foot is the
    right) act on the feet at their ``ground_force_p*``. With ``cutoff`` (Hz) the coordinates and
    forces are low-pass filtered first; by default they are taken as processed already.

    A foot's stances are its force above 20 N and, where no force event lies within 0.15 s, Zeni's
    events of the model's ``heel_<s>`` and ``toe_<s>`` frames (:func:`gaitdyn.moments.stances.force_contacts`,
    :func:`~gaitdyn.mocap.events.zeni_events`): a stance that no force covers is NaN in the kinetic
    columns (a ``grf.mot`` has zeros where no plate measured the foot, which would read as swing),
    widened by the filter's response, and the trial's ends, at ``cutoff`` or else at the cutoff that
    an ``ik.mot`` written by gaitdyn records (``gaitdyn_lowpass_hz`` in its header); another
    program's files do not say how they were filtered, and only the stances are masked.

    Examples
    --------
    >>> r = compute_moments_opensim("ik.mot", "grf.mot", "model.urdf", mass=70.0)  # doctest: +SKIP
    """
    lo, hi = MASS_RANGE
    if not (lo <= mass <= hi):
        raise SubjectParameterError(f"mass must be between {lo:g} and {hi:g} kg, got {mass!r}")
    ik_t, grf_t = read_sto(ik), read_sto(grf)
    text, pm = _urdf_model(urdf)
    _check_ik_coordinates(ik, ik_t.columns, pm)
    if len(ik_t.time) < 3:
        raise FileFormatError(f"{ik}: {len(ik_t.time)} rows; velocities and accelerations need at least 3")
    for table, path in ((ik_t, ik), (grf_t, grf)):
        opensim_inputs.check_values(table, path)
    grf_t = opensim_inputs.ground_on(ik_t.time, grf_t, grf)
    rate = (len(ik_t.time) - 1) / (ik_t.time[-1] - ik_t.time[0])
    vals = ik_t.angles_in_radians()
    q = np.empty((len(ik_t.time), pm.nq))
    th = vals["pelvis_tilt"]
    q[:, :4] = np.column_stack([vals["pelvis_tx"], vals["pelvis_ty"], np.cos(th), np.sin(th)])
    for j in range(2, pm.njoints):
        joint, side = parse_joint(pm.names[j])
        q[:, pm.idx_qs[j]] = vals[f"{OPENSIM_COORDINATES[joint]}_{side.code}"]
    root, angles = q_to_segments(pm, q)
    if cutoff is not None:
        root, angles = (filters.butter(x, rate, cutoff=cutoff) for x in (root, angles))
    state = planar_state(pm, ik_t.time, root, angles)
    loads, contacts = _opensim_feet(grf_t, grf, pm, rate, cutoff)
    columns = {}
    result = _inverse(pm, state, contacts, mass, columns)
    check_result_columns(ik_t.time, columns, f"{ik} and {grf} (inDegrees, units, every force column present)")
    notes = ["inputs: OpenSim coordinates and ground reactions"]
    known = force_contacts(loads, ik_t.time)
    events = sorted(known + _model_events(pm, state.q, ik_t.time, known, tuple(loads), urdf), key=lambda e: e.time)
    filtered_at = cutoff if cutoff is not None else opensim_inputs.lowpass_of(ik_t, ik)
    columns, _ = mask_off_plate(columns, {"body7": result}, ik_t.time, events, loads, tuple(loads), filtered_at,
                                notes)
    return MomentsResult(ik_t.time, columns, {"body7": (text, pm)}, {"body7": state}, {"body7": result}, loads,
                         {}, events, (), mass, float("nan"), "argument", None, tuple(loads),
                         {s: loads[s].cop for s in loads}, notes)


def _model_events(pm, q, time, known, sides, urdf) -> list[Event]:
    """Zeni's gait events of the model's heel and toe frames against its root (the mid-hip), where no
    event of the ground reactions (``known``) is within 0.15 s: the strikes and offs of stances that
    no force measured."""
    missing = [f"{p}_{s.code}" for s in sides for p in ("heel", "toe") if not pm.existFrame(f"{p}_{s.code}")]
    if missing:
        raise ModelError(f"{urdf}: no frame {missing[0]}: a gaitdyn body7 model has heel_ and toe_ frames, which "
                         "find the stances that no ground reaction covers")
    pelvis = np.zeros((len(q), 3))
    pelvis[:, :2] = q[:, :2]
    out = []
    feet = frame_positions(pm, q, *(f"{p}_{s.code}" for s in sides for p in ("heel", "toe")))
    for k, side in enumerate(sides):
        heel, toe = feet[:, 2 * k], feet[:, 2 * k + 1]
        out += unmatched(zeni_events(time, heel, toe, pelvis, side=side.value), known, window=0.15)
    return out


def _urdf_model(urdf) -> tuple[str, object]:
    """URDF text and its Pinocchio model, from text or a path (a path's errors name the file)."""
    given_text = isinstance(urdf, str) and urdf.lstrip().startswith("<")
    text = urdf if given_text else read_urdf(urdf)
    try:
        return text, load(text, gravity=GRAVITY_VECTOR).model
    except ModelError as exc:
        raise exc if given_text else ModelError(f"{urdf}: {exc}") from None


def _opensim_feet(grf_t, grf, pm, rate: float, cutoff: float | None) -> tuple[dict, list]:
    """Each foot's load from an OpenSim ground-reaction table (every foot of ``pm`` must have one)."""
    names = [c for c in grf_t.columns if c.endswith("ground_force_vx")]
    sides = [_grf_side(c, i) for i, c in enumerate(names)]
    unloaded = [s.value for s in Side if pm.existFrame(f"foot_{s.code}") and s not in sides]
    if unloaded:
        raise FileFormatError(f"{grf}: no ground-reaction columns for the {' and '.join(unloaded)} foot "
                              f"({unloaded[0][0].lower()}_ground_force_vx ...): give every foot's (zeros in swing)")
    loads, contacts = {}, []
    for side, plate in zip(sides, grf_from_table(grf_t), strict=True):
        force = filters.butter(plate.force, rate, cutoff=cutoff) if cutoff is not None else plate.force
        loaded = np.abs(force[:, 1]) > 0
        cop = np.where(loaded[:, None], plate.cop, np.nan)
        loads[side] = FootLoads(force, cop, np.nan_to_num(plate.free_moment))
        contacts.append(ContactLoad(f"foot_{side.code}", force=force, cop=cop, moment=loads[side].free_moment))
    return loads, contacts


def _check_ik_coordinates(path, columns, pm) -> None:
    """Refuse coordinates that are not those of the gaitdyn model (an OpenSim model's IK file)."""
    ours = {"pelvis_tilt", "pelvis_tx", "pelvis_ty"}
    for j in range(2, pm.njoints):
        joint, side = parse_joint(pm.names[j])
        ours.add(f"{OPENSIM_COORDINATES[joint]}_{side.code}")
    foreign = [c for c in columns if c not in ours]
    missing = sorted(ours - set(columns))
    if foreign or missing:
        raise FileFormatError(
            f"{path}: not the coordinates of this gaitdyn model ({', '.join((foreign or missing)[:4])} "
            f"{'are not its coordinates' if foreign else 'are missing'}); in an OpenSim model pelvis_tx/ty are the "
            "pelvis origin, not the hip centre. Run the markers instead: gaitdyn moments walk.trc --grf grf.mot "
            "[--loads ExternalLoads.xml]")


def _grf_side(column: str, index: int) -> Side:
    """The foot of a ground-reaction column: its ``r_``/``l_`` prefix, else right for the first plate."""
    for side in Side:
        if f"{side.code}_ground" in column:
            return side
    return (Side.RIGHT, Side.LEFT)[index]
