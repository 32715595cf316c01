"""Force-platform wrenches from C3D analog channels, computed with numpy.

The C3D standard (c3d.org, *The C3D File Format User Guide*, chapter "Force platforms") defines
the plate types read here; every type gives, per analog sample, the force and its moment about the
centre of the plate's top surface in the laboratory axes:

- the analog value of a channel is ``(raw − ANALOG:OFFSET) · ANALOG:SCALE · ANALOG:GEN_SCALE`` in
  ANALOG:UNITS (ezc3d applies this when it reads the file, so its ``data['analogs']`` are values);
- FORCE_PLATFORM:CHANNEL (1-based) names the plate's channels; FORCE_PLATFORM:CORNERS (in
  POINT:UNITS, lab axes) its four corners; the plate axes are ``x = c1 − c2``, ``y = c1 − c4``
  (made orthogonal), ``z = x × y``; the surface centre is the mean of the corners;
- **Type 1** ``Fx, Fy, Fz, CoPx, CoPy, Tz`` (CoP in plate axes about the centre, ``Tz`` the free
  moment): ``M = CoP × F + Tz`` (ezc3d returns the negative of this moment, which does not
  reproduce its own centre of pressure by ``CoP = (−My, Mx) / Fz`` as Types 2-4 do);
- **Type 2** ``Fx, Fy, Fz, Mx, My, Mz`` about the transducer origin; **Type 4** the same after the
  6×6 FORCE_PLATFORM:CAL_MATRIX (``[F; M] = C · channels``); ORIGIN ``r`` (plate axes) is the
  offset of the surface centre from the transducer origin and ``M_centre = M + F × r``;
- **Type 3** (Kistler, 8 channels ``fx12, fx34, fy14, fy23, fz1, fz2, fz3, fz4``) with ORIGIN
  ``(a, b, az0)`` the sensor offsets and the depth of the sensor plane:
  ``F = (fx12 + fx34, fy14 + fy23, Σ fz)``, ``Mx = b (fz1 + fz2 − fz3 − fz4)``,
  ``My = a (fz2 + fz3 − fz1 − fz4)``, ``Mz = b (fx34 − fx12) + a (fy14 − fy23)``, then
  ``M += F × (0, 0, az0)``.

ORIGIN's z is the depth of the surface below the transducer, negative in plate axes; a file
that stores it positive (Qualisys writes ``az0 = +48``) is read with the sign of z flipped, as
ezc3d does. For Types 1, 2 and 4 ezc3d flips the whole vector and so does this module (this is
what makes a Type-2 and a Type-4 export of one recording agree); for Type 3 only ``az0`` is
flipped, because ``a`` and ``b`` are lengths along the plate axes whose sign is not ambiguous
(ezc3d also negates them, which mirrors the centre of pressure through the plate centre).

Units are taken from ANALOG:UNITS of each plate channel, in any of the spellings found in real
files (``N``, ``nt``, ``Newton``, ``Nmm``, ``ntmm``, ``N.mm``, ``N·mm``, ``Nm``, ``N.m``, ``kN``,
``lbf``, ``in-lb``, ...). Channels labelled ``V`` are accepted where the calibration that makes
them physical is in the file: Type 4 (CAL_MATRIX in N/V and N·POINT:UNITS/V, the standard's
units), and Types 2 and 3 force channels whose ANALOG:SCALE × GEN_SCALE is not ±1 (the
sensitivity in N/V, as Kistler/Qualisys exports store it). Otherwise a :class:`FileFormatError`
names the parameter to check. FORCE_PLATFORM:ZERO (baseline frames) is not applied, as in ezc3d.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from gaitdyn.conventions import GRAVITY
from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.labels import LENGTH_UNITS

__all__ = ["PlateWrench", "plate_wrenches", "force_unit", "length_unit", "moment_unit"]
#: Newtons per unit of force strings (lower case, separators removed).
FORCE_UNITS = {"n": 1.0, "nt": 1.0, "newton": 1.0, "newtons": 1.0, "kn": 1e3, "lbf": 4.4482216152605,
               "lb": 4.4482216152605, "lbs": 4.4482216152605, "kgf": GRAVITY}
_CHANNELS = {1: 6, 2: 6, 3: 8, 4: 6}
_VOLTS = {"v", "volt", "volts", "mv"}


def _clean(unit) -> str:
    return re.sub(r"[\s.·*_\-]", "", str(unit)).lower()


def length_unit(unit) -> float | None:
    """Metres per ``unit`` (``'mm'``, ``'m'``, ...), or None when it is not a length.

    Examples
    --------
    >>> length_unit("mm"), length_unit(" M "), length_unit("V")
    (0.001, 1.0, None)
    """
    return LENGTH_UNITS.get(_clean(unit))


def force_unit(unit) -> float | None:
    """Newtons per force ``unit`` in any spelling found in C3D files, or None.

    Examples
    --------
    >>> force_unit("N"), force_unit("nt"), force_unit("kN"), force_unit("V")
    (1.0, 1.0, 1000.0, None)
    """
    return FORCE_UNITS.get(_clean(unit))


def moment_unit(unit) -> float | None:
    """N·m per moment ``unit`` (force unit then length unit, or length then force), or None.

    Examples
    --------
    >>> [moment_unit(u) for u in ("Nmm", "ntmm", "N.mm", "N·m", "Nm", "V")]
    [0.001, 0.001, 0.001, 1.0, 1.0, None]
    >>> round(moment_unit("in-lb"), 6)
    0.112985
    """
    u = _clean(unit)
    for f, fs in sorted(FORCE_UNITS.items(), key=lambda kv: -len(kv[0])):
        for length in (u[len(f):] if u.startswith(f) else None, u[:-len(f)] if u.endswith(f) else None):
            if length in LENGTH_UNITS:
                return fs * LENGTH_UNITS[length]
    return None


@dataclass(frozen=True)
class PlateWrench:
    """The wrench one plate measures, at the analog rate, in the lab axes and SI units.

    Attributes
    ----------
    index : int
        0-based plate number in FORCE_PLATFORM.
    type : int
        C3D plate type (1, 2, 3 or 4).
    force : ndarray, shape (N, 3)
        Force applied TO the plate (N), lab axes (the reaction on the subject is its negative).
    moment : ndarray, shape (N, 3)
        Its moment about the plate's surface centre (N·m), lab axes.
    corners : ndarray, shape (4, 3)
        Corners (m) in FORCE_PLATFORM:CORNERS order, lab axes.
    origin : ndarray, shape (3,)
        FORCE_PLATFORM:ORIGIN as used (m, plate axes, z ≤ 0).
    axes : ndarray, shape (3, 3)
        Columns: the plate's x, y, z unit axes in lab coordinates.
    """

    index: int
    type: int
    force: np.ndarray
    moment: np.ndarray
    corners: np.ndarray
    origin: np.ndarray
    axes: np.ndarray

    @property
    def centre(self) -> np.ndarray:
        """Centre of the top surface (m), the mean of the corners."""
        return self.corners.mean(axis=0)


def _value(params, group, name, default=None):
    try:
        return params[group][name]["value"]
    except (KeyError, TypeError):
        return default


def _plate_axes(corners):
    x, y = corners[0] - corners[1], corners[0] - corners[3]
    z = np.cross(x, y)
    y = np.cross(z, x)
    return np.stack([v / np.linalg.norm(v) for v in (x, y, z)], axis=1)


def _channel_scales(k, ptype, chans, params, where):
    """Per-channel factor to SI (N, N·m, m) of plate ``k``; raise naming the parameter to check."""
    units = [str(u).strip() for u in (_value(params, "ANALOG", "UNITS", []) or [])]
    scale = np.ravel(np.asarray(_value(params, "ANALOG", "SCALE", []), float))
    gen = np.ravel(np.asarray(_value(params, "ANALOG", "GEN_SCALE", [1.0]), float))
    gen = float(gen[0]) if gen.size else 1.0
    point_unit = str((_value(params, "POINT", "UNITS", ["m"]) or ["m"])[0]).strip() or "m"
    kinds = {1: "FFFLLM", 2: "FFFMMM", 3: "FFFFFFFF", 4: "FFFMMM"}[ptype]
    out = np.ones(len(chans))
    for j, (c, kind) in enumerate(zip(chans, kinds, strict=True)):
        unit = units[c] if c < len(units) else ""
        name = f"{where}: plate {k + 1} (type {ptype}) channel {c + 1}"
        if _clean(unit) in _VOLTS:
            calibrated = abs((scale[c] if c < scale.size else 1.0) * gen) != 1.0
            if ptype == 4:
                unit = "N" if kind == "F" else "N" + point_unit
            elif kind == "F" and calibrated:
                unit = "N"
            else:
                raise FileFormatError(
                    f"{name} is labelled {unit!r} with ANALOG:SCALE {scale[c] if c < scale.size else 1.0:g}: its "
                    "physical unit cannot be established; check ANALOG:UNITS and ANALOG:SCALE"
                )
        if not _clean(unit):
            unit = {"F": "N", "M": "N" + point_unit, "L": point_unit}[kind]
        factor = {"F": force_unit, "M": moment_unit, "L": length_unit}[kind](unit)
        if factor is None:
            what = {"F": "force", "M": "moment", "L": "length"}[kind]
            raise FileFormatError(f"{name} is in {unit!r}, not a {what} unit; check ANALOG:UNITS")
        out[j] = factor
    return out


def _plate(k, ptype, params, analogs, where):
    n_ch = _CHANNELS[ptype]
    ch = np.asarray(_value(params, "FORCE_PLATFORM", "CHANNEL"), int)
    ch = ch.reshape(ch.shape[0], -1) if ch.ndim else ch.reshape(1, 1)
    if ch.shape[0] < n_ch or ch.shape[1] <= k:
        raise FileFormatError(f"{where}: plate {k + 1} (type {ptype}) needs {n_ch} entries in FORCE_PLATFORM:CHANNEL")
    chans = ch[:n_ch, k] - 1
    if chans.min() < 0 or chans.max() >= analogs.shape[0]:
        raise FileFormatError(f"{where}: plate {k + 1}: FORCE_PLATFORM:CHANNEL {chans + 1} outside the "
                              f"{analogs.shape[0]} analog channels")
    lscale = length_unit((_value(params, "POINT", "UNITS", ["m"]) or ["m"])[0] or "m")
    if lscale is None:
        raise FileFormatError(f"{where}: POINT:UNITS is not a length unit; check POINT:UNITS")
    corners = np.asarray(_value(params, "FORCE_PLATFORM", "CORNERS"), float).reshape(3, 4, -1, order="F")
    origin = np.asarray(_value(params, "FORCE_PLATFORM", "ORIGIN"), float).reshape(3, -1, order="F")
    if corners.shape[2] <= k or origin.shape[1] <= k:
        raise FileFormatError(f"{where}: plate {k + 1}: FORCE_PLATFORM:CORNERS/ORIGIN have no entry for it")
    corners, origin = corners[:, :, k].T * lscale, origin[:, k] * lscale
    axes = _plate_axes(corners)
    if not np.isfinite(axes).all():
        raise FileFormatError(f"{where}: plate {k + 1}: FORCE_PLATFORM:CORNERS do not span a plane")
    sig = analogs[chans].T  # (N, n_ch) in the channels' units
    if not np.isfinite(sig).all():
        i, j = np.argwhere(~np.isfinite(sig))[0]
        raise FileFormatError(f"{where}: plate {k + 1}: analog channel {chans[j] + 1} holds a non-finite sample "
                              f"(sample {i + 1}); the file's data are damaged")
    if ptype == 4:  # the calibration maps channel values to F (force unit) and M (moment unit) rows
        cal = np.asarray(_value(params, "FORCE_PLATFORM", "CAL_MATRIX", []), float)
        if cal.size < 36 * (k + 1):
            raise FileFormatError(f"{where}: plate {k + 1} (type 4) has no 6x6 FORCE_PLATFORM:CAL_MATRIX")
        sig = sig @ cal.reshape(6, 6, -1, order="F")[:, :, k].T
    sig = sig * _channel_scales(k, ptype, chans, params, where)  # SI
    if ptype == 1:
        force, cop = sig[:, :3], np.c_[sig[:, 3:5], np.zeros(len(sig))]
        tz = np.c_[np.zeros((len(sig), 2)), sig[:, 5]]
        moment = np.cross(cop, force) + tz
        origin = np.array([0.0, 0.0, origin[2]])
    elif ptype == 3:
        a, b, z0 = origin[0], origin[1], -abs(origin[2])
        origin = np.array([a, b, z0])
        fx12, fx34, fy14, fy23, fz1, fz2, fz3, fz4 = sig.T
        force = np.c_[fx12 + fx34, fy14 + fy23, fz1 + fz2 + fz3 + fz4]
        moment = np.c_[b * (fz1 + fz2 - fz3 - fz4), a * (fz2 + fz3 - fz1 - fz4),
                       b * (fx34 - fx12) + a * (fy14 - fy23)]
        moment += np.cross(force, [0.0, 0.0, z0])
    else:
        if origin[2] > 0:
            origin = -origin
        force, moment = sig[:, :3], sig[:, 3:] + np.cross(sig[:, :3], origin)
    return PlateWrench(k, ptype, force @ axes.T, moment @ axes.T, corners, origin, axes)


def plate_wrenches(params, analogs, *, source="C3D") -> list[PlateWrench]:
    """Every plate of FORCE_PLATFORM:USED, from the analog values.

    Parameters
    ----------
    params : dict
        The C3D parameters as ezc3d gives them (``c3d['parameters']``): group → name →
        ``{'value': ...}``.
    analogs : ndarray, shape (n_channels, N)
        Analog values (already ``(raw − OFFSET) · SCALE · GEN_SCALE``, as ezc3d returns them in
        ``c3d['data']['analogs'][0]``), in ANALOG:UNITS.
    source : str
        What to name in error messages (the file).

    Returns
    -------
    list of PlateWrench
        Force on the plate (N) and its moment about the surface centre (N·m), lab axes, at the
        analog rate.

    Raises
    ------
    FileFormatError
        An unsupported plate type, a missing or inconsistent FORCE_PLATFORM parameter, or a
        channel whose physical unit cannot be established (the message names the parameter).

    Examples
    --------
    >>> import numpy as np
    >>> p = {"FORCE_PLATFORM": {"USED": {"value": [1]}, "TYPE": {"value": [2]},
    ...      "CHANNEL": {"value": np.arange(1, 7).reshape(6, 1)}, "ORIGIN": {"value": [0, 0, -40]},
    ...      "CORNERS": {"value": np.array([[300, 200, 0], [-300, 200, 0], [-300, -200, 0],
    ...                                     [300, -200, 0]]).T.reshape(3, 4, 1)}},
    ...      "ANALOG": {"UNITS": {"value": ["N"] * 3 + ["Nmm"] * 3}}, "POINT": {"UNITS": {"value": ["mm"]}}}
    >>> w = plate_wrenches(p, np.array([[0.0], [0], [700], [7000], [0], [0]]))[0]  # Mx 7 N·m
    >>> w.force.round(3).tolist(), w.moment.round(3).tolist()  # CoP y = Mx / Fz = 10 mm
    ([[0.0, 0.0, 700.0]], [[7.0, 0.0, 0.0]])
    """
    used = np.ravel(np.asarray(_value(params, "FORCE_PLATFORM", "USED", [0]), int))
    used = int(used[0]) if used.size else 0
    if used == 0:
        return []
    types = np.ravel(np.asarray(_value(params, "FORCE_PLATFORM", "TYPE", []), int))
    if types.size < used:
        raise FileFormatError(f"{source}: FORCE_PLATFORM:TYPE lists {types.size} plates, USED says {used}")
    analogs = np.asarray(analogs, float)
    out = []
    for k in range(used):
        if int(types[k]) not in _CHANNELS:
            raise FileFormatError(f"{source}: plate {k + 1} is of type {types[k]}; gaitdyn reads types 1-4 "
                                  "(check FORCE_PLATFORM:TYPE)")
        out.append(_plate(k, int(types[k]), params, analogs, source))
    return out
