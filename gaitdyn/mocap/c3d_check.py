"""Check a C3D file's structure before the native reader sees it.

ezc3d trusts what a file's header and parameter section say about themselves: a parameter whose
dimension count is 255, or whose dimensions multiply to more bytes than the file holds, makes it
read past its buffers, and the process dies with a segmentation fault that no ``try`` can catch.
This module walks the header and the parameter section in Python (a few hundred records, a few
microseconds each) and refuses, with a :class:`~gaitdyn.errors.FileFormatError` naming the byte
offset and the record, anything that the C3D format (c3d.org, *The C3D File Format User Guide*,
2008) does not allow:

- the header block (512 bytes): byte 2 is 0x50; the parameter section starts at a block inside
  the file; the data start block lies after the parameter section and inside the file;
- the parameter section: its first block is inside the file, its block count keeps it inside the
  file, its processor type is 84 (Intel), 85 (DEC) or 86 (MIPS);
- every record: a group id and a name of the stated length; a parameter's data type is -1
  (char), 1 (byte), 2 (int16) or 4 (float); at most 7 dimensions (the format's limit); its data
  and description end inside the section, and its offset to the next record moves forward and stays
  inside the section.

Validating first, rather than reading in a child process, keeps one process and costs nothing on a
good file; the rules only restate the format, so no valid file is refused (every file of the test
suite's real recordings passes).

Examples
--------
>>> import struct
>>> check_c3d_bytes(b"\\x02\\x00" + bytes(510))  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
gaitdyn.errors.FileFormatError: <bytes>: not a C3D file (byte 2 of the header is 0x00, not 0x50)
"""

from __future__ import annotations

import math
import os
import struct
from pathlib import Path
from typing import NamedTuple

import numpy as np

from gaitdyn.errors import FileFormatError

__all__ = ["Record", "check_c3d", "check_c3d_bytes", "check_parameters", "check_plate_geometry", "checked_section",
           "iter_records", "parameter_section"]

BLOCK = 512
#: C3D data types: code -> bytes per element.
_TYPES = {-1: 1, 1: 1, 2: 2, 4: 4}
_PROCESSORS = {84: "<", 85: "<", 86: ">"}  # Intel, DEC (little-endian words), MIPS (big-endian)
MAX_DIMENSIONS = 7


def check_c3d(path: str | os.PathLike) -> None:
    """Raise :class:`~gaitdyn.errors.FileFormatError` when ``path`` is not a well-formed C3D file.

    Reads the header and the parameter section only (not the frames).

    Parameters
    ----------
    path : str or path
        The file.
    """
    checked_section(path)


def checked_section(path: str | os.PathLike) -> tuple[bytes, bytes, str]:
    """The header block, the parameter section and its struct byte order, checked as in :func:`check_c3d`."""
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(f"{path}: no such file; give the path of a .c3d file")
    size = path.stat().st_size
    try:
        with open(path, "rb") as fh:
            head = fh.read(BLOCK)
            section = b""
            if len(head) == BLOCK and 1 <= head[0] and (head[0] - 1) * BLOCK + 4 <= size:
                fh.seek((head[0] - 1) * BLOCK)
                phead = fh.read(4)
                n_blocks = phead[2] if len(phead) == 4 else 0
                fh.seek((head[0] - 1) * BLOCK)
                section = fh.read(max(n_blocks, 1) * BLOCK)
    except OSError as exc:
        raise FileFormatError(f"{path}: cannot be read ({exc.strerror})") from None
    _check(head, section, size, str(path))
    return head, section[:section[2] * BLOCK], _PROCESSORS[section[3]]


def check_c3d_bytes(content: bytes, name: str = "<bytes>") -> None:
    """:func:`check_c3d` on the bytes of a whole file."""
    start, section, _ = parameter_section(content)
    _check(content[:BLOCK], section, len(content), name)


