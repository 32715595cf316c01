"""C3D reader: numpy reads the header, the parameters, the data section and the plates.

What the reader does with the file, in order:

- structure: the header and parameter section are checked record by record
  (:func:`gaitdyn.mocap.c3d_check.check_c3d`), then the parameter values (rates, scales, plate
  types and channels: :func:`~gaitdyn.mocap.c3d_check.check_parameters`);
- header, parameters and data section (points and analogs) through
  :mod:`gaitdyn.mocap.c3d_block`, in one pass each (ezc3d's reader, which builds an object per
  frame, cost most of the reading time; the test suite holds the two readers equal on every
  real recording): every frame is read, past 65,535 too (TRIAL:ACTUAL_START/END_FIELD), and a
  file shorter than its parameters describe is refused;
- markers: POINT:LABELS (+ LABELS2, LABELS3 …) truncated to POINT:USED, empty labels named
  ``POINT<i>``, repeated labels made unique with ``_2``, ``_3`` suffixes; converted to metres with
  POINT:UNITS; samples with a negative residual, stored as exactly (0, 0, 0), not finite or more
  than 10 km from the lab origin (damaged data) are NaN. Labels
  listed in POINT:ANGLES/FORCES/MOMENTS/POWERS are model outputs, not markers: they go to
  :attr:`Trial.model_outputs`, unconverted.
- time: ``(first_frame − 1 + i) / point_rate`` with the header's 1-based first frame, the clock
  of EVENT:TIMES (a Vicon file with first frame 63 starts at 0.62 s).
- force platforms (Types 1-4, Kistler's 8 channels, CAL_MATRIX) computed from the analog values
  by :func:`gaitdyn.mocap.forceplates.plate_wrenches`: force and moment about the plate's surface
  centre in the lab axes and SI units (every unit spelling mapped; a unit that cannot be
  established is an error naming the parameter). The force is made the reaction ON THE SUBJECT:
  the plate normal is oriented towards the markers (the body is above the plate) and the force
  is negated if its mean loaded component along that normal is negative. The stored moment is
  about the lab origin. A plate force beyond 20 kN (no human load) is refused as a calibration
  error; a loaded plate's geometry must be a plate's
  (:func:`~gaitdyn.mocap.c3d_check.check_plate_geometry`).
- rates: analog-derived plate data are brought to the point rate by a boxcar mean over one
  point period centred on each point frame (:func:`gaitdyn.processing.filters.resample_to_points`);
  the centre of pressure and free moment are then computed from the resampled force and moment
  (never averaged themselves), and set to NaN where the vertical force is at most the threshold.
- events: EVENT:CONTEXTS/LABELS/TIMES, times as [minutes, seconds] rows; an empty label with a
  context such as ``LHS``/``RTO`` becomes ('Foot Strike', 'Left') / ('Foot Off', 'Right').
- PROCESSING:Bodymass (kg) and Height (mm when > 3, else m) become subject mass and height.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from gaitdyn.conventions import CONTACT_N, Side
from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.c3d_block import read_block, read_head
from gaitdyn.mocap.c3d_check import check_parameters, check_plate_geometry
from gaitdyn.mocap.forceplates import plate_wrenches
from gaitdyn.mocap.labels import LENGTH_UNITS, missing_if_damaged, unique_labels
from gaitdyn.mocap.trial import Event, ForcePlate, Trial, centre_of_pressure
from gaitdyn.processing.filters import resample_to_points

__all__ = ["read_c3d", "unique_labels", "LENGTH_UNITS"]

#: N: no human load on a force plate reaches it (about 25 body weights); more is a calibration error.
MAX_PLATE_FORCE = 20e3

_SHORT_EVENTS = {"HS": "Foot Strike", "FS": "Foot Strike", "TO": "Foot Off", "FO": "Foot Off"}


def _param(params, group, name, default=None):
    try:
        return params[group][name]["value"]
    except KeyError:
        return default


def _all_labels(params, group, used):
    labels = list(_param(params, group, "LABELS", []) or [])
    k = 2
    while len(labels) < used and _param(params, group, f"LABELS{k}") is not None:
        labels += list(_param(params, group, f"LABELS{k}"))
        k += 1
    labels = labels[:used]
    labels += [""] * (used - len(labels))
    return labels


def _events(params) -> list[Event]:
    used = int(np.ravel(_param(params, "EVENT", "USED", [0]))[0] or 0)
    if used == 0:
        return []
    contexts = list(_param(params, "EVENT", "CONTEXTS", []) or [])
    labels = list(_param(params, "EVENT", "LABELS", []) or [])
    times = np.asarray(_param(params, "EVENT", "TIMES", []), dtype=float)
    if times.ndim == 1:  # a single row: seconds only
        times = np.vstack([np.zeros_like(times), times])
    seconds = 60.0 * times[0] + times[1]
    events = []
    for i in range(min(used, seconds.size)):
        ctx = contexts[i].strip() if i < len(contexts) else ""
        lab = labels[i].strip() if i < len(labels) else ""
        m = re.fullmatch(r"([LR])(HS|FS|TO|FO)", ctx.upper())
        if not lab and m:
            ctx, lab = Side.parse(m.group(1)).value, _SHORT_EVENTS[m.group(2)]
        events.append(Event(lab, ctx, float(seconds[i])))
    return sorted(events, key=lambda e: e.time)


def _plate(w, markers_mean, ratio, n_frames, threshold, path, start, rate):
    """A :class:`ForcePlate` at the point rate from a plate's analog-rate wrench (on the plate).

    ``start`` is the first point frame's time (s), that of the first analog sample; ``rate`` the
    point rate (Hz).
    """
    force = resample_to_points(w.force, ratio)[:n_frames]
    moment = resample_to_points(w.moment, ratio)[:n_frames]
    _check_plate(force, w, threshold, path)
    centre, n = w.centre, w.axes[:, 2].copy()
    if markers_mean is not None and np.dot(markers_mean - centre, n) < 0:
        n = -n  # the body is above the plate
    fn = force @ n
    loaded = np.abs(fn) > threshold
    fine = w.force @ n
    if loaded.any() and np.mean(fn[loaded]) < 0:  # the plate measured the force on itself
        force, moment, fn, fine = -force, -moment, -fn, -fine
    cop, free = centre_of_pressure(force, moment, centre, n, threshold)
    moment = moment + np.cross(centre, force)  # about the lab origin
    fine_time = start + np.arange(len(fine)) / (ratio * rate)
    return ForcePlate(force, moment, free, cop, w.corners, w.origin, w.type, threshold,
                      fine_time=fine_time, fine_vertical=fine)


def _check_plate(force, w, threshold, path) -> None:
    """Refuse a plate force (N, point rate) no human load gives, and a loaded plate's impossible geometry.

    Unused plates may carry garbage geometry (one of the ezc3d test files does): only a plate
    that is ever loaded has its corners and origin checked.
    """
    peak = np.linalg.norm(force, axis=1) if len(force) else np.zeros(1)
    if not (peak <= MAX_PLATE_FORCE).all():
        at = int(np.argmax(~(peak <= MAX_PLATE_FORCE)))
        raise FileFormatError(
            f"{path}: plate {w.index + 1} reads {peak[at]:.3g} N at frame {at + 1} (no human load exceeds "
            f"{MAX_PLATE_FORCE:g} N): check FORCE_PLATFORM:CAL_MATRIX and ANALOG:SCALE, OFFSET, GEN_SCALE")
    if (peak > threshold).any():
        check_plate_geometry(w.corners, w.origin, w.index, str(path), plate_type=w.type)


def read_c3d(path, *, cop_threshold: float = CONTACT_N) -> Trial:
    """Read a C3D file into a :class:`~gaitdyn.mocap.trial.Trial` (lab axes, SI units).

    Parameters
    ----------
    path : str or Path
        The C3D file.
    cop_threshold : float, optional
        Vertical force (N) above which a plate counts as loaded; the centre of pressure and free
        moment are NaN elsewhere. Default 20 N.

    Returns
    -------
    Trial
        Markers in m, forces in N, moments in N·m, time in s; ``lab_to_isb`` is None.

    Raises
    ------
    FileFormatError
        The file is not C3D, is truncated, or its plates use units the reader cannot convert.

    Examples
    --------
    >>> trial = read_c3d("walk.c3d")  # doctest: +SKIP
    >>> trial.forceplates[0].force.shape == (trial.n_frames, 3)  # doctest: +SKIP
    True
    """
    path = Path(path)
    params, xyz, analog_values, first = _open(path)
    rate = _scalar(params, "POINT", "RATE")
    n = xyz.shape[0]
    if n == 0:
        raise FileFormatError(f"{path}: no frames (check the header's first and last frame)")
    markers, outputs, output_units = _points(path, params, xyz)
    analogs, analog_units, analog_rate = _analogs(params, analog_values)
    ratio = analog_rate / rate if analog_rate else 1
    mean_pos = _mean_position(markers)
    start = (first - 1) / rate
    plates = [_plate(w, mean_pos, ratio, n, cop_threshold, path, start, rate)
              for w in plate_wrenches(params, analog_values, source=path)]
    mass, height = _subject(params)
    return Trial(
        markers=markers, point_rate=rate, time=start + np.arange(n) / rate, analogs=analogs,
        analog_rate=analog_rate, forceplates=plates, events=_events(params), subject_mass=mass,
        subject_height=height, source=path, lab_to_isb=None, analog_units=analog_units, model_outputs=outputs,
        model_output_units=output_units, parameters=_processing(params),
    )


def _open(path: Path):
    """The file's parameters, its points (N, used, 3) and analogs (channels, samples), first frame."""
    params, header = read_head(path)  # checked record by record first (c3d_check)
    unit = str((_param(params, "POINT", "UNITS", ["mm"]) or ["mm"])[0]).strip() or "mm"
    check_parameters(params, header, str(path), LENGTH_UNITS.get(unit, 1e-3))
    if _scalar(params, "POINT", "RATE") is None or _scalar(params, "POINT", "RATE") <= 0:
        raise FileFormatError(f"{path}: POINT:RATE is missing or not positive")
    xyz, analogs, first = read_block(path, params)
    return params, xyz, analogs, first


