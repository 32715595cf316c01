"""The header, parameter section and 3-D point and analog data section of a C3D file, read with numpy.

ezc3d's reader parses every frame into C++ objects before it hands them over (about 0.8 s per
trial-minute, more than all the rest of reading a trial) and stops at 65,535 frames; this module
reads the header words, the parameter records (after :mod:`gaitdyn.mocap.c3d_check` has walked
them) and the data block they describe, in one pass each, as the C3D standard lays them out
(c3d.org, *The C3D File Format User Guide*, "The 3D Point and Analog Data Section"): from
block POINT:DATA_START, frame after frame, POINT:USED points of four words (X, Y, Z and the
residual/camera word) followed by ``ratio × ANALOG:USED`` analog samples; words are 16-bit
integers when POINT:SCALE > 0 (positions × POINT:SCALE) and 32-bit floats when it is negative
(positions as stored); the processor type in the parameter section's 4th byte (84 Intel, 85 DEC,
86 MIPS) gives the byte order and float format (a DEC float is the IEEE single with its 16-bit
halves swapped, times 4).

- A point whose residual word is negative is missing (NaN), as in ezc3d; so is one stored as
  exactly (0, 0, 0), which is how some exporters (Qualisys) write an unseen marker.
- Analog values are ``(raw − ANALOG:OFFSET) · ANALOG:SCALE · ANALOG:GEN_SCALE`` (ANALOG:FORMAT
  ``UNSIGNED`` reads the integers as unsigned).
- The frame count: the header's 16-bit frame fields, or, past 65,535 frames, TRIAL:
  ACTUAL_START_FIELD / ACTUAL_END_FIELD (two 16-bit words, low first), as the C3D manual has it;
  a file shorter than that is an error, never a silently shorter trial.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.c3d_check import checked_section, iter_records

__all__ = ["read_block", "read_head", "read_header", "read_parameters", "frame_count"]

_TYPES = {1: "i1", 2: "i2", 4: "f4"}


def _value(params, group, name, default=None):
    try:
        return params[group][name]["value"]
    except (KeyError, TypeError):
        return default


def _scalar(params, group, name, default):
    v = np.ravel(np.asarray(_value(params, group, name, [default]), float))
    return float(v[0]) if v.size else float(default)


def _field(params, name):
    v = np.ravel(np.asarray(_value(params, "TRIAL", name, []), float)).astype(np.int64)
    if v.size == 0:
        return None
    return int(v[0] & 0xFFFF) + (int(v[1] & 0xFFFF) << 16 if v.size > 1 else 0)


def frame_count(path, params) -> tuple[int, int]:
    """``(first_frame, n_frames)`` from the header, or TRIAL fields when the trial is longer.

    ``first_frame`` is 1-based, as the header stores it.
    """
    with open(path, "rb") as fh:
        head = fh.read(512)
        fh.seek(max(head[0] - 1, 0) * 512)
        proc = fh.read(4)
    endian = ">" if len(proc) == 4 and proc[3] == 86 else "<"
    first, last = struct.unpack(endian + "HH", head[6:10])
    start, end = _field(params, "ACTUAL_START_FIELD"), _field(params, "ACTUAL_END_FIELD")
    if start is not None and end is not None and end > last:
        first, last = start, end
    return first, last - first + 1


def _words(buf: bytes, kind: str, proc: int, count: int):
    """``count`` words of ``buf`` as float64 values (a DEC float divided by 4)."""
    out = _stored(buf, kind, proc, count).astype(float)
    return out / 4.0 if kind == "f" and proc == 85 else out


def _stored(source, kind: str, proc: int, count: int) -> np.ndarray:
    """``count`` data words of ``source`` (bytes, or an open file at the words) as stored: 32-bit floats
    (a DEC float made IEEE, not yet divided by 4) or ``kind`` integers (``i2``, ``u2``), in the
    processor's byte order; no float64 copy of the file."""
    read = np.frombuffer if isinstance(source, (bytes, bytearray, memoryview)) else np.fromfile
    if kind == "f" and proc == 85:  # DEC: swap the 16-bit halves
        halves = read(source, "<u2", count * 2).reshape(-1, 2)[:, ::-1]
        return np.ascontiguousarray(halves).view("<f4").ravel()
    return read(source, (">" if proc == 86 else "<") + ("f4" if kind == "f" else kind), count)