def parameter_section(content: bytes) -> tuple[int, bytes, str]:
    """The parameter section of a C3D file's bytes: (byte offset, bytes, struct byte order).

    Whatever the header claims, clipped to the file; the byte order is ``"<"`` unless the
    section's processor byte says MIPS (86).
    """
    start = (content[0] - 1) * BLOCK if content and content[0] >= 1 else 0
    n_blocks = content[start + 2] if start + 4 <= len(content) else 0
    processor = content[start + 3] if start + 4 <= len(content) else 0
    return start, content[start:start + max(n_blocks, 1) * BLOCK], _PROCESSORS.get(processor, "<")


def _check(head: bytes, section: bytes, size: int, name: str) -> None:
    if len(head) < BLOCK:
        raise FileFormatError(f"{name}: not a C3D file (shorter than its 512-byte header)")
    if head[1] != 0x50:
        raise FileFormatError(f"{name}: not a C3D file (byte 2 of the header is 0x{head[1]:02x}, not 0x50)")
    start_block = head[0]
    if start_block < 2 or len(section) < 4:
        raise FileFormatError(f"{name}: damaged C3D header: the parameter section starts at block {start_block}, "
                              f"outside the {size}-byte file")
    n_blocks, processor = section[2], section[3]
    if processor not in _PROCESSORS:
        raise FileFormatError(f"{name}: damaged C3D parameter section: processor type {processor} "
                              "(byte 4 of the section) is not 84, 85 or 86")
    end = (start_block - 1 + n_blocks) * BLOCK
    if n_blocks < 1 or end > size or len(section) < n_blocks * BLOCK:
        raise FileFormatError(f"{name}: damaged C3D parameter section: {n_blocks} blocks from block {start_block} "
                              f"run past the end of the {size}-byte file")
    endian = _PROCESSORS[processor]
    data_start = struct.unpack(endian + "H", head[16:18])[0]
    if data_start * BLOCK > size + BLOCK or (data_start and data_start < start_block + n_blocks):
        raise FileFormatError(f"{name}: damaged C3D header: the data start at block {data_start} is inside the "
                              f"parameter section or past the end of the file")
    for _ in iter_records(section[:n_blocks * BLOCK], endian, name, (start_block - 1) * BLOCK):
        pass


class Record(NamedTuple):
    """One record of a C3D parameter section, as :func:`iter_records` finds it.

    ``group`` is the record's group id (negative for a group, positive for a parameter);
    ``data`` is the byte offset of a parameter's values in the section (``None`` for a group),
    ``dtype`` their C3D type and ``dims`` their dimensions.
    """

    name: str
    group: int
    offset: int
    dtype: int | None
    dims: tuple
    data: int | None


def iter_records(section: bytes, endian: str, name: str = "<bytes>", base: int = 0):
    """Yield the :class:`Record` s of a parameter section, raising on the first malformed one.

    ``section`` starts at the section's 4-byte header; ``base`` is its byte offset in the file
    (for the messages).
    """
    pos, n = 4, len(section)
    while pos + 2 <= n:
        length = abs(struct.unpack("b", section[pos:pos + 1])[0])
        group = struct.unpack("b", section[pos + 1:pos + 2])[0]
        where = f"{name}: damaged C3D parameter at byte {base + pos}"
        if length == 0 or group == 0:
            return  # the last record
        head_end = pos + 2 + length + 2
        if head_end > n:
            raise FileFormatError(f"{where}: its name runs past the parameter section")
        label = section[pos + 2:pos + 2 + length].decode("latin-1")
        offset = struct.unpack(endian + "h", section[head_end - 2:head_end])[0]
        body, dtype, dims, data = head_end, None, (), None
        if group > 0:  # a parameter: type, dimensions, data
            if body + 2 > n:
                raise FileFormatError(f"{where} ({label}): its type runs past the parameter section")
            dtype = struct.unpack("b", section[body:body + 1])[0]
            ndim = section[body + 1]
            if dtype not in _TYPES:
                raise FileFormatError(f"{where} ({label}): data type {dtype} is not -1, 1, 2 or 4")
            if ndim > MAX_DIMENSIONS:
                raise FileFormatError(f"{where} ({label}): {ndim} dimensions (the C3D format allows at most "
                                      f"{MAX_DIMENSIONS})")
            if body + 2 + ndim > n:
                raise FileFormatError(f"{where} ({label}): its dimensions run past the parameter section")
            dims = tuple(section[body + 2:body + 2 + ndim])
            count = 1
            for d in dims:
                count *= d
            data = body + 2 + ndim
            body = data + count * _TYPES[dtype]
            if body > n:
                raise FileFormatError(f"{where} ({label}): its data ({count} values of type {dtype}) run past the "
                                      "parameter section")
        if body + 1 > n or body + 1 + section[body] > n:
            raise FileFormatError(f"{where} ({label}): its description runs past the parameter section")
        yield Record(label, group, pos, dtype, dims, data)
        if offset == 0:
            return  # ends the chain
        nxt = head_end - 2 + offset
        if offset < 0 or nxt <= pos or nxt > n:
            raise FileFormatError(f"{where} ({label}): its link to the next record ({offset} bytes) leaves the "
                                  "parameter section")
        pos = nxt


