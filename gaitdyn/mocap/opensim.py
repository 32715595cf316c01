"""OpenSim files: TRC (markers) and MOT/STO (coordinates, ground reactions, joint moments).

OpenSim's ground frame is already X forward, Y up, Z right, so nothing is rotated here. Numbers
are written with 17 significant digits (``%.17g``): written-then-read values are bit-identical.

OpenSim gait-model coordinates, with gait2392's signs (the files gaitdyn writes), and their clinical
meaning (:data:`gaitdyn.conventions.OPENSIM_TO_CLINICAL`). Rajagopal 2015's model and its descendants
name the same coordinates but their ``knee_angle_r/l`` is positive in flexion (range 0...120°):
:func:`clinical_from_opensim` refuses their tables (they carry ``knee_angle_r_beta``, or a
``knee_angle`` beyond gait2392's +10°, as every swing of a knee positive in flexion does).

=================  ========================  =====  ==========================================
OpenSim            clinical                  sign   note
=================  ========================  =====  ==========================================
pelvis_tilt        pelvis_anterior_tilt      −1     rotation about +Z; + is posterior (front up)
pelvis_tx          pelvis_forward            +1     m, translation along X
pelvis_ty          pelvis_up                 +1     m, translation along Y
hip_flexion_r/l    hip_flexion_r/l           +1
knee_angle_r/l     knee_flexion_r/l          −1     OpenSim: negative in flexion
ankle_angle_r/l    ankle_dorsiflexion_r/l    +1
=================  ========================  =====  ==========================================
"""

from __future__ import annotations

import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitdyn.conventions import OPENSIM_TO_CLINICAL
from gaitdyn.errors import FileFormatError, InputShapeError
from gaitdyn.io import atomic_write
from gaitdyn.mocap.labels import LENGTH_UNITS, missing_if_damaged, unique_labels
from gaitdyn.mocap.trial import ForcePlate

__all__ = [
    "Table", "read_sto", "read_mot", "write_sto", "write_mot", "read_trc", "write_trc",
    "grf_from_table", "grf_to_table", "OPENSIM_TO_CLINICAL", "clinical_from_opensim",
    "moment_columns",
]

_TRANSLATION = re.compile(r"(_t[xyz]$)|(^pelvis_t)")
_NON_ANGLE = re.compile(r"(force|torque|moment|_p[xyz]$|_v[xyz]$|_t[xyz]$|_tx|_ty|_tz)")


@dataclass
class Table:
    """A MOT/STO table.

    Attributes
    ----------
    columns : list of str
        Column names after ``time``.
    time : ndarray, shape (N,)
    data : ndarray, shape (N, len(columns))
    header : dict of str to str
        ``key=value`` header lines (``inDegrees``, ``version`` …), as strings.
    name : str
        First header line (the table's name).
    """

    columns: list[str]
    time: np.ndarray
    data: np.ndarray
    header: dict = field(default_factory=dict)
    name: str = "gaitdyn"

    @property
    def in_degrees(self) -> bool:
        """Whether the file declared ``inDegrees=yes``."""
        return str(self.header.get("inDegrees", "no")).strip().lower() == "yes"

    def column(self, name):
        """One column by name.

        Examples
        --------
        >>> import numpy as np
        >>> Table(["a"], np.zeros(2), np.ones((2, 1))).column("a")
        array([1., 1.])
        """
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise InputShapeError(f"column {name!r} not in table {self.name!r}") from None

    def angles_in_radians(self):
        """Coordinate columns in radians (translations, forces, moments untouched), as a dict.

        Examples
        --------
        >>> import numpy as np
        >>> t = Table(["knee_angle_r", "pelvis_tx"], np.zeros(1), np.array([[-90.0, 1.0]]),
        ...           {"inDegrees": "yes"})
        >>> {k: round(float(v[0]), 4) for k, v in t.angles_in_radians().items()}
        {'knee_angle_r': -1.5708, 'pelvis_tx': 1.0}
        """
        out = {}
        for j, c in enumerate(self.columns):
            v = self.data[:, j]
            out[c] = np.deg2rad(v) if self.in_degrees and not _NON_ANGLE.search(c) else v
        return out