def _points(path: Path, params, xyz: np.ndarray):
    """Markers (m) and the model outputs stored as points (file units) with their units."""
    labels = unique_labels(_all_labels(params, "POINT", xyz.shape[1]))
    unit = str((_param(params, "POINT", "UNITS", ["mm"]) or ["mm"])[0]).strip() or "mm"
    if unit not in LENGTH_UNITS:
        raise FileFormatError(f"{path}: POINT:UNITS {unit!r} is not a length unit")
    output_units = {}
    for group, ukey in (("ANGLES", "ANGLE_UNITS"), ("FORCES", "FORCE_UNITS"),
                        ("MOMENTS", "MOMENT_UNITS"), ("POWERS", "POWER_UNITS")):
        u = str((_param(params, "POINT", ukey, [""]) or [""])[0]).strip()
        output_units.update({str(s).strip(): u for s in (_param(params, "POINT", group, []) or [])})
    outputs, markers = {}, {}
    for i, lab in enumerate(labels):  # views of the block's contiguous columns, no copies
        if lab in output_units:
            outputs[lab] = xyz[:, i]
        else:
            column = xyz[:, i]
            with np.errstate(over="ignore"):  # a damaged sample (1e38 mm): missing
                column *= LENGTH_UNITS[unit]
            markers[lab] = missing_if_damaged(column, copy=False)
    return markers, outputs, {k: v for k, v in output_units.items() if k in outputs}


