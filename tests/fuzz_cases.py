"""Deterministic malformed inputs for the fuzz suite (``tests/test_fuzz.py``).

Each generator takes the bytes or text of a real, valid file and returns ``(name, content)``
pairs: the same seed always gives the same cases, so a failure can be reproduced by name.

- C3D: truncations; byte flips in the header, the parameter section and the frames; parameters
  (rates, counts, scales, plate geometry and calibration, events, subject data) and header words
  set to zero, negative, huge and non-finite values; non-finite samples; the dimension-count byte of
  a parameter set to 255 (a crash of the native reader before the reader checked it).
- OpenSim text (MOT/STO): header fields (``nRows``, ``nColumns``, ``inDegrees``, ``endheader``)
  missing or malformed, columns dropped, cells set to huge, non-finite or non-numeric values,
  time running backwards or repeated, rows cut short, empty and binary files.
- TRC (OpenSim markers): the header values (``DataRate``, ``NumFrames``, ``NumMarkers``, ``Units``)
  missing or malformed, a marker's columns or label dropped, cells set to huge, non-finite or
  non-numeric values, time running backwards or stuck, rows cut short, empty and binary files.
- URDF: masses and inertias that are negative, zero, non-finite or not physically possible,
  entity declarations, mesh paths leaving the model's folder, a path in place of the XML, a BOM,
  bytes that are not UTF-8, an empty file.
"""

from __future__ import annotations

import random
import re
import struct

from gaitdyn.mocap.c3d_check import iter_records, parameter_section

BLOCK = 512

#: (group, parameter) values to tamper with, and the values written into them.
C3D_TARGETS = [
    ("POINT", "RATE"), ("POINT", "USED"), ("POINT", "SCALE"), ("POINT", "DATA_START"), ("POINT", "FRAMES"),
    ("ANALOG", "RATE"), ("ANALOG", "USED"), ("ANALOG", "SCALE"), ("ANALOG", "GEN_SCALE"), ("ANALOG", "OFFSET"),
    ("FORCE_PLATFORM", "USED"), ("FORCE_PLATFORM", "TYPE"), ("FORCE_PLATFORM", "CHANNEL"),
    ("FORCE_PLATFORM", "ORIGIN"), ("FORCE_PLATFORM", "CORNERS"), ("FORCE_PLATFORM", "CAL_MATRIX"),
    ("EVENT", "USED"), ("EVENT", "TIMES"), ("PROCESSING", "BODYMASS"), ("PROCESSING", "HEIGHT"),
]
FLOATS = [0.0, -1.0, 1e30, float("inf")]  # NaN: the header floats and samples below
INTS = [0, -1, 32767]
#: Header words (1-based 16-bit words) and float words of the C3D header.
HEADER_WORDS = {"points": 2, "analog": 3, "first_frame": 4, "last_frame": 5, "data_start": 9, "ratio": 10}
HEADER_FLOATS = {"scale": 7, "rate": 11}


def _records(content: bytes) -> tuple[int, str, dict]:
    """{(GROUP, NAME): Record} of a valid file, upper-case names."""
    start, section, endian = parameter_section(content)
    groups, params = {}, {}
    records = list(iter_records(section, endian))
    for r in records:
        if r.group < 0:
            groups[-r.group] = r.name.upper()
    for r in records:
        if r.group > 0 and r.group in groups:
            params[(groups[r.group], r.name.upper())] = r
    return start, endian, params


def _set(buf: bytearray, at: int, fmt: str, value) -> None:
    buf[at:at + struct.calcsize(fmt)] = struct.pack(fmt, value)