#: Physical ranges of the values :func:`check_parameters` checks.
MAX_POINT_RATE = 1e5  # Hz
MAX_ANALOG_RATE = 1e6  # Hz
MAX_PLATE_SIDE = 5.0  # m
MIN_PLATE_SIDE = 0.05  # m
MAX_PLATE_ORIGIN = 0.5  # m, transducer to surface centre
PLATE_TYPES = (1, 2, 3, 4)


def _values(params, group, name):
    try:
        return np.asarray(params[group][name]["value"])
    except (KeyError, TypeError):
        return None


def _finite(params, group, name, where, *, nonzero=False):
    v = _values(params, group, name)
    if v is None or v.size == 0 or v.dtype.kind not in "iuf":
        return v
    v = v.astype(float)
    if not np.isfinite(v).all():
        raise FileFormatError(f"{where}: {group}:{name} holds a non-finite value; re-export the file")
    if nonzero and (v == 0).any():
        raise FileFormatError(f"{where}: {group}:{name} holds a zero; re-export the file")
    return v


def check_parameters(params: dict, header: dict, where: str, length_scale: float) -> None:
    """Refuse C3D parameters whose values no recording could have.

    Parameters
    ----------
    params, header : dict
        The parameters and header block as :mod:`gaitdyn.mocap.c3d_block` (or ezc3d) gives them.
    where : str
        The file, for the messages.
    length_scale : float
        Metres per POINT:UNITS (plate geometry is in those units).

    Raises
    ------
    FileFormatError
        A rate that is not finite and positive (or an analog rate not a whole multiple of the point
        rate), a negative POINT:USED or ANALOG:USED, a non-finite or zero scale, a non-finite
        offset, non-finite plate geometry or calibration (see also :func:`check_plate_geometry`),
        a plate type other than 1-4, a plate channel that does not exist, non-finite event times.
    """
    rate = _rate(params, header, "POINT", "points", MAX_POINT_RATE, where)
    for group in ("POINT", "ANALOG"):
        count = _values(params, group, "USED")
        if count is not None and count.size and count.dtype.kind in "iuf" and np.ravel(count)[0] < 0:
            raise FileFormatError(f"{where}: {group}:USED is {np.ravel(count)[0]:g}, not a count of "
                                  f"{group.lower()} channels; re-export the file")
    used = _values(params, "ANALOG", "USED")
    n_analog = int(np.ravel(used)[0]) if used is not None and used.size and used.dtype.kind in "iu" else 0
    n_analog = max(n_analog, int(header["analogs"]["size"]))
    if n_analog:
        arate = _rate(params, header, "ANALOG", "analogs", MAX_ANALOG_RATE, where)
        ratio = arate / rate
        if ratio < 1 - 1e-6 or abs(ratio - round(ratio)) > 1e-6:
            raise FileFormatError(f"{where}: the analog rate {arate:g} Hz is not a whole multiple of the point rate "
                                  f"{rate:g} Hz (ANALOG:RATE, POINT:RATE)")
    _finite(params, "POINT", "SCALE", where, nonzero=True)
    for name in ("SCALE", "OFFSET"):
        _finite(params, "ANALOG", name, where)
    _finite(params, "ANALOG", "GEN_SCALE", where, nonzero=True)
    _finite(params, "EVENT", "TIMES", where)
    _check_plates(params, where, length_scale, n_analog)