def read_sto(path) -> Table:
    """Read an OpenSim STO or MOT file (header up to ``endheader``, tab-separated columns).

    What the header claims is checked against the data: ``nRows`` and ``nColumns``, when given,
    are whole numbers equal to the data's row and column counts; ``inDegrees``, when given, is
    ``yes`` or ``no``, and a table with angle columns must give it (radians and degrees cannot be
    told apart from the numbers). Every cell is a number; the time column is finite and strictly
    increasing.

    Raises
    ------
    FileFormatError
        Naming the file and the header line, row (1-based, counted in the data) or column at fault.

    Examples
    --------
    >>> table = read_sto("subject_ik.mot")  # doctest: +SKIP
    >>> table.in_degrees  # doctest: +SKIP
    True
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise FileFormatError(f"{path}: cannot be read as text ({exc})") from exc
    lines = text.splitlines()
    end = next((i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader"), None)
    if end is None:
        raise FileFormatError(f"{path}: no 'endheader' line; not an OpenSim MOT/STO file")
    header, name = {}, ""
    for i, ln in enumerate(lines[:end]):
        if "=" in ln:
            k, v = ln.split("=", 1)
            header[k.strip()] = v.strip()
        elif i == 0:
            name = ln.strip()
    sep = "\t" if end + 1 < len(lines) and "\t" in lines[end + 1] else None
    cols = [c.strip() for c in lines[end + 1].split(sep)] if end + 1 < len(lines) else []
    if not cols or cols[0].lower() != "time":
        raise FileFormatError(f"{path}: the column line after endheader must start with 'time'")
    data = _numbers(path, [ln for ln in lines[end + 2:] if ln.strip()], sep, cols)
    _check_header(path, header, data.shape, cols)
    time = data[:, 0]
    if len(time) and not np.isfinite(time).all():
        raise FileFormatError(f"{path}: row {int(np.argmin(np.isfinite(time))) + 1}: the time is not finite")
    step = np.diff(time)
    if (step <= 0).any():
        k = int(np.argmax(step <= 0))
        raise FileFormatError(f"{path}: the time column does not increase at row {k + 2} "
                              f"({time[k]:.6g} s, then {time[k + 1]:.6g} s)")
    return Table(cols[1:], time.copy(), data[:, 1:].copy(), header, name)


def _numbers(path: Path, rows: list[str], sep, cols: list[str]) -> np.ndarray:
    """The data lines as an (N, len(cols)) float array; an error names the first bad row and column."""
    cells = [r.split(sep) for r in rows]
    short = next((i for i, c in enumerate(cells) if len(c) != len(cols)), None)
    if short is not None:
        raise FileFormatError(f"{path}: row {short + 1} has {len(cells[short])} values for {len(cols)} columns")
    try:
        return np.array(cells, dtype=float).reshape(len(cells), len(cols))
    except ValueError:
        pass
    for i, row in enumerate(cells):  # only on the error path: find the cell to name
        for j, cell in enumerate(row):
            try:
                float(cell)
            except ValueError:
                raise FileFormatError(f"{path}: row {i + 1}, column {cols[j]!r}: {cell.strip()[:20]!r} is not a "
                                      "number") from None
    raise FileFormatError(f"{path}: the data are not numbers")  # pragma: no cover - float() agrees with numpy


def _check_header(path: Path, header: dict, shape: tuple[int, int], cols: list[str]) -> None:
    """``nRows``, ``nColumns`` and ``inDegrees`` against the data (see :func:`read_sto`)."""
    for key, have in (("nRows", shape[0]), ("nColumns", len(cols))):
        if key not in header:
            continue
        value = header[key]
        if not re.fullmatch(r"\d+", value):
            raise FileFormatError(f"{path}: header {key}={value!r} is not a whole number")
        if int(value) != have:
            raise FileFormatError(f"{path}: header {key}={value} but the data have {have}")
    degrees = header.get("inDegrees")
    if degrees is not None and degrees.lower() not in ("yes", "no"):
        raise FileFormatError(f"{path}: header inDegrees={degrees!r}: must be yes or no")
    angles = [c for c in cols[1:] if not _NON_ANGLE.search(c)]
    if degrees is None and angles:
        raise FileFormatError(f"{path}: no inDegrees=yes/no line in the header, but angle columns ({angles[0]}, ...): "
                              "add the line that says the unit")


read_mot = read_sto


def write_sto(path, table: Table, *, in_degrees=None):
    """Write a :class:`Table` as an OpenSim 4 STO/MOT file.

    Header: the table name, ``version=1``, ``nRows``, ``nColumns`` (time included),
    ``inDegrees`` (from ``in_degrees`` or the table's header), other header keys, ``endheader``.

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> t = Table(["hip_flexion_r"], np.array([0.0, 0.01]), np.array([[0.1], [0.2]]))
    >>> p = os.path.join(tempfile.mkdtemp(), "x.sto")
    >>> write_sto(p, t)
    >>> read_sto(p).data.tolist()
    [[0.1], [0.2]]
    """
    data = np.asarray(table.data, float)
    time = np.asarray(table.time, float)
    if data.ndim != 2 or data.shape != (len(time), len(table.columns)):
        raise InputShapeError(f"table data {data.shape} does not match {len(time)} rows × "
                              f"{len(table.columns)} columns")
    header = {k: v for k, v in table.header.items()
              if k not in ("version", "nRows", "nColumns", "inDegrees")}
    deg = table.in_degrees if in_degrees is None else in_degrees
    lines = [table.name or "gaitdyn", "version=1", f"nRows={len(time)}",
             f"nColumns={len(table.columns) + 1}", f"inDegrees={'yes' if deg else 'no'}"]
    lines += [f"{k}={v}" for k, v in header.items()]
    lines += ["endheader", "\t".join(["time", *table.columns])]
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack([time, data]), fmt="%.17g", delimiter="\t")
    with atomic_write(path) as fh:
        fh.write("\n".join(lines) + "\n" + buf.getvalue())


write_mot = write_sto


def _trc_header(path: Path, keys_line: str, values_line: str) -> dict:
    """Lines 2 and 3 of a TRC file as ``{name: float or str}``, one value per name."""
    keys, vals = keys_line.split(), values_line.split()  # OpenSim's own files pad with double tabs
    if len(vals) != len(keys):
        raise FileFormatError(f"{path}: line 3 has {len(vals)} value(s) for the {len(keys)} name(s) of line 2")
    header = {}
    for k, v in zip(keys, vals, strict=True):
        try:
            header[k] = float(v)
        except ValueError:
            header[k] = v
    return header


def _trc_rows(path: Path, lines: list[str], ncol: int) -> np.ndarray:
    """The data lines (from line 6, blank ones skipped) as floats, shape (N, ncol); blank fields NaN."""
    rows, numbers = [], []
    for number, line in enumerate(lines, start=6):
        if not line.strip():
            continue
        fields = line.split("\t")
        if len(fields) == ncol + 1 and not fields[-1].strip():
            fields.pop()  # a trailing tab
        if len(fields) != ncol:
            raise FileFormatError(f"{path}: line {number} has {len(fields)} fields, expected {ncol} "
                                  f"(frame, time and X, Y, Z of each labelled marker)")
        rows.append([f.strip() or "nan" for f in fields])
        numbers.append(number)
    try:
        return np.array(rows, dtype=float).reshape(len(rows), ncol)
    except ValueError:
        for number, row in zip(numbers, rows, strict=True):
            for text in row:
                try:
                    float(text)
                except ValueError:
                    raise FileFormatError(f"{path}: line {number}: {text[:20]!r} is not a number") from None
        raise


def _trc_rate(path: Path, header: dict, time: np.ndarray) -> float:
    """The frame rate (Hz): ``DataRate``, which must match the time column's step within 1 %."""
    step = float(np.median(np.diff(time))) if len(time) > 1 else float("nan")
    rate = header.get("DataRate")
    if rate is None:
        if not step > 0:
            raise FileFormatError(f"{path}: no DataRate in the header and no time step to take it from")
        return 1.0 / step
    if not (isinstance(rate, float) and np.isfinite(rate) and rate > 0):
        raise FileFormatError(f"{path}: DataRate must be a positive number of Hz, got {rate!r}")
    if step > 0 and abs(rate * step - 1.0) > 0.01:
        raise FileFormatError(f"{path}: DataRate {rate:g} Hz but the Time column steps {step:.6g} s "
                              f"({1.0 / step:.6g} Hz)")
    return rate


def read_trc(path):
    """Read a TRC marker file.

    Samples not finite or farther than 10 km from the origin (damaged) are read as missing (NaN), as
    the C3D reader does.

    Returns
    -------
    markers : dict of str to ndarray, shape (N, 3)
        Metres (converted from the file's ``Units``), NaN where blank.
    time : ndarray, shape (N,)
    header : dict
        ``DataRate`` (Hz, checked against the time column, or taken from it when absent),
        ``CameraRate``, ``NumFrames``, ``NumMarkers``, ``Units``, ``OrigDataRate``,
        ``OrigDataStartFrame``, ``OrigNumFrames`` as the file has them (numbers as float).

    Raises
    ------
    FileFormatError
        Not a TRC file, no or an unknown ``Units``, a ``DataRate`` that is not a positive number or
        disagrees with the time column, ``NumFrames`` or ``NumMarkers`` other than the rows and labels
        found (a truncated file), a data line with the wrong number of fields, a field that is not a
        number.

    Examples
    --------
    >>> markers, time, header = read_trc("walk.trc")  # doctest: +SKIP
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise FileFormatError(f"{path}: cannot be read as text ({exc})") from exc
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise FileFormatError(f"{path}: not a TRC file (first line must start with PathFileType)")
    header = _trc_header(path, lines[1], lines[2])
    unit = header.get("Units")
    if unit not in LENGTH_UNITS:
        raise FileFormatError(f"{path}: Units must be one of {', '.join(LENGTH_UNITS)} (the marker coordinates' "
                              f"unit), got {unit!r}")
    names = [n.strip() for n in lines[3].split("\t")[2:]]
    names = unique_labels([n for n in names if n], prefix="M")
    data = _trc_rows(path, lines[5:], 2 + 3 * len(names))
    for key, found, what in (("NumFrames", data.shape[0], "data rows (truncated?)"),
                             ("NumMarkers", len(names), "marker labels")):
        if key in header and header[key] != found:
            said = f"{header[key]:g}" if isinstance(header[key], float) else repr(header[key])
            raise FileFormatError(f"{path}: the header's {key} is {said} but the file has {found} {what}")
    header["DataRate"] = _trc_rate(path, header, data[:, 1])
    xyz = data[:, 2:].reshape(data.shape[0], len(names), 3) * LENGTH_UNITS[unit]
    markers = {n: missing_if_damaged(xyz[:, i]) for i, n in enumerate(names)}
    return markers, data[:, 1].copy(), header


def write_trc(path, markers, time, *, rate=None, units="m"):
    """Write markers (m) as a TRC file (tab-separated, NaN written as blank fields).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "x.trc")
    >>> write_trc(p, {"RHEE": np.array([[0.1, 0.2, 0.3]])}, np.array([0.0]), rate=100.0)
    >>> read_trc(p)[0]["RHEE"].tolist()
    [[0.1, 0.2, 0.3]]
    """
    time = np.asarray(time, float)
    n = len(time)
    if rate is None:
        rate = 1.0 / np.median(np.diff(time)) if n > 1 else 1.0
    scale = 1.0 / LENGTH_UNITS[units]
    names = list(markers)
    arr = np.stack([np.asarray(markers[k], float) for k in names], axis=1) if names else \
        np.zeros((n, 0, 3))
    if arr.shape[0] != n:
        raise InputShapeError(f"markers have {arr.shape[0]} frames but time has {n}")
    head = [
        f"PathFileType\t4\t(X/Y/Z)\t{Path(path).name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
        "\tOrigNumFrames",
        f"{rate:.17g}\t{rate:.17g}\t{n}\t{len(names)}\t{units}\t{rate:.17g}\t1\t{n}",
        "Frame#\tTime\t" + "\t".join(f"{k}\t\t" for k in names),
        "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(len(names))),
        "",
    ]
    vals = np.column_stack([time, (arr * scale if scale != 1.0 else arr).reshape(n, -1)])
    txt = np.char.mod("%.17g", vals)
    txt[np.isnan(vals)] = ""
    frames = np.char.mod("%d", np.arange(1, n + 1))[:, None]
    rows = ["\t".join(r) for r in np.column_stack([frames, txt])]
    with atomic_write(path) as fh:
        fh.write("\n".join(head + rows) + "\n")


def _prefix(i):
    return "" if i == 0 else f"{i}_"


def grf_from_table(table: Table):
    """Force plates from an OpenSim ground-reaction table.

    Reads ``ground_force_vx/vy/vz`` (N), ``ground_force_px/py/pz`` (m) and
    ``ground_torque_x/y/z`` (N·m, the free moment about the point) and their ``1_``, ``2_`` …
    twins (an optional ``l_``/``r_`` side prefix before ``ground`` is accepted). A plate with
    some of its nine columns is refused, never dropped. Corners are unknown (NaN); the moment
    about the origin is ``p × F + T``.

    Examples
    --------
    >>> import numpy as np
    >>> cols = ["ground_force_vx", "ground_force_vy", "ground_force_vz", "ground_force_px",
    ...         "ground_force_py", "ground_force_pz", "ground_torque_x", "ground_torque_y",
    ...         "ground_torque_z"]
    >>> t = Table(cols, np.zeros(1), np.array([[0, 700.0, 0, 0.1, 0, 0, 0, 0, 0]]))
    >>> grf_from_table(t)[0].force
    array([[  0., 700.,   0.]])
    """
    cols = table.columns
    plates = []
    prefixes = sorted({m.group(1) for c in cols
                       if (m := re.match(r"^(\d+_)?(?:[lr]_)?ground_(?:force_[vp]|torque_)[xyz]$", c))},
                      key=lambda p: (p is not None, p or ""))
    if not prefixes:
        raise FileFormatError(f"table {table.name!r} has no ground_force_vx column")
    for pre in prefixes:
        pre = pre or ""

        def get(stem, pre=pre):
            for c in cols:
                if re.fullmatch(rf"{re.escape(pre)}(?:[lr]_)?{stem}", c):
                    return table.column(c)
            raise FileFormatError(f"table {table.name!r}: no column {pre}{stem}, but other columns of that "
                                  "plate: give all nine (force, point, torque)")

        f = np.column_stack([get(f"ground_force_v{a}") for a in "xyz"])
        p = np.column_stack([get(f"ground_force_p{a}") for a in "xyz"])
        tq = np.column_stack([get(f"ground_torque_{a}") for a in "xyz"])
        moment = np.cross(np.nan_to_num(p), f) + np.nan_to_num(tq)
        plates.append(ForcePlate(f, moment, tq, p, np.full((4, 3), np.nan), np.zeros(3), 0))
    return plates


def grf_to_table(plates, time, *, name="ground_reactions", nan_to=0.0):
    """An OpenSim ground-reaction :class:`Table` from force plates (ISB axes).

    Column order as OpenSim's examples: for each plate ``[i_]ground_force_v*``,
    ``[i_]ground_force_p*``, then every plate's ``[i_]ground_torque_*``. NaN (unloaded CoP, free
    moment) are written as ``nan_to`` (OpenSim cannot read NaN); pass ``nan_to=None`` to keep NaN.

    Examples
    --------
    >>> import numpy as np
    >>> fp = ForcePlate(np.array([[0, 700.0, 0]]), np.zeros((1, 3)), np.zeros((1, 3)),
    ...                 np.array([[0.1, 0, 0.2]]), np.full((4, 3), np.nan), np.zeros(3), 0)
    >>> grf_to_table([fp], np.zeros(1)).columns[:3]
    ['ground_force_vx', 'ground_force_vy', 'ground_force_vz']
    """
    cols, blocks = [], []
    for i, p in enumerate(plates):
        cols += [f"{_prefix(i)}ground_force_v{a}" for a in "xyz"]
        cols += [f"{_prefix(i)}ground_force_p{a}" for a in "xyz"]
        blocks += [p.force, p.cop]
    for i, p in enumerate(plates):
        cols += [f"{_prefix(i)}ground_torque_{a}" for a in "xyz"]
        blocks.append(p.free_moment)
    data = np.column_stack(blocks) if blocks else np.zeros((len(time), 0))
    if nan_to is not None:
        data = np.where(np.isnan(data), nan_to, data)
    return Table(cols, np.asarray(time, float), data, {"inDegrees": "no"}, name)


#: gait2392's upper bound of ``knee_angle_r/l`` (deg): its knee extends at most 10° past straight.
KNEE_ANGLE_MAX_DEG = 10.0


def clinical_from_opensim(table: Table):
    """Clinical angles (rad; translations in m) from an OpenSim coordinates table with gait2392's signs.

    Raises
    ------
    FileFormatError
        The table has a ``knee_angle_<side>_beta`` column (its model is Rajagopal 2015's family,
        whose ``knee_angle`` is positive in flexion, the opposite of gait2392's), or a
        ``knee_angle_<side>`` beyond gait2392's range, above :data:`KNEE_ANGLE_MAX_DEG` (10°): no
        gait2392 pose has it, and a knee positive in flexion flexes past it in every swing.

    Examples
    --------
    >>> import numpy as np
    >>> t = Table(["knee_angle_r"], np.zeros(1), np.array([[-60.0]]), {"inDegrees": "yes"})
    >>> round(float(np.rad2deg(clinical_from_opensim(t)["knee_flexion_r"][0])), 6)
    60.0
    """
    beta = [c for c in table.columns if re.fullmatch(r"knee_angle_[rl]_beta", c)]
    if beta:
        raise FileFormatError(f"{table.name or 'coordinates table'}: column {beta[0]!r} says a Rajagopal-family "
                              "model, whose knee_angle is positive in flexion; these signs are gait2392's "
                              "(knee_angle negative in flexion)")
    vals = table.angles_in_radians()
    for name in ("knee_angle_r", "knee_angle_l"):
        if name in vals and np.nanmax(vals[name], initial=-np.inf) > np.deg2rad(KNEE_ANGLE_MAX_DEG):
            i = int(np.nanargmax(vals[name]))
            raise FileFormatError(
                f"{table.name or 'coordinates table'}: {name} reaches {np.rad2deg(vals[name][i]):+.1f}° at "
                f"t = {table.time[i]:.3f} s, beyond gait2392's range (-120° to +{KNEE_ANGLE_MAX_DEG:g}°, negative "
                "in flexion): a knee positive in flexion (Rajagopal 2015's family) would be read as hyperextended")
    return {OPENSIM_TO_CLINICAL[k][0]: OPENSIM_TO_CLINICAL[k][1] * v
            for k, v in vals.items() if k in OPENSIM_TO_CLINICAL}


def moment_columns(table: Table):
    """The ``*_moment`` (inverse-dynamics) columns of a table, as a dict (N·m).

    Examples
    --------
    >>> import numpy as np
    >>> t = Table(["knee_angle_r_moment", "x"], np.zeros(1), np.array([[12.0, 1.0]]))
    >>> list(moment_columns(t))
    ['knee_angle_r_moment']
    """
    return {c: table.data[:, j] for j, c in enumerate(table.columns) if c.endswith("_moment")}
