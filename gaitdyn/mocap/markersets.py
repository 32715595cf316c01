"""Declarative maps from a lab's marker names to the landmarks of planar (sagittal) kinematics.

A :class:`MarkerSet` names, per side, the markers standing for the hip joint centre, knee,
ankle, heel and toe, plus a trunk point and the pelvis markers. Each entry is a label or a tuple
of alternatives (the first one present wins); an alternative ``"A+B"`` is the mean of A and B;
``"@hjc"`` asks for the hip joint centre regressed from the pelvis markers
(:func:`hip_joint_centre`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitdyn.errors import InputShapeError, MissingMarkerError

__all__ = [
    "MarkerSet", "PRESETS", "LANDMARKS", "detect_markerset", "load_markerset", "landmarks",
    "hip_joint_centre", "pelvis_frame", "used_labels",
]

#: Landmarks every side provides.
LANDMARKS = ("hip", "knee", "ankle", "heel", "toe")


@dataclass(frozen=True)
class MarkerSet:
    """A map from landmarks to lab marker labels.

    Attributes
    ----------
    name : str
    sides : dict
        ``{'Right': {'hip': ..., 'knee': ..., 'ankle': ..., 'heel': ..., 'toe': ...}, 'Left': ...}``;
        each value a label or tuple of alternatives.
    trunk : str or tuple, optional
        Trunk point (shoulders, C7, rib cage); None when the set has none.
    pelvis : dict, optional
        ``{'LASI': ..., 'RASI': ..., 'LPSI': ..., 'RPSI': ..., 'SACR': ...}`` for the hip regression
        (PSIS pair or sacrum).
    signature : tuple of str
        Labels whose presence identifies the set (for :func:`detect_markerset`).
    """

    name: str
    sides: dict
    trunk: object = None
    pelvis: dict = field(default_factory=dict)
    signature: tuple = ()


def _side(prefix, toe=("{s}TOE",)):
    s = prefix
    return {
        "hip": "@hjc", "knee": f"{s}KNE", "ankle": f"{s}ANK", "heel": f"{s}HEE",
        "toe": tuple(t.format(s=s) for t in toe),
    }


_PELVIS = {"LASI": "LASI", "RASI": "RASI", "LPSI": "LPSI", "RPSI": "RPSI",
           "SACR": ("SACR", "VSAC")}

PRESETS = {
    "plug-in-gait": MarkerSet(
        "plug-in-gait",
        {"Right": _side("R", ("{s}TOE", "{s}.TO")), "Left": _side("L", ("{s}TOE", "{s}.TO"))},
        trunk=("LSHO+RSHO", "C7", "CLAV"),
        pelvis=_PELVIS,
        signature=("LASI", "RASI", "RTHI", "RKNE", "RTIB", "RSHA", "RANK", "RHEE", "RTOE", "R.TO",
                   "LSHO", "RSHO", "SACR", "VSAC", "LPSI", "RPSI"),
    ),
    "cgm2": MarkerSet(
        "cgm2",
        {"Right": _side("R"), "Left": _side("L")},
        trunk=("LSHO+RSHO", "C7", "CLAV"),
        pelvis=_PELVIS,
        signature=("LASI", "RASI", "LPSI", "RPSI", "RTHI", "RKNE", "RTIB", "RANK", "RHEE",
                   "RTOE", "RFMH", "RVMH", "LFMH", "LVMH"),
    ),
    "winter": MarkerSet(
        "winter",
        {"Right": {"hip": "RIGHT HIP", "knee": "RIGHT KNEE", "ankle": "RIGHT ANKLE",
                   "heel": "RIGHT HEEL", "toe": ("RIGHT TOE", "RIGHT MT5")}},
        trunk="RIB CAGE",
        signature=("RIB CAGE", "RIGHT HIP", "RIGHT KNEE", "RIGHT FIBULA", "RIGHT ANKLE",
                   "RIGHT HEEL", "RIGHT MT5", "RIGHT TOE"),
    ),
}


def _alternatives(entry):
    return (entry,) if isinstance(entry, str) else tuple(entry)


def _present(alt, labels):
    return alt == "@hjc" or all(p in labels for p in alt.split("+"))


def detect_markerset(labels) -> MarkerSet:
    """Pick the preset whose signature labels are most present (ties: fewest missing landmarks).

    Examples
    --------
    >>> detect_markerset(["RIB CAGE", "RIGHT HIP", "RIGHT KNEE", "RIGHT ANKLE"]).name
    'winter'
    >>> detect_markerset(["LASI", "RASI", "LPSI", "RPSI", "RKNE", "RTIB", "RFMH"]).name
    'cgm2'
    """
    labels = set(labels)

    def score(ms):
        sig = sum(lab in labels for lab in ms.signature) / max(len(ms.signature), 1)
        found = sum(
            any(_present(a, labels) for a in _alternatives(e))
            for side in ms.sides.values() for e in side.values()
        )
        return (found, sig)

    best = max(PRESETS.values(), key=score)
    if score(best)[0] == 0:
        raise MissingMarkerError(
            f"no marker-set preset ({', '.join(PRESETS)}) matches the labels "
            f"{sorted(labels)[:12]}…; give a map with load_markerset()"
        )
    return best


def load_markerset(source) -> MarkerSet:
    """A marker set from a preset name, a dict, or a JSON file with the same keys.

    The dict/JSON holds ``name``, ``sides`` (side → landmark → label or list of alternatives),
    and optionally ``trunk``, ``pelvis`` and ``signature``.

    Examples
    --------
    >>> ms = load_markerset({"name": "mine", "sides": {"Right": {"hip": "RGT", "knee": "RK",
    ...                      "ankle": "RA", "heel": "RH", "toe": ["RT", "RM5"]}}})
    >>> ms.sides["Right"]["toe"]
    ('RT', 'RM5')
    """
    if isinstance(source, MarkerSet):
        return source
    if isinstance(source, str) and source in PRESETS:
        return PRESETS[source]
    if isinstance(source, (str, Path)):
        try:
            source = json.loads(Path(source).read_text())
        except (OSError, ValueError) as exc:
            raise InputShapeError(f"{source}: not a marker-set preset or JSON file ({exc})") from exc
    if not isinstance(source, dict) or "sides" not in source:
        raise InputShapeError("a marker-set map needs a 'sides' entry: side → landmark → label")

    def tup(v):
        return v if isinstance(v, str) or v is None else tuple(v)

    sides = {s: {k: tup(v) for k, v in d.items()} for s, d in source["sides"].items()}
    for s, d in sides.items():
        missing = [k for k in LANDMARKS if k not in d]
        if missing:
            raise InputShapeError(f"marker-set side {s!r} lacks landmarks {missing}")
    return MarkerSet(
        str(source.get("name", "user")), sides, tup(source.get("trunk")),
        {k: tup(v) for k, v in (source.get("pelvis") or {}).items()},
        tuple(source.get("signature", ())),
    )


def _resolve(entry, markers):
    for alt in _alternatives(entry):
        parts = alt.split("+")
        if all(p in markers for p in parts):
            return np.mean([np.asarray(markers[p], float) for p in parts], axis=0)
    return None


def pelvis_frame(markers, ms: MarkerSet | None = None):
    """Per-frame pelvis axes from ASIS and PSIS (or sacrum) markers.

    Returns ``origin`` (mid-ASIS, (N, 3)), ``axes`` (N, 3, 3) whose rows are the pelvis
    anterior, superior and right unit vectors, the pelvis width (inter-ASIS distance, (N,)) and
    depth (mid-ASIS to mid-PSIS or sacrum, (N,)) in the markers' axes (ISB pelvis: origin mid-ASIS,
    X anterior in the ASIS–PSIS plane, Z from left to right ASIS, Y = Z × X).

    Examples
    --------
    >>> import numpy as np
    >>> mk = {"LASI": np.array([[0.1, 1.0, -0.12]]), "RASI": np.array([[0.1, 1.0, 0.12]]),
    ...       "SACR": np.array([[-0.05, 1.0, 0.0]])}
    >>> o, ax, width, depth = pelvis_frame(mk)
    >>> ax[0]
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    """
    pel = (ms.pelvis if ms is not None and ms.pelvis else _PELVIS)
    lasi, rasi = _resolve(pel.get("LASI", "LASI"), markers), _resolve(pel.get("RASI", "RASI"),
                                                                      markers)
    back = None
    if "LPSI" in pel and "RPSI" in pel:
        lp, rp = _resolve(pel["LPSI"], markers), _resolve(pel["RPSI"], markers)
        if lp is not None and rp is not None:
            back = 0.5 * (lp + rp)
    if back is None and "SACR" in pel:
        back = _resolve(pel["SACR"], markers)
    if lasi is None or rasi is None or back is None:
        raise MissingMarkerError(
            "pelvis frame needs LASI, RASI and LPSI+RPSI or SACR "
            f"(map {ms.name if ms else 'default'}: {pel}); none of the alternatives is present"
        )
    origin = 0.5 * (lasi + rasi)
    z = rasi - lasi
    with np.errstate(invalid="ignore", divide="ignore"):  # coincident markers (a damaged frame): NaN, missing
        z /= np.linalg.norm(z, axis=-1, keepdims=True)
        a = origin - back
        x = a - np.sum(a * z, axis=-1, keepdims=True) * z
        x /= np.linalg.norm(x, axis=-1, keepdims=True)
    y = np.cross(z, x)
    return origin, np.stack([x, y, z], axis=-2), np.linalg.norm(rasi - lasi, axis=-1), \
        np.linalg.norm(origin - back, axis=-1)


def hip_joint_centre(markers, side, *, method="harrington", ms=None, leg_length=None,
                     asis_trochanter=None, marker_radius=0.007):
    """Hip joint centre (m) from pelvis markers by regression.

    Parameters
    ----------
    markers : dict of str to ndarray, shape (N, 3)
        Trajectories (m) in any right-handed axes in which the subject's right is ``RASI − LASI``.
    side : {'Right', 'Left'}
    method : {'harrington', 'davis'}
        ``'harrington'`` (default): Harrington M.E., Zavatsky A.B., Lawson S.E.M., Yuan Z.,
        Theologis T.N. (2007), *Prediction of the hip joint centre in adults, children, and
        patients with cerebral palsy based on magnetic resonance imaging*, J. Biomech. 40(3),
        595–602: in the pelvis frame (origin mid-ASIS; x anterior, y superior, z right; mm),
        ``x = −0.24 PD − 9.9``, ``y = −0.30 PW − 10.9``, ``z = ±(0.33 PW + 7.3)`` (+ right), with
        PW the inter-ASIS distance and PD the mid-ASIS to mid-PSIS (or sacrum) distance, taken
        as their medians over the trial.
        ``'davis'``: Davis R.B., Õunpuu S., Tyburski D., Gage J.R. (1991), *A gait analysis data
        collection and reduction technique*, Hum. Mov. Sci. 10, 575–587 (the Plug-in-Gait
        form): ``C = 0.115 LL − 15.3``, ``θ = 0.5 rad``, ``β = 0.314 rad``, ``x = C cosθ sinβ −
        (AT + r) cosβ``, lateral ``= ±(PW/2 − C sinθ)`` (outwards), ``y = −C cosθ cosβ − (AT + r)
        sinβ`` (downwards); LL the leg length, AT the ASIS–trochanter distance (default
        ``0.1288 LL − 48.56`` mm), r the marker radius. Needs ``leg_length``.
    ms : MarkerSet, optional
        Pelvis marker names (default LASI, RASI, LPSI/RPSI or SACR/VSAC).
    leg_length, asis_trochanter, marker_radius : float, optional
        In metres (Davis only).

    Returns
    -------
    ndarray, shape (N, 3)

    Examples
    --------
    >>> import numpy as np
    >>> mk = {"LASI": np.array([[0.1, 1.0, -0.12]]), "RASI": np.array([[0.1, 1.0, 0.12]]),
    ...       "LPSI": np.array([[-0.06, 1.0, -0.04]]), "RPSI": np.array([[-0.06, 1.0, 0.04]])}
    >>> np.round(hip_joint_centre(mk, "Right") - [0.1, 1.0, 0.0], 4)
    array([[-0.0483, -0.0829,  0.0865]])
    """
    origin, axes, pw, pd = pelvis_frame(markers, ms)
    pw_mm, pd_mm = 1000 * np.nanmedian(pw), 1000 * np.nanmedian(pd)
    sgn = {"Right": 1.0, "Left": -1.0}.get(side)
    if sgn is None:
        raise InputShapeError(f"side must be 'Right' or 'Left', got {side!r}")
    if method == "harrington":
        local = np.array([-0.24 * pd_mm - 9.9, -0.30 * pw_mm - 10.9, sgn * (0.33 * pw_mm + 7.3)])
    elif method == "davis":
        if leg_length is None:
            raise InputShapeError("Davis hip regression needs leg_length (m)")
        ll = 1000 * leg_length
        at = 1000 * asis_trochanter if asis_trochanter is not None else 0.1288 * ll - 48.56
        r = 1000 * marker_radius
        c, th, be = 0.115 * ll - 15.3, 0.5, 0.314
        local = np.array([
            c * np.cos(th) * np.sin(be) - (at + r) * np.cos(be),
            -c * np.cos(th) * np.cos(be) - (at + r) * np.sin(be),
            sgn * (pw_mm / 2 - c * np.sin(th)),
        ])
    else:
        raise InputShapeError(f"unknown hip regression {method!r}: 'harrington' or 'davis'")
    return origin + np.einsum("k,nkj->nj", local / 1000.0, axes)


def landmarks(markers, ms=None, *, hip_method="harrington", **hip_options):
    """Landmark trajectories for planar kinematics.

    Parameters
    ----------
    markers : dict of str to ndarray, shape (N, 3)
        Trajectories (m). A :class:`~gaitdyn.mocap.trial.Trial` is accepted too.
    ms : MarkerSet, str or dict, optional
        Map or preset name; detected from the labels when omitted.
    hip_method : str
        Regression for ``'@hjc'`` entries (see :func:`hip_joint_centre`).

    Returns
    -------
    dict
        ``{'Right': {'hip', 'knee', 'ankle', 'heel', 'toe'}, 'Left': {...}, 'trunk': (N, 3) or
        None, 'markerset': name}``.

    Raises
    ------
    MissingMarkerError
        Naming every absent landmark, its candidate labels and the map.

    Examples
    --------
    >>> import numpy as np
    >>> mk = {k: np.zeros((2, 3)) for k in ["RIGHT HIP", "RIGHT KNEE", "RIGHT ANKLE",
    ...                                     "RIGHT HEEL", "RIGHT TOE", "RIB CAGE"]}
    >>> sorted(landmarks(mk)["Right"])
    ['ankle', 'heel', 'hip', 'knee', 'toe']
    """
    markers = getattr(markers, "markers", markers)
    ms = detect_markerset(markers) if ms is None else load_markerset(ms)
    out, missing = {"markerset": ms.name}, []
    for side, entries in ms.sides.items():
        out[side] = {}
        for name, entry in entries.items():
            if entry == "@hjc" or _alternatives(entry) == ("@hjc",):
                try:
                    out[side][name] = hip_joint_centre(markers, side, method=hip_method, ms=ms,
                                                       **hip_options)
                except MissingMarkerError as exc:
                    missing.append(f"{side} {name} (regression: {exc})")
                continue
            val = _resolve(entry, markers)
            if val is None:
                missing.append(f"{side} {name} {list(_alternatives(entry))}")
            else:
                out[side][name] = val
    if missing:
        raise MissingMarkerError(
            f"marker set {ms.name!r}: absent landmarks: {'; '.join(missing)}. Check the labels "
            "or give a user map (load_markerset)"
        )
    out["trunk"] = _resolve(ms.trunk, markers) if ms.trunk else None
    return out


def used_labels(ms, labels) -> list[str]:
    """The marker labels a marker set takes from a trial with these labels (for gap checks).

    Examples
    --------
    >>> used_labels("winter", ["RIGHT HIP", "RIGHT KNEE", "RIGHT ANKLE", "RIGHT HEEL", "RIGHT MT5",
    ...                        "RIB CAGE", "RIGHT FIBULA"])
    ['RIGHT HIP', 'RIGHT KNEE', 'RIGHT ANKLE', 'RIGHT HEEL', 'RIGHT MT5', 'RIB CAGE']
    """
    ms = load_markerset(ms)
    labels = set(labels)
    entries = [e for side in ms.sides.values() for e in side.values()]
    if any(_alternatives(e) == ("@hjc",) for e in entries):
        entries += [e for e in ms.pelvis.values() if e]
    if ms.trunk:
        entries.append(ms.trunk)
    out = []
    for entry in entries:
        for alt in _alternatives(entry):
            if alt != "@hjc" and _present(alt, labels):
                out += [p for p in alt.split("+") if p not in out]
                break
    return out