def _rate(params, header, group, key, most, where) -> float:
    """The rate (Hz) of ``group`` as both the header and the group's RATE parameter give it, checked."""
    rates = [float(header[key]["frame_rate"])]
    given = _values(params, group, "RATE")
    if given is not None and given.size and given.dtype.kind in "iuf":
        rates.append(float(np.ravel(given)[0]))
    for rate in rates:
        if not (math.isfinite(rate) and 0 < rate <= most):
            raise FileFormatError(f"{where}: the {group.lower()} rate {rate:g} Hz ({group}:RATE) is not a "
                                  "sampling rate")
    return rates[-1]


def _check_plates(params, where, length_scale, n_analog) -> None:
    types = _values(params, "FORCE_PLATFORM", "TYPE")
    if types is None or types.size == 0:
        return
    used = _values(params, "FORCE_PLATFORM", "USED")
    n = int(np.ravel(used)[0]) if used is not None and used.size else types.size
    for k, t in enumerate(np.ravel(types)[:n]):
        if int(t) not in PLATE_TYPES:
            raise FileFormatError(f"{where}: plate {k + 1} is of type {int(t)}; gaitdyn reads types 1-4 "
                                  "(FORCE_PLATFORM:TYPE)")
    if n and not n_analog:
        rate = _values(params, "ANALOG", "RATE")
        shown = f"{float(np.ravel(rate)[0]):g} Hz" if rate is not None and rate.size else "missing"
        raise FileFormatError(f"{where}: {n} force plate(s) but no analog samples to read them from "
                              f"(ANALOG:RATE {shown}, ANALOG:USED)")
    channels = _values(params, "FORCE_PLATFORM", "CHANNEL")
    if channels is not None and channels.size and n_analog:
        ch = channels.reshape(channels.shape[0], -1)[:, :n] if channels.ndim > 1 else channels.reshape(-1, 1)
        bad = np.argwhere((ch < 1) | (ch > n_analog))
        if bad.size:
            j, k = bad[0]
            raise FileFormatError(f"{where}: plate {k + 1} reads analog channel {int(ch[j, k])}, but the file has "
                                  f"{n_analog} (FORCE_PLATFORM:CHANNEL)")
    for name in ("CORNERS", "ORIGIN", "CAL_MATRIX"):
        _finite(params, "FORCE_PLATFORM", name, where)


def check_plate_geometry(corners, origin, k: int, where: str, *, plate_type: int = 2) -> None:
    """Refuse a loaded plate whose geometry no force plate has.

    Parameters
    ----------
    corners : array, shape (4, 3)
        The plate's corners, m.
    origin : array, shape (3,)
        The transducer origin relative to the surface centre, m (not used for Type 1 plates,
        whose channels give the centre of pressure directly).
    k : int
        The plate's 0-based index, for the message.
    where : str
        The file.

    Some files carry garbage geometry for plates that record nothing (one of the ezc3d test files
    does), so call this for the plates that are loaded.
    """
    c = np.asarray(corners, float)
    sides = np.linalg.norm(c - np.roll(c, -1, axis=0), axis=1)
    if not (np.isfinite(sides).all() and MIN_PLATE_SIDE <= sides.min() and sides.max() <= MAX_PLATE_SIDE):
        raise FileFormatError(f"{where}: plate {k + 1}'s corners give sides of {np.nanmin(sides):.3g} to "
                              f"{np.nanmax(sides):.3g} m, not a force plate (FORCE_PLATFORM:CORNERS)")
    far = float(np.linalg.norm(origin))
    if plate_type != 1 and not far <= MAX_PLATE_ORIGIN:
        raise FileFormatError(f"{where}: plate {k + 1}'s transducer origin lies {far:.3g} m from its "
                              f"surface centre (more than {MAX_PLATE_ORIGIN} m: FORCE_PLATFORM:ORIGIN)")