def _analogs(params, an: np.ndarray):
    """Analog channels by unique label, their units and the analog rate (None without analogs)."""
    if not an.size:
        return {}, {}, None
    labels = unique_labels(_all_labels(params, "ANALOG", an.shape[0]), prefix="ANALOG")
    units = [str(u).strip() for u in (_param(params, "ANALOG", "UNITS", []) or [])]
    units += [""] * (len(labels) - len(units))
    return ({lab: an[i] for i, lab in enumerate(labels)}, {lab: units[i] for i, lab in enumerate(labels)},
            _scalar(params, "ANALOG", "RATE"))


def _mean_position(markers: dict):
    """Mean of every seen marker sample (m), None when no marker is ever seen."""
    total, count = np.zeros(3), 0
    for xyz in markers.values():
        seen = np.isfinite(xyz).all(axis=1)
        total += xyz[seen].sum(axis=0)
        count += int(seen.sum())
    return total / count if count else None


def _scalar(params, group, name):
    value = _param(params, group, name)
    return float(np.ravel(value)[0]) if value is not None and np.size(value) else None


def _subject(params) -> tuple[float | None, float | None]:
    """PROCESSING:Bodymass (kg) and Height (mm when > 3, else m); None when absent or not positive."""
    mass, height = _scalar(params, "PROCESSING", "Bodymass"), _scalar(params, "PROCESSING", "Height")
    if height is not None and height > 3.0:
        height /= 1000.0
    return (mass if mass is not None and mass > 0 else None), (height if height is not None and height > 0 else None)


def _processing(params) -> dict:
    """Every scalar PROCESSING value, in the file's units."""
    extra = {}
    for key, val in (params.get("PROCESSING") or {}).items():
        v = val.get("value") if isinstance(val, dict) else None
        if v is not None and np.size(v) == 1 and not isinstance(v, list):
            extra[key] = float(np.ravel(v)[0])
    return extra
