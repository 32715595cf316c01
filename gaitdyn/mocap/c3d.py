"""C3D reader on top of ezc3d.

What the reader does with the file, in order:

- markers: POINT:LABELS (+ LABELS2, LABELS3 …) truncated to POINT:USED, empty labels named
  ``POINT<i>``, repeated labels made unique with ``_2``, ``_3`` suffixes; converted to metres with
  POINT:UNITS; samples with a negative residual are NaN (ezc3d's convention). Labels listed in
  POINT:ANGLES/FORCES/MOMENTS/POWERS are model outputs, not markers: they go to
  :attr:`Trial.model_outputs`, unconverted.
- time: ``(first_frame + i) / point_rate`` with ezc3d's 0-based first frame (header first field −
  1), the clock of EVENT:TIMES (a Vicon file with first frame 62 starts at 0.62 s).
- force platforms (Types 2, 3, 4) through ``ezc3d.c3d(path, extract_forceplat_data=True)``:
  ezc3d returns force and moment in the lab axes, the moment about the plate's surface centre
  (ezc3d negates FORCE_PLATFORM:ORIGIN when its z > 0 so that the origin always points from the
  transducer up to the surface; the files in the test suite have z ≤ 0, so nothing is flipped).
  Units: force must be N; the moment unit is force unit × POINT:UNITS (``Nmm`` for mm), which the
  reader checks against ANALOG:UNITS of the plate channels. The force is made the reaction ON
  THE SUBJECT: the plate normal is oriented towards the markers (the body is above the plate) and
  the force is negated if its mean loaded component along that normal is negative. The stored
  moment is about the lab origin.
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
import struct
from pathlib import Path

import numpy as np

from gaitdyn.conventions import Side
from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.labels import LENGTH_UNITS, unique_labels
from gaitdyn.mocap.trial import Event, ForcePlate, Trial, centre_of_pressure
from gaitdyn.processing.filters import resample_to_points

__all__ = ["read_c3d", "unique_labels", "LENGTH_UNITS"]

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


def _check_magic(path: Path):
    if not path.is_file():
        raise FileFormatError(f"{path}: no such file; give the path of a .c3d file")
    with open(path, "rb") as fh:
        head = fh.read(512)
    if len(head) < 512 or head[1] != 0x50:
        raise FileFormatError(
            f"{path}: not a C3D file (byte 2 of the header is not 0x50); "
            "check the file name or re-export it from the capture software"
        )
    with open(path, "rb") as fh:
        fh.seek(max(head[0] - 1, 0) * 512)
        phead = fh.read(4)
    endian = ">" if len(phead) == 4 and phead[3] == 86 else "<"  # 86: MIPS, big-endian
    first, last = struct.unpack(endian + "HH", head[6:10])
    return last - first + 1 if 0 < first <= last < 65535 else None


def _check_size(path, params, header, n_frames):
    """Raise when the file is shorter than its parameters say (ezc3d reads what is there)."""
    start = int(np.ravel(_param(params, "POINT", "DATA_START", [0]))[0])
    scale = float(np.ravel(_param(params, "POINT", "SCALE", [-1.0]))[0])
    if start <= 0:
        return
    word = 4 if scale < 0 else 2
    n_points = int(header["points"]["size"])
    n_analog = int(header["analogs"]["size"]) * int(
        round(header["analogs"]["frame_rate"] / header["points"]["frame_rate"])
        if header["analogs"]["size"] else 0
    )
    need = (start - 1) * 512 + n_frames * (4 * n_points + n_analog) * word
    have = path.stat().st_size
    if have < need:
        raise FileFormatError(
            f"{path}: truncated: {have} bytes, but its parameters describe {n_frames} frames "
            f"needing {need} bytes; re-export or re-copy the file"
        )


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


def _plate(pl, k, params, analog_units, markers_mean, ratio, n_frames, threshold, path):
    ptype = int(np.ravel(_param(params, "FORCE_PLATFORM", "TYPE"))[k])
    pos_unit = str(pl["unit_position"]).strip()
    if pos_unit not in LENGTH_UNITS:
        raise FileFormatError(f"{path}: plate {k + 1}: unknown position unit {pos_unit!r}")
    if str(pl["unit_force"]).strip() != "N":
        raise FileFormatError(f"{path}: plate {k + 1}: force unit {pl['unit_force']!r}, not N")
    lscale = LENGTH_UNITS[pos_unit]
    channels = np.asarray(_param(params, "FORCE_PLATFORM", "CHANNEL"))
    channels = channels.reshape(channels.shape[0], -1)[:, k] - 1
    units = [analog_units[c] if c < len(analog_units) else "" for c in channels]
    n_force = 8 if ptype == 3 else 3
    expect_m = "N" + pos_unit
    for j, u in enumerate(units[:6] if ptype != 3 else units):
        want = "N" if (ptype == 3 or j < n_force) else expect_m
        if u.strip() and u.strip().replace("·", "").replace(".", "") != want:
            raise FileFormatError(
                f"{path}: plate {k + 1} (type {ptype}) channel {channels[j] + 1} is in {u!r}, "
                f"expected {want!r}; uncalibrated (V) or mixed units are not supported"
            )
    force = resample_to_points(np.asarray(pl["force"], float).T, ratio)[:n_frames]
    moment = resample_to_points(np.asarray(pl["moment"], float).T, ratio)[:n_frames] * lscale
    corners = np.asarray(pl["corners"], float).T * lscale
    centre = corners.mean(axis=0)
    n = np.cross(corners[0] - corners[1], corners[0] - corners[3])
    n /= np.linalg.norm(n)
    if markers_mean is not None and np.dot(markers_mean - centre, n) < 0:
        n = -n  # the body is above the plate
    fn = force @ n
    loaded = np.abs(fn) > threshold
    if loaded.any() and np.mean(fn[loaded]) < 0:  # ezc3d gave the force on the plate
        force, moment, fn = -force, -moment, -fn
    cop, free = centre_of_pressure(force, moment, centre, n, threshold)
    moment = moment + np.cross(centre, force)  # about the lab origin
    origin = np.asarray(pl["origin"], float) * lscale
    return ForcePlate(force, moment, free, cop, corners, origin, ptype, threshold)


def read_c3d(path, *, cop_threshold: float = 20.0) -> Trial:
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
    c = _open(path)
    params, header = c["parameters"], c["header"]
    rate = float(header["points"]["frame_rate"])
    first = int(header["points"]["first_frame"])
    pts = np.asarray(c["data"]["points"], float)
    n = pts.shape[2]
    markers, outputs, output_units = _points(path, params, pts)
    analogs, analog_units, analog_rate, channel_units = _analogs(params, header, c["data"]["analogs"])
    ratio = analog_rate / rate if analog_rate else 1
    mean_pos = _mean_position(markers)
    plates = [_plate(pl, k, params, channel_units, mean_pos, ratio, n, cop_threshold, path)
              for k, pl in enumerate(c["data"].get("platform", []))]
    mass, height = _subject(params)
    return Trial(
        markers=markers, point_rate=rate, time=(first + np.arange(n)) / rate, analogs=analogs,
        analog_rate=analog_rate, forceplates=plates, events=_events(params), subject_mass=mass,
        subject_height=height, source=path, lab_to_isb=None, analog_units=analog_units, model_outputs=outputs,
        model_output_units=output_units, parameters=_processing(params),
    )


def _open(path: Path):
    """ezc3d's reading of the file (plates extracted), checked against the header for truncation."""
    import ezc3d

    n_header = _check_magic(path)
    try:
        c = ezc3d.c3d(str(path), extract_forceplat_data=True)
    except Exception as exc:  # ezc3d raises RuntimeError/OSError/ValueError
        try:
            c = ezc3d.c3d(str(path))
        except Exception:
            raise FileFormatError(f"{path}: cannot be read as C3D ({exc})") from exc
        raise FileFormatError(f"{path}: force platforms cannot be read ({exc})") from exc
    header = c["header"]
    n_expected = int(header["points"]["last_frame"]) - int(header["points"]["first_frame"]) + 1
    if n_header is not None:  # ezc3d rewrites its header to the frames it could read
        n_expected = max(n_expected, n_header)
    _check_size(path, c["parameters"], header, n_expected)
    n = np.asarray(c["data"]["points"]).shape[2]
    if n < n_expected:
        raise FileFormatError(f"{path}: truncated: {n} of {n_expected} frames could be read; re-export the file")
    return c