def _numbers(buf: bytes, kind: str, proc: int, count: int):
    if kind == "i1":
        return np.frombuffer(buf, "i1", count).astype(np.int64)
    out = _words(buf, "f" if kind == "f4" else kind, proc, count)
    return out if kind == "f4" else out.astype(np.int64)


def _decode(data: bytes, q: int, ptype: int, dims: list, proc: int):
    """A parameter's value starting at byte ``q``: strings for type -1, else an array (Fortran order)."""
    if ptype == -1:
        width = dims[0] if dims else 1
        count = int(np.prod(dims[1:])) if len(dims) > 1 else 1
        text = data[q:q + width * count].decode("latin-1")
        value = [text[k * width:(k + 1) * width].rstrip(" \x00") for k in range(count)]
        return value[:1] if len(dims) <= 1 else value
    count = int(np.prod(dims)) if dims else 1
    value = _numbers(data[q:q + count * abs(ptype)], _TYPES[abs(ptype)], proc, count)
    return value.reshape(dims, order="F") if dims else value.reshape(1)


def read_header(path) -> dict:
    """The rates and counts of a C3D file's header block, laid out as ezc3d's ``c["header"]``.

    ``{"points": {"size", "frame_rate", "first_frame", "last_frame"}, "analogs": {"size",
    "frame_rate"}}``: words 2 (points), 3 (analog samples per frame), 4-5 (first and last
    frame, 1-based in the file, 0-based here as in ezc3d), 10 (analog samples per channel and
    frame) and 11-12 (the frame rate, Hz, a float in the processor's format).

    Examples
    --------
    >>> read_header("walk.c3d")["points"]["frame_rate"]  # doctest: +SKIP
    100.0
    """
    head, section, endian = checked_section(path)
    return _header(head, section, endian)


def read_head(path) -> tuple[dict, dict]:
    """``(read_parameters(path), read_header(path))``, the file's first blocks read and checked once."""
    path = Path(path)
    head, section, endian = checked_section(path)
    return _parameters(head, section, endian, path), _header(head, section, endian)