def c3d_cases(name: str, content: bytes, *, seed: int = 0, flips: int = 12) -> list[tuple[str, bytes]]:
    """Malformed variants of one valid C3D file (about 110 for a file with force plates)."""
    rng = random.Random(f"{seed}:{name}")
    start, endian, params = _records(content)
    n_param = content[start + 2] * BLOCK
    data_at = (struct.unpack(endian + "H", content[16:18])[0] - 1) * BLOCK
    out = []
    for frac in (0.0, 0.001, 0.01, 0.3, 0.5, 0.9, 0.999):
        cut = int(len(content) * frac) if frac else 100
        out.append((f"{name}:truncate:{cut}", content[:cut]))
    regions = {"header": (0, BLOCK), "params": (start, start + n_param), "frames": (data_at, len(content))}
    for region, (a, b) in regions.items():
        for k in range(flips):
            buf = bytearray(content)
            for _ in range(rng.choice((1, 4, 16))):
                buf[rng.randrange(a, b)] = rng.randrange(256)
            out.append((f"{name}:flip:{region}:{k}", bytes(buf)))
    for (group, pname), rec in sorted(params.items()):
        if (group, pname) not in C3D_TARGETS or rec.dtype not in (2, 4):
            continue
        fmt = endian + ("f" if rec.dtype == 4 else "h")
        size = struct.calcsize(fmt)
        count = max(1, _count(rec.dims))
        for value in FLOATS if rec.dtype == 4 else INTS:
            buf = bytearray(content)
            index = rng.randrange(count)
            _set(buf, start + rec.data + index * size, fmt, value)
            out.append((f"{name}:param:{group}:{pname}[{index}]={value}", bytes(buf)))
    for word, k in HEADER_WORDS.items():
        for value in (0, 65535):
            buf = bytearray(content)
            _set(buf, 2 * (k - 1), endian + "H", value)
            out.append((f"{name}:header:{word}={value}", bytes(buf)))
    for word, k in HEADER_FLOATS.items():
        for value in (0.0, float("nan")):
            buf = bytearray(content)
            _set(buf, 2 * (k - 1), endian + "f", value)
            out.append((f"{name}:header:{word}={value}", bytes(buf)))
    if ("POINT", "USED") in params:  # the native reader's crash: a dimension count of 255
        buf = bytearray(content)
        rec = params[("POINT", "USED")]
        buf[start + rec.data - len(rec.dims) - 1] = 255
        out.append((f"{name}:ndim255:POINT:USED", bytes(buf)))
    scale = params.get(("POINT", "SCALE"))
    if scale is not None and data_at < len(content):
        is_float = struct.unpack(endian + "f", content[start + scale.data:start + scale.data + 4])[0] < 0
        for value in (float("nan"), float("inf"), 1e30):
            if not is_float:
                break
            buf = bytearray(content)
            for _ in range(8):
                at = data_at + 4 * rng.randrange((len(content) - data_at) // 4)
                _set(buf, at, endian + "f", value)
            out.append((f"{name}:samples={value}", bytes(buf)))
    return out


def _count(dims) -> int:
    n = 1
    for d in dims:
        n *= d
    return n


def _opensim_parts(text: str) -> tuple[list[str], list[str], list[list[str]]]:
    lines = text.splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    return lines[:end + 1], lines[end + 1].split("\t"), [row.split("\t") for row in lines[end + 2:]]


def _join(header, columns, rows) -> str:
    return "\n".join(header + ["\t".join(columns)] + ["\t".join(r) for r in rows]) + "\n"


def opensim_cases(name: str, text: str, *, seed: int = 0, cells: int = 8) -> list[tuple[str, str]]:
    """Malformed variants of one valid MOT/STO file."""
    rng = random.Random(f"{seed}:{name}")
    header, columns, rows = _opensim_parts(text)
    out = []
    fields = {"nRows": ["abc", "3.5", "", "-1", "0", "99999999"], "nColumns": ["abc", "", "2", "999"],
              "inDegrees": ["maybe", ""]}
    for key, values in fields.items():
        for value in values:
            h = [f"{key}={value}" if line.startswith(f"{key}=") else line for line in header]
            out.append((f"{name}:header:{key}={value!r}", _join(h, columns, rows)))
        h = [line for line in header if not line.startswith(f"{key}=")]
        out.append((f"{name}:header:no-{key}", _join(h, columns, rows)))
    if any(line.startswith("inDegrees=") for line in header):
        flipped = {"inDegrees=yes": "inDegrees=no", "inDegrees=no": "inDegrees=yes"}
        h = [flipped.get(line.strip(), line) for line in header]
        out.append((f"{name}:header:inDegrees-flipped", _join(h, columns, rows)))
    out.append((f"{name}:no-endheader", _join(header[:-1], columns, rows)))
    for j, col in enumerate(columns):
        keep = [i for i in range(len(columns)) if i != j]
        out.append((f"{name}:drop:{col}", _join(header, [columns[i] for i in keep],
                                                  [[r[i] for i in keep] for r in rows])))
    for value in ("1e300", "nan", "inf", "-inf", "abc", ""):
        for _ in range(cells):
            r2 = [list(r) for r in rows]
            i, j = rng.randrange(len(rows)), rng.randrange(len(columns))
            r2[i][j] = value
            out.append((f"{name}:cell[{i},{columns[j]}]={value!r}", _join(header, columns, r2)))
    reversed_time = [[q[0]] + r[1:] for r, q in zip(rows, rows[::-1], strict=True)]
    out.append((f"{name}:time-reversed", _join(header, columns, reversed_time)))
    r2 = [list(r) for r in rows]
    for r in r2[len(r2) // 2:]:
        r[0] = r2[len(r2) // 2][0]
    out.append((f"{name}:time-stuck", _join(header, columns, r2)))
    r2 = [list(r) for r in rows]
    r2[len(r2) // 3], r2[len(r2) // 3 + 1] = r2[len(r2) // 3 + 1], r2[len(r2) // 3]
    out.append((f"{name}:time-swapped", _join(header, columns, r2)))
    out.append((f"{name}:short-row", _join(header, columns, rows[:5] + [rows[5][:3]] + rows[6:])))
    out.append((f"{name}:rows-cut", _join(header, columns, rows[: len(rows) // 2])))
    out.append((f"{name}:header-only", _join(header, columns, [])))
    out.append((f"{name}:empty", ""))
    out.append((f"{name}:binary", "".join(chr(rng.randrange(1, 256)) for _ in range(2000))))
    return out


def _trc_parts(text: str) -> tuple[list[str], list[list[str]]]:
    """The five header lines (kept as text) and the data rows (split on tabs, blank lines dropped)."""
    lines = text.splitlines()
    return lines[:5], [ln.split("\t") for ln in lines[5:] if ln.strip()]


def _trc_join(header: list[str], rows: list[list[str]]) -> str:
    return "\n".join(header + ["\t".join(r) for r in rows]) + "\n"


def trc_cases(name: str, text: str, *, seed: int = 0, cells: int = 3) -> list[tuple[str, str]]:
    """Malformed variants of one valid TRC file (OpenSim's marker format: five header lines, then rows)."""
    rng = random.Random(f"{seed}:{name}")
    header, rows = _trc_parts(text)
    keys, values = header[1].split("\t"), header[2].split("\t")
    slots = [i for i, v in enumerate(values) if v.strip()]  # values are padded with empty fields
    out = []
    bad = {"DataRate": ["0", "-100", "inf", "nan", "abc", ""], "NumFrames": ["0", "-1", "abc", "99999999"],
           "NumMarkers": ["0", "abc", "999"], "Units": ["", "furlongs", "m"]}
    for key, choices in bad.items():
        at = slots[keys.index(key)]
        for value in choices:
            v2 = list(values)
            v2[at] = value
            out.append((f"{name}:header:{key}={value!r}", _trc_join([*header[:2], "\t".join(v2), *header[3:]], rows)))
    out.append((f"{name}:no-header-values", _trc_join(header[:2] + header[3:], rows)))
    labels = header[3].split("\t")
    for marker in ("R.ASIS", "L.Heel", "R.Toe"):
        j = labels.index(marker)
        no_cols = [r[:j] + r[j + 3:] for r in rows]
        l2 = labels[:j] + labels[j + 3:]
        axes = header[4].split("\t")
        a2 = axes[:j] + axes[j + 3:]
        out.append((f"{name}:drop:{marker}", _trc_join([*header[:3], "\t".join(l2), "\t".join(a2)], no_cols)))
        l3 = list(labels)
        l3[j] = ""
        out.append((f"{name}:unlabelled:{marker}", _trc_join([*header[:3], "\t".join(l3), header[4]], rows)))
    for value in ("1e300", "nan", "inf", "abc", ""):
        for _ in range(cells):
            r2 = [list(r) for r in rows]
            i, j = rng.randrange(len(rows)), rng.randrange(1, len(rows[0]))
            r2[i][j] = value
            out.append((f"{name}:cell[{i},{j}]={value!r}", _trc_join(header, r2)))
    r2 = [[r[0], q[1], *r[2:]] for r, q in zip(rows, rows[::-1], strict=True)]
    out.append((f"{name}:time-reversed", _trc_join(header, r2)))
    r2 = [list(r) for r in rows]
    for r in r2[len(r2) // 2:]:
        r[1] = r2[len(r2) // 2][1]
    out.append((f"{name}:time-stuck", _trc_join(header, r2)))
    out.append((f"{name}:short-row", _trc_join(header, rows[:5] + [rows[5][:7]] + rows[6:])))
    out.append((f"{name}:rows-cut", _trc_join(header, rows[: len(rows) // 3])))
    out.append((f"{name}:header-only", _trc_join(header, [])))
    out.append((f"{name}:empty", ""))
    out.append((f"{name}:binary", "".join(chr(rng.randrange(1, 256)) for _ in range(2000))))
    return out


def urdf_cases(text: str) -> list[tuple[str, str | bytes]]:
    """Malformed variants of a valid URDF (text) and files that are not URDF at all."""
    masses = [m.start(1) for m in re.finditer(r'<mass value="([^"]+)"', text)]
    inertias = [m for m in re.finditer(r'<inertia ixx="([^"]+)" ixy="0" ixz="0" iyy="([^"]+)" iyz="0" izz="([^"]+)"',
                                       text)]
    out = []

    def sub(span, value):
        return text[:span[0]] + value + text[span[1]:]

    for k in (0, len(masses) // 2, len(masses) - 1):
        m = re.compile(r'<mass value="([^"]+)"').search(text, masses[k] - 13)
        for value in ("-1", "0", "nan", "inf", "1e300", "abc", ""):
            out.append((f"mass[{k}]={value!r}", sub(m.span(1), value)))
    for k in (0, len(inertias) - 1):
        m = inertias[k]
        ixx, iyy, izz = (float(m.group(i)) for i in (1, 2, 3))
        for label, vals in (("negative", (-ixx, iyy, izz)), ("nan", (float("nan"), iyy, izz)),
                            ("triangle", (ixx, iyy, ixx + iyy + 1.0)), ("zero-izz", (ixx, iyy, 0.0))):
            new = text[:m.start(1)] + repr(vals[0]) + text[m.end(1):m.start(2)] + repr(vals[1]) + \
                text[m.end(2):m.start(3)] + repr(vals[2]) + text[m.end(3):]
            out.append((f"inertia[{k}]:{label}", new))
        new = text[:m.start()] + m.group(0).replace('ixy="0"', f'ixy="{2 * max(ixx, iyy)}"') + text[m.end():]
        out.append((f"inertia[{k}]:not-positive-definite", new))
    head = text.index("<robot")
    out.append(("entity", text[:head] + '<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>' + text[head:]))
    out.append(("entity-bomb", text[:head] + '<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;">]>'
                + text[head:]))
    link = text.index("</visual>")
    for path in ("../../etc/passwd", "/etc/passwd", "file:///etc/passwd", "package://../../x.stl"):
        out.append((f"mesh:{path}", text[:link] + f'<geometry><mesh filename="{path}"/></geometry>' + text[link:]))
    out.append(("a-path", "/etc/passwd"))
    out.append(("bom", "\ufeff" + text))
    out.append(("not-utf8", text.encode("utf-8").replace(b"<robot", b"\xff\xfe<robot")))
    out.append(("empty", ""))
    out.append(("truncated", text[: len(text) // 2]))
    out.append(("no-robot", "<?xml version='1.0'?><nothing/>"))
    out.append(("joint-missing-child", re.sub(r'<child link="[^"]+"\s*/>', "", text, count=1)))
    out.append(("cycle", text.replace("</robot>", '<joint name="loop" type="fixed"><parent link="foot_r"/>'
                                      '<child link="hat"/></joint></robot>')))
    return out