def _points(path: Path, params, pts: np.ndarray):
    """Markers (m) and the model outputs stored as points (file units) with their units."""
    labels = unique_labels(_all_labels(params, "POINT", pts.shape[1]))
    unit = str((_param(params, "POINT", "UNITS", ["mm"]) or ["mm"])[0]).strip() or "mm"
    if unit not in LENGTH_UNITS:
        raise FileFormatError(f"{path}: POINT:UNITS {unit!r} is not a length unit")
    output_units = {}
    for group, ukey in (("ANGLES", "ANGLE_UNITS"), ("FORCES", "FORCE_UNITS"),
                        ("MOMENTS", "MOMENT_UNITS"), ("POWERS", "POWER_UNITS")):
        u = str((_param(params, "POINT", ukey, [""]) or [""])[0]).strip()
        output_units.update({str(s).strip(): u for s in (_param(params, "POINT", group, []) or [])})
    xyz = pts[:3].transpose(1, 2, 0)  # (labels, N, 3)
    outputs = {lab: xyz[i].copy() for i, lab in enumerate(labels) if lab in output_units}
    markers = {lab: xyz[i] * LENGTH_UNITS[unit] for i, lab in enumerate(labels) if lab not in output_units}
    return markers, outputs, {k: v for k, v in output_units.items() if k in outputs}


def _analogs(params, header, data):
    """Analog channels by unique label, their units, the analog rate (None without analogs) and the
    unit of every channel in file order (what the plates' channel numbers index)."""
    an = np.asarray(data, float)
    if not an.size:
        return {}, {}, None, []
    an = an[0]
    labels = unique_labels(_all_labels(params, "ANALOG", an.shape[0]), prefix="ANALOG")
    units = [str(u).strip() for u in (_param(params, "ANALOG", "UNITS", []) or [])]
    units += [""] * (len(labels) - len(units))
    return ({lab: an[i] for i, lab in enumerate(labels)}, {lab: units[i] for i, lab in enumerate(labels)},
            float(header["analogs"]["frame_rate"]), units)


def _mean_position(markers: dict):
    """Mean of every seen marker sample (m), None when no marker is ever seen."""
    finite = np.concatenate(list(markers.values()) or [np.zeros((0, 3))])
    finite = finite[np.isfinite(finite).all(axis=1)]
    return finite.mean(axis=0) if len(finite) else None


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