def _header(head: bytes, section: bytes, endian: str) -> dict:
    points, per_frame, first, last = struct.unpack(endian + "HHHH", head[2:10])
    by_frame = struct.unpack(endian + "H", head[18:20])[0]
    rate = float(_words(head[20:24], "f", section[3], 1)[0])
    return {"points": {"size": points, "frame_rate": rate, "first_frame": first - 1, "last_frame": last - 1},
            "analogs": {"size": per_frame // by_frame if by_frame else 0, "frame_rate": by_frame * rate}}


def read_parameters(path) -> dict:
    """The parameter section of a C3D file, as ``{GROUP: {NAME: {'value': ..., 'type': ...}}}``.

    Values are laid out as ezc3d gives them: numbers as arrays of the parameter's dimensions
    (first index fastest, Fortran order), characters as a list of strings (the first dimension
    is the string length, trailing blanks removed), a scalar as a 1-element array.

    Raises
    ------
    FileFormatError
        Not a C3D file, or a parameter section that breaks the format
        (:func:`gaitdyn.mocap.c3d_check.checked_section`).

    Examples
    --------
    >>> read_parameters("walk.c3d")["POINT"]["RATE"]["value"]  # doctest: +SKIP
    array([100.])
    """
    path = Path(path)
    return _parameters(*checked_section(path), path)


def _parameters(head: bytes, section: bytes, endian: str, path: Path) -> dict:
    proc = section[3]
    groups, names, pending = {}, {}, []
    try:
        for rec in iter_records(section, endian, str(path), (head[0] - 1) * 512):
            name = rec.name.strip()
            if rec.group < 0:
                names[-rec.group] = name
                groups.setdefault(name, {})
            else:
                value = _decode(section, rec.data, rec.dtype, list(rec.dims), proc)
                pending.append((rec.group, name, {"value": value, "type": rec.dtype}))
    except (ValueError, IndexError, KeyError) as exc:
        raise FileFormatError(f"{path}: the parameter section cannot be read ({exc})") from exc
    for gid, name, entry in pending:
        groups.setdefault(names.get(gid, f"GROUP{gid}"), {})[name] = entry
    return groups


def read_block(path, params):
    """Points and analogs of a C3D file's data section.

    Parameters
    ----------
    path : str or Path
    params : dict
        The file's parameters (:func:`read_parameters`, or ezc3d's ``c3d['parameters']``).

    Returns
    -------
    points : ndarray, shape (n_frames, POINT:USED, 3)
        Positions in POINT:UNITS, NaN where missing.
    analogs : ndarray, shape (ANALOG:USED, n_frames × ratio)
        Analog values in ANALOG:UNITS.
    first_frame : int
        1-based first frame (the header's).

    Raises
    ------
    FileFormatError
        The file is shorter than its parameters describe.

    Examples
    --------
    >>> points, analogs, first = read_block("walk.c3d", read_parameters("walk.c3d"))  # doctest: +SKIP
    """
    path = Path(path)
    with open(path, "rb") as fh:
        head = fh.read(512)
        fh.seek(max(head[0] - 1, 0) * 512)
        proc = fh.read(4)[3]
    first, n = frame_count(path, params)
    if n < 0:
        raise FileFormatError(f"{path}: damaged header: its last frame comes before its first")
    n_points = int(_scalar(params, "POINT", "USED", 0))
    n_analog = int(_scalar(params, "ANALOG", "USED", 0))
    point_rate = _scalar(params, "POINT", "RATE", 0.0)
    analog_rate = _scalar(params, "ANALOG", "RATE", 0.0)
    ratio = int(round(analog_rate / point_rate)) if n_analog and point_rate > 0 else 0
    scale = _scalar(params, "POINT", "SCALE", -1.0)
    unsigned = str((_value(params, "ANALOG", "FORMAT", ["SIGNED"]) or ["SIGNED"])[0]).strip().upper() == "UNSIGNED"
    kind, size = ("f", 4) if scale < 0 else ("i2", 2)
    per_frame = 4 * n_points + ratio * n_analog
    start = (int(_scalar(params, "POINT", "DATA_START", 0)) - 1) * 512
    need = start + n * per_frame * size
    if path.stat().st_size < need:
        raise FileFormatError(f"{path}: truncated: {path.stat().st_size} bytes, but its parameters describe {n} "
                              f"frames needing {need} bytes; re-export or re-copy the file")
    with open(path, "rb") as fh:
        fh.seek(start)
        raw = _stored(fh, kind, proc, n * per_frame).reshape(n, per_frame)
    dec = 0.25 if kind == "f" and proc == 85 else 1.0  # a DEC float is 4 times its IEEE reading
    pts = raw[:, :4 * n_points].reshape(n, n_points, 4)
    xyz = np.empty((n_points, n, 3))  # each point's (n, 3) samples contiguous: the reader keeps them as they are
    xyz[:] = pts[..., :3].transpose(1, 0, 2)
    factor = abs(scale) if kind == "i2" else dec
    if factor != 1.0:  # IEEE floats are positions as stored
        xyz *= factor
    xyz = xyz.transpose(1, 0, 2)
    xyz[(pts[..., 3] < 0) | (pts[..., :3] == 0).all(axis=2)] = np.nan
    an_raw = raw[:, 4 * n_points:]
    if kind == "i2" and unsigned:
        an_raw = an_raw.view(an_raw.dtype.str.replace("i", "u"))
    analogs = an_raw.reshape(n * ratio, n_analog).T * dec if n_analog else np.zeros((0, n * ratio))
    if n_analog:
        def per_channel(name, default):
            v = np.ravel(np.asarray(_value(params, "ANALOG", name, []), float))
            return np.concatenate([v, np.full(max(n_analog - v.size, 0), default)])[:n_analog]

        gen = _scalar(params, "ANALOG", "GEN_SCALE", 1.0)
        analogs = (analogs - per_channel("OFFSET", 0.0)[:, None]) * (per_channel("SCALE", 1.0) * gen)[:, None]
    return xyz, analogs, first
