"""Write a C3D file with ezc3d's public API: markers, analog channels, Type-2 plates, events, subject.

What is written (the reader, :func:`gaitdyn.mocap.c3d.read_c3d`, reads the same fields back):

- POINT: one label per marker, positions in ``point_unit`` (default mm) from metres, float
  storage (POINT:SCALE -1); a NaN sample is stored with residual -1 (missing) and reads back NaN.
- ANALOG: one channel per entry of ``analogs`` in file units (ANALOG:UNITS as given), scale 1,
  at ``analog_rate`` = an integer multiple of the point rate.
- FORCE_PLATFORM (Type 2): CORNERS (mm, lab), ORIGIN (mm, plate axes), CHANNEL (1-based analog
  indices of Fx, Fy, Fz, Mx, My, Mz), ZERO, TYPE, USED, integers stored as INT.
- EVENT: ``(label, context, time_s)`` through ``ezc3d.c3d.add_event`` (times as
  ``[minutes, seconds]`` rows, minutes 0).
- PROCESSING: Bodymass (kg) and Height (mm), when given.
- Long trials: the header's frame fields are 16-bit, so above 65,535 frames the header says
  65535, POINT:FRAMES holds 65535 (ezc3d writes -1, i.e. 0xFFFF) and TRIAL:ACTUAL_START_FIELD /
  ACTUAL_END_FIELD hold the first and last frame as two 16-bit words (low word first), the C3D
  manual's convention (read by the ``c3d`` package, BTK and Vicon).

The file is written whole or not at all (:func:`gaitdyn.io.atomic_write`).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from gaitdyn.errors import InputShapeError
from gaitdyn.io import atomic_write

__all__ = ["PLATE_CHANNELS", "write_c3d"]

#: Analog channels of a Type-2 plate, in FORCE_PLATFORM:CHANNEL order.
PLATE_CHANNELS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
#: Largest frame count the 16-bit header (and POINT:FRAMES) can hold.
HEADER_MAX_FRAMES = 65535
_UNIT_SCALE = {"mm": 1000.0, "cm": 100.0, "m": 1.0}


def _int_parameter(c, group: str, name: str, values) -> None:
    """Add an INT parameter (``ezc3d.c3d.add_parameter`` stores integer arrays as FLOAT)."""
    from ezc3d import ezc3d as ez

    arr = np.asarray(values, dtype=np.int64)
    if arr.size and (arr.min() < -32768 or arr.max() > 65535):
        raise InputShapeError(f"C3D {group}:{name}: {arr.min()}..{arr.max()} does not fit 16 bits")
    words = np.where(arr > 32767, arr - 65536, arr)  # the same 16 bits, as ezc3d's signed INT
    par = ez.Parameter(name)
    par.set(ez.VecInt([int(x) for x in words.reshape(-1, order="F")]), list(arr.shape) or [1])
    c["parameters"].add_parameter(group, par)


def _points(markers: dict, unit: str):
    """(4, M, N) homogeneous points in ``unit`` and (1, M, N) residuals (-1 where missing)."""
    scale = _UNIT_SCALE.get(unit)
    if scale is None:
        raise InputShapeError(f"write_c3d: point_unit {unit!r} must be one of {', '.join(_UNIT_SCALE)}")
    shapes = {lab: np.shape(m) for lab, m in markers.items()}
    if len(set(shapes.values())) != 1 or len(next(iter(shapes.values()))) != 2 or next(iter(shapes.values()))[1] != 3:
        raise InputShapeError(f"write_c3d: every marker must be (N, 3) with the same N, got {shapes}")
    xyz = np.stack([np.asarray(m, dtype=float) for m in markers.values()])  # (M, N, 3)
    ok = np.isfinite(xyz).all(axis=2)
    pts = np.ones((4,) + xyz.shape[:2])
    pts[:3] = np.where(ok[..., None], xyz, 0.0).transpose(2, 0, 1) * scale
    return pts, np.where(ok, 0.0, -1.0)[None]


def _analogs(c, analogs: dict, units: dict, n: int, rate: float, analog_rate: float | None):
    labels = list(analogs)
    if not labels:
        return
    ratio = (analog_rate or rate) / rate
    data = np.stack([np.asarray(analogs[lab], dtype=float) for lab in labels])
    if abs(ratio - round(ratio)) > 1e-9 or data.shape != (len(labels), n * round(ratio)):
        raise InputShapeError(f"write_c3d: analogs must be ({n} frames x an integer ratio) samples each at "
                              f"{analog_rate} Hz; got {data.shape[1]} samples for a ratio {ratio:g}")
    c["parameters"]["ANALOG"]["RATE"]["value"] = [float(rate * round(ratio))]
    c["parameters"]["ANALOG"]["LABELS"]["value"] = labels
    c["parameters"]["ANALOG"]["DESCRIPTIONS"]["value"] = [""] * len(labels)
    c.add_parameter("ANALOG", "UNITS", [str(units.get(lab, "")) for lab in labels])
    c.add_parameter("ANALOG", "SCALE", np.ones(len(labels)))
    c.add_parameter("ANALOG", "GEN_SCALE", 1.0)
    c["data"]["analogs"] = data[None]


def _plates(c, plates, analog_labels: list):
    if not plates:
        return
    chan = []
    for k, p in enumerate(plates):
        missing = [lab for lab in p["channels"] if lab not in analog_labels]
        if len(p["channels"]) != 6 or missing:
            raise InputShapeError(f"write_c3d: plate {k + 1} needs 6 analog channels (Fx..Mz), missing {missing}")
        chan.append([analog_labels.index(lab) + 1 for lab in p["channels"]])
    _int_parameter(c, "FORCE_PLATFORM", "USED", [len(plates)])
    _int_parameter(c, "FORCE_PLATFORM", "TYPE", [2] * len(plates))
    _int_parameter(c, "FORCE_PLATFORM", "ZERO", [1, 0])
    _int_parameter(c, "FORCE_PLATFORM", "CHANNEL", np.array(chan).T)  # (6, n_plates)
    corners = np.stack([np.asarray(p["corners"], float).T * 1000.0 for p in plates], -1)  # (3, 4, n)
    c.add_parameter("FORCE_PLATFORM", "CORNERS", corners)
    c.add_parameter("FORCE_PLATFORM", "ORIGIN", np.stack([np.asarray(p["origin"], float) * 1000.0
                                                          for p in plates], -1))


def _long_trial(c, n: int):
    """TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD as (low, high) 16-bit words for > 65,535 frames."""
    if n > HEADER_MAX_FRAMES:
        _int_parameter(c, "TRIAL", "ACTUAL_START_FIELD", [1, 0])
        _int_parameter(c, "TRIAL", "ACTUAL_END_FIELD", [n & 0xFFFF, n >> 16])


def write_c3d(path, markers: dict, rate: float, *, analogs: dict | None = None, analog_rate: float | None = None,
              analog_units: dict | None = None, plates=(), events=(), subject_mass: float | None = None,
              subject_height: float | None = None, point_unit: str = "mm") -> Path:
    """Write a C3D file (see the module docstring for what goes where).

    Parameters
    ----------
    path : str or Path
        The file to write (replaced atomically).
    markers : dict of str to array_like, shape (N, 3)
        Marker positions in the file's (lab) axes, m; NaN where missing.
    rate : float
        Point (marker) rate, Hz.
    analogs : dict of str to array_like, shape (N * ratio,), optional
        Analog channels in file units (e.g. N and N·mm for plates).
    analog_rate : float, optional
        Analog rate, Hz: an integer multiple of ``rate`` (default ``rate``).
    analog_units : dict of str to str, optional
        ANALOG:UNITS per channel (default empty).
    plates : sequence of dict, optional
        Type-2 plates: ``corners`` (4, 3) m in lab axes (FORCE_PLATFORM:CORNERS order), ``origin``
        (3,) m in plate axes (transducer to surface centre) and ``channels``: the 6 analog labels
        of Fx, Fy, Fz, Mx, My, Mz.
    events : sequence of (str, str, float), optional
        ``(label, context, time_s)``, e.g. ``("Foot Strike", "Right", 0.22)``.
    subject_mass, subject_height : float, optional
        PROCESSING:Bodymass (kg) and PROCESSING:Height (written in mm from m).
    point_unit : {"mm", "cm", "m"}
        POINT:UNITS of the stored positions.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputShapeError
        Markers of different lengths, analogs not an integer multiple of the frames, a plate
        naming channels that are not written, or an unknown unit.

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np
    >>> from gaitdyn.mocap.c3d import read_c3d
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "one.c3d"
    >>> _ = write_c3d(p, {"HEEL": np.full((5, 3), 0.25)}, 100.0, events=[("Foot Strike", "Left", 0.02)])
    >>> t = read_c3d(p)
    >>> t.markers["HEEL"][0].tolist(), t.point_rate, round(t.events[0].time, 6)
    ([0.25, 0.25, 0.25], 100.0, 0.02)
    """
    import ezc3d

    if not markers:
        raise InputShapeError("write_c3d: at least one marker is needed")
    pts, residuals = _points(markers, point_unit)
    n = pts.shape[2]
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [float(rate)]
    c["parameters"]["POINT"]["LABELS"]["value"] = list(markers)
    c["parameters"]["POINT"]["DESCRIPTIONS"]["value"] = [""] * len(markers)
    c.add_parameter("POINT", "UNITS", point_unit)
    c["data"]["points"] = pts
    c["data"]["meta_points"] = {"residuals": residuals}
    _analogs(c, analogs or {}, analog_units or {}, n, float(rate), analog_rate)
    _plates(c, plates, list(analogs or {}))
    for label, context, time in events:
        c.add_event([0.0, float(time)], context=context, label=label)
    if subject_mass is not None:
        c.add_parameter("PROCESSING", "Bodymass", float(subject_mass))
    if subject_height is not None:
        c.add_parameter("PROCESSING", "Height", float(subject_height) * 1000.0)
    _long_trial(c, n)
    path = Path(path)
    with tempfile.TemporaryDirectory() as tmp, atomic_write(path, "wb") as fh:
        c.write(str(Path(tmp) / "trial.c3d"))
        fh.write((Path(tmp) / "trial.c3d").read_bytes())
    return path
