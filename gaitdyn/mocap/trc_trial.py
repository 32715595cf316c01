"""A trial from OpenSim files: TRC markers plus a ground-reaction MOT/STO, each at its own rate.

How the forces are read:

- which force acts on which foot comes from an ExternalLoads XML (``--loads``: each
  ``ExternalForce`` names ``applied_to_body``, e.g. ``calcn_r``, and the column prefixes
  ``force_identifier``, ``point_identifier``, ``torque_identifier``), else from the column names
  (``[N_]ground_force_[r_|l_]v{x,y,z}`` / ``_p{x,y,z}``, ``[N_]ground_torque_[r_|l_]{x,y,z}``; a
  ``_r``/``_l`` part or a body ending in ``_r``/``_l`` gives the side; none: the side is left to
  the foot nearest the centre of pressure);
- forces are in N, points in m, torques (about the point, the free moment) in N·m, in OpenSim's
  ground frame (X forward, Y up, Z right: ISB already), acting ON the body;
- each force is low-pass filtered at the force file's own rate (``cutoff``) by the contact rule of
  :mod:`gaitdyn.mocap.plate_filter`, as its force and its moment about the origin ``p × F + T``
  (the point of application jumps when the foot is unloaded; the moment does not), then sampled
  at the marker times by linear interpolation; the centre of pressure and free moment are computed
  from the sampled force and moment on the ground plane (Y = the median height of the loaded points).

The XML is untrusted input: it is parsed without DOCTYPE or entities
(:func:`gaitdyn.models.safe_xml.parse_untrusted_xml`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitdyn.conventions import CONTACT_N
from gaitdyn.errors import FileFormatError, InputShapeError
from gaitdyn.mocap.opensim import read_sto, read_trc
from gaitdyn.mocap.plate_filter import filter_wrench
from gaitdyn.mocap.trial import ForcePlate, Trial, centre_of_pressure
from gaitdyn.models.safe_xml import parse_untrusted_xml
from gaitdyn.processing.filters import frame_means

__all__ = ["GroundForce", "external_loads", "ground_forces", "read_trc_grf"]

_SIDES = {"r": "Right", "l": "Left"}


@dataclass(frozen=True)
class GroundForce:
    """One ground reaction of a force file, at the file's rate.

    Attributes
    ----------
    name : str
    side : str or None
        ``'Right'``, ``'Left'``, or None when neither the XML nor the column names tell.
    time : ndarray, shape (M,)
    force, point, torque : ndarray, shape (M, 3)
        N, m, N·m (free moment about the point), ground frame.
    """

    name: str
    side: str | None
    time: np.ndarray
    force: np.ndarray
    point: np.ndarray
    torque: np.ndarray


def _side_of(text: str):
    m = re.search(r"(?:^|_)([rl])(?:_|$)", text.lower())
    return _SIDES[m.group(1)] if m else None


def external_loads(path) -> list[dict]:
    """The ExternalForce entries of an OpenSim ExternalLoads XML file.

    Returns
    -------
    list of dict
        ``name``, ``body``, ``side`` (from the body's ``_r``/``_l`` suffix, or None), ``force``,
        ``point``, ``torque`` (column prefixes), ``expressed_in`` (force and point bodies).

    Examples
    --------
    >>> loads = external_loads("grf_walk.xml")  # doctest: +SKIP
    >>> [(d["side"], d["force"]) for d in loads]  # doctest: +SKIP
    [('Right', 'ground_force_r_v'), ('Left', 'ground_force_l_v')]
    """
    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise FileFormatError(f"{path}: cannot be read as text ({exc})") from exc
    root = parse_untrusted_xml(text, f"{path}", FileFormatError)
    out = []
    for ef in root.iter("ExternalForce"):
        def get(tag, ef=ef):
            el = ef.find(tag)
            return (el.text or "").strip() if el is not None else ""

        body = get("applied_to_body")
        out.append({"name": ef.get("name", body), "body": body, "side": _side_of(body),
                    "force": get("force_identifier"), "point": get("point_identifier"),
                    "torque": get("torque_identifier"),
                    "expressed_in": (get("force_expressed_in_body") or "ground",
                                     get("point_expressed_in_body") or "ground")})
    if not out:
        raise FileFormatError(f"{path}: no ExternalForce in this ExternalLoads file")
    return out


def ground_forces(path, *, loads=None) -> list[GroundForce]:
    """The ground reactions of a MOT/STO force file, with their sides.

    Parameters
    ----------
    path : str or Path
        The force file.
    loads : str or Path, optional
        ExternalLoads XML saying which columns act on which body.

    Raises
    ------
    FileFormatError
        A column the XML names is absent, a force is not expressed in ground, or no
        ``ground_force_v*`` columns are found.

    Examples
    --------
    >>> [(g.name, g.side) for g in ground_forces("grf_walk.mot")]  # doctest: +SKIP
    [('ground_force_r', 'Right'), ('ground_force_l', 'Left')]
    """
    table = read_sto(path)
    cols = list(table.columns)

    def block(prefix, what):
        names = [f"{prefix}{a}" for a in "xyz"]
        missing = [n for n in names if n not in cols]
        if missing:
            raise FileFormatError(f"{path}: the {what} columns {missing} are absent"
                                  f"{' (named by the ExternalLoads file)' if loads else ''}")
        return np.column_stack([table.column(n) for n in names])

    specs = []
    if loads is not None:
        for d in external_loads(loads):
            if d["expressed_in"] != ("ground", "ground"):
                raise FileFormatError(f"{loads}: {d['name']} is expressed in {d['expressed_in']}, not ground; "
                                      "gaitdyn reads ground reactions expressed in ground")
            specs.append((d["name"], d["side"], d["force"], d["point"], d["torque"]))
    else:
        for c in cols:
            m = re.fullmatch(r"((?:\d+_)?(?:[lr]_)?ground_force_(?:[lr]_)?)vx", c)
            if m:
                stem = m.group(1)
                torque = re.sub(r"ground_force_", "ground_torque_", stem)
                specs.append((stem.rstrip("_"), _side_of(stem), f"{stem}v", f"{stem}p", torque))
        if not specs:
            raise FileFormatError(f"{path}: no ground_force_vx column; give --loads ExternalLoads.xml to name "
                                  "the force columns")
    return [GroundForce(name, side, table.time.copy(), block(f, "force"), block(p, "point"), block(t, "torque"))
            for name, side, f, p, t in specs]


def _sampled(g: GroundForce, time, cutoff, threshold):
    """Force, moment about the origin, CoP and free moment of ``g`` at ``time``, filtered at ``cutoff``
    (then linearly interpolated), and ``g``'s unfiltered load at ``time`` (:func:`frame_means`;
    None without a cutoff: the first four are unfiltered then)."""
    f = np.nan_to_num(g.force)
    loaded = np.abs(f[:, 1]) > threshold
    p = np.where(loaded[:, None], np.nan_to_num(g.point), 0.0)
    m = np.cross(p, f) + np.nan_to_num(g.torque)
    dt = np.diff(g.time)
    if len(dt) == 0 or np.any(dt <= 0):
        raise InputShapeError(f"force {g.name}: its time column must increase")
    rate = 1.0 / np.median(dt)
    if time[0] < g.time[0] - 0.5 / rate or time[-1] > g.time[-1] + 0.5 / rate:
        raise InputShapeError(f"force {g.name} covers {g.time[0]:.3f}-{g.time[-1]:.3f} s, the markers "
                              f"{time[0]:.3f}-{time[-1]:.3f} s; give force and marker files of the same trial")
    ground = np.array([0.0, float(np.median(g.point[loaded, 1])) if loaded.any() else 0.0, 0.0])
    normal = np.array([0.0, 1.0, 0.0])

    def at_markers(fs, ms, floor):
        cop, free = centre_of_pressure(fs, ms - np.cross(ground, fs), ground, normal, floor)
        return fs, ms, cop, free, floor

    unfiltered = None
    if cutoff is not None:  # the contact rule of gaitdyn.mocap.plate_filter, at the force file's rate
        f0, m0 = np.where(loaded[:, None], f, 0.0), np.where(loaded[:, None], m, 0.0)
        unfiltered = at_markers(*frame_means(g.time, np.hstack([f0, m0]), time).reshape(len(time), 2, 3)
                                .transpose(1, 0, 2), threshold)
        f, m, threshold = filter_wrench(f, m, normal, rate, cutoff, threshold)
    fs = np.column_stack([np.interp(time, g.time, f[:, k]) for k in range(3)])
    ms = np.column_stack([np.interp(time, g.time, m[:, k]) for k in range(3)])
    return (*at_markers(fs, ms, threshold), unfiltered)


def read_trc_grf(trc, grf, *, loads=None, cutoff=None, cop_threshold: float = CONTACT_N):
    """A :class:`Trial` from a TRC marker file and a ground-reaction file at its own rate.

    Parameters
    ----------
    trc : str or Path
        Markers (TRC; converted to m).
    grf : str or Path
        Ground reactions (MOT/STO), any rate covering the marker times.
    loads : str or Path, optional
        ExternalLoads XML (which force acts on which foot).
    cutoff : float, optional
        Low-pass cutoff (Hz) applied to the forces at their own rate before sampling; None: none.
    cop_threshold : float, optional
        Vertical force (N) above which a force counts as loaded.

    Returns
    -------
    Trial
        In ISB axes (``lab_to_isb`` is the identity); one :class:`ForcePlate` per force, at the
        marker times, with unknown corners, its ``side`` (None where the files do not say) and
        ``filtered_hz`` (the cutoff applied).

    Examples
    --------
    >>> trial = read_trc_grf("walk.trc", "grf.mot", loads="grf.xml", cutoff=6.0)  # doctest: +SKIP
    >>> [p.side for p in trial.forceplates]  # doctest: +SKIP
    ['Right', 'Left']
    """
    markers, time, header = read_trc(trc)
    if len(time) < 2:
        raise FileFormatError(f"{trc}: fewer than two frames")
    rate = header["DataRate"]
    plates = []
    for g in ground_forces(grf, loads=loads):
        f, m, cop, free, threshold, unfiltered = _sampled(g, time, cutoff, cop_threshold)
        corners = np.full((4, 3), np.nan)
        if unfiltered is not None:
            fu, mu, copu, freeu, floor = unfiltered
            unfiltered = ForcePlate(fu, mu, freeu, copu, corners, np.zeros(3), 0, floor, side=g.side)
        plates.append(ForcePlate(f, m, free, cop, corners, np.zeros(3), 0, threshold, side=g.side,
                                 filtered_hz=cutoff, fine_time=g.time, fine_vertical=np.nan_to_num(g.force[:, 1]),
                                 unfiltered=unfiltered))
    return Trial(markers=markers, point_rate=rate, time=time, forceplates=plates, source=Path(trc),
                 lab_to_isb=np.eye(3))
