"""Declarative maps from a lab's marker names to the landmarks of planar (sagittal) kinematics.

A :class:`MarkerSet` names, per side, the markers standing for the hip joint centre, knee,
ankle, heel and toe, plus a trunk point and the pelvis markers. Each entry is a label or a tuple
of alternatives (the first one present wins); an alternative ``"A+B"`` is the mean of A and B;
``"@hjc"`` asks for the hip joint centre regressed from the pelvis markers
(:func:`hip_joint_centre`).

Labels match case-insensitively, without a subject prefix (``Name:RASI``) and with spaces, dots,
underscores and hyphens ignored (:func:`normalise_label`): the preset label ``R_ASIS`` finds
``r asis``, ``R.ASIS`` and ``Pat01:R_ASIS``.

Presets (:data:`PRESETS`): ``plug-in-gait`` (Helen Hayes / Vicon PiG), ``cgm2``, ``davis``
(Davis / BTS), ``qualisys`` (Qualisys anatomical lower body), ``opensim`` (the full-body sets of
OpenSim's gait models, Rajagopal 2016), ``clusters`` (technical thigh/shank clusters whose joint
landmarks come from a standing trial, :mod:`gaitdyn.mocap.calibration`), ``isb`` (ISB
anatomical-landmark names ``L_/R_`` + ``IAS``, ``IPS``, ``FTC``, ``FLE``, ``FME``, ``TTC``,
``FAL``, ``TAM``, ``FCC``, ``FM1``, ``FM2``, ``FM5``; Wu et al. 2002) and ``winter`` (Winter's
2-D set).

A user map is JSON with the same fields::

    {"name": "mylab",
     "sides": {"Right": {"hip": "@hjc", "knee": "RKNEE", "ankle": ["RMAL+RMMAL", "RMAL"],
                         "heel": "RHEEL", "toe": "RMT2"},
               "Left":  {...}},
     "pelvis": {"LASI": "LASIS", "RASI": "RASIS", "LPSI": "LPSIS", "RPSI": "RPSIS", "SACR": "SACRUM"},
     "trunk": "C7",
     "clusters": {"Right": {"thigh": ["RTH1", "RTH2", "RTH3"], "shank": ["RSH1", "RSH2", "RSH3"]}}}

``pelvis`` is needed where a side's ``hip`` is ``"@hjc"``; ``clusters`` only with a static trial.
``gaitdyn markers FILE -o map.json`` writes such a template from a file's labels.
"""

from __future__ import annotations

import functools
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitdyn.errors import InputShapeError, MissingMarkerError

__all__ = [
    "MarkerSet", "PRESETS", "LANDMARKS", "detect_markerset", "load_markerset", "landmarks",
    "hip_joint_centre", "pelvis_frame", "used_labels", "normalise_label", "match_presets",
    "foot_labels", "pelvis_labels", "markerset_template",
]

#: Landmarks every side provides.
LANDMARKS = ("hip", "knee", "ankle", "heel", "toe")
_SIDE_LETTER = {"Right": "R", "Left": "L"}


@functools.lru_cache(maxsize=4096)
def normalise_label(label) -> str:
    """A label as matched: no subject prefix, lower case, no spaces, dots, underscores, hyphens.

    Examples
    --------
    >>> [normalise_label(s) for s in ("Pat01:RASI", "r asis", "R_ASIS", "R.ASIS", "l knee 1")]
    ['rasi', 'rasis', 'rasis', 'rasis', 'lknee1']
    """
    return re.sub(r"[\s._\-]", "", str(label).rsplit(":", 1)[-1]).lower()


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
    clusters : dict, optional
        ``{side: {segment: (labels, ...)}}``: technical clusters for static calibration.
    """

    name: str
    sides: dict
    trunk: object = None
    pelvis: dict = field(default_factory=dict)
    signature: tuple = ()
    clusters: dict = field(default_factory=dict)


def _sides(template: dict, clusters: dict | None = None):
    """Per-side entries from a template whose ``{s}`` is the side letter (R, L)."""
    def fill(v, s):
        return v.format(s=s) if isinstance(v, str) else tuple(a.format(s=s) for a in v)

    sides = {side: {k: fill(v, s) for k, v in template.items()} for side, s in _SIDE_LETTER.items()}
    cl = {side: {seg: fill(v, s) for seg, v in clusters.items()} for side, s in _SIDE_LETTER.items()} \
        if clusters else {}
    return sides, cl


def _preset(name, template, *, pelvis, trunk=None, signature=(), clusters=None):
    sides, cl = _sides(template, clusters)
    return MarkerSet(name, sides, trunk, pelvis, tuple(signature), cl)


_PELVIS = {"LASI": "LASI", "RASI": "RASI", "LPSI": "LPSI", "RPSI": "RPSI", "SACR": ("SACR", "VSAC")}
_PIG = {"hip": "@hjc", "knee": "{s}KNE", "ankle": "{s}ANK", "heel": "{s}HEE", "toe": ("{s}TOE", "{s}.TO")}

PRESETS = {
    "plug-in-gait": _preset(
        "plug-in-gait", _PIG, pelvis=_PELVIS, trunk=("LSHO+RSHO", "C7", "CLAV"),
        signature=("LASI", "RASI", "RTHI", "RKNE", "RTIB", "RSHA", "RANK", "RHEE", "RTOE", "R.TO",
                   "LSHO", "RSHO", "SACR", "VSAC", "LPSI", "RPSI")),
    "cgm2": _preset(
        "cgm2", {**_PIG, "toe": "{s}TOE"}, pelvis=_PELVIS, trunk=("LSHO+RSHO", "C7", "CLAV"),
        signature=("LASI", "RASI", "LPSI", "RPSI", "RTHI", "RKNE", "RTIB", "RANK", "RHEE",
                   "RTOE", "RFMH", "RVMH", "LFMH", "LVMH")),
    "davis": _preset(
        "davis", {"hip": "@hjc", "knee": "{s} knee 1", "ankle": ("{s} mall", "{s} ankle"), "heel": "{s} heel",
                  "toe": ("{s} met", "{s} toe")},
        pelvis={"LASI": "l asis", "RASI": "r asis", "SACR": "sacrum"}, trunk=("l should+r should", "c7"),
        signature=("r asis", "l asis", "sacrum", "r bar 1", "r bar 2", "r knee 1", "r mall", "r met",
                   "r heel", "r thigh", "c7", "r should")),
    "qualisys": _preset(
        "qualisys", {"hip": "@hjc", "knee": "{s}_knjntln", "ankle": "{s}_ankle", "heel": "{s}_heel",
                     "toe": "{s}_toe"},
        pelvis={"LASI": "l_asis", "RASI": "r_asis", "SACR": "sacrum"}, trunk=("l_shoulder+r_shoulder", "th12"),
        signature=("r_asis", "l_asis", "sacrum", "r_knjntln", "r_tubtib", "r_suppat", "r_ankle", "r_heel",
                   "r_toe", "th12")),
    "opensim": _preset(
        "opensim", {"hip": "@hjc", "knee": ("{s}.Knee+{s}.MKnee", "{s}.Knee"),
                    "ankle": ("{s}.Ankle+{s}.MAnkle", "{s}.Ankle"), "heel": "{s}.Heel", "toe": ("{s}.Toe", "{s}.MT5")},
        pelvis={"LASI": "L.ASIS", "RASI": "R.ASIS", "LPSI": "L.PSIS", "RPSI": "R.PSIS", "SACR": "S2"},
        trunk=("L.Shoulder+R.Shoulder", "L.Clavicle+R.Clavicle"),
        signature=("R.ASIS", "L.ASIS", "R.PSIS", "L.PSIS", "S2", "R.TH1", "R.SH1", "R.Knee", "R.Ankle", "R.Heel",
                   "R.MT5", "R.Toe", "R.Shoulder"),
        clusters={"thigh": ("{s}.TH1", "{s}.TH2", "{s}.TH3", "{s}.TH4"),
                  "shank": ("{s}.SH1", "{s}.SH2", "{s}.SH3", "{s}.SH4")}),
    "clusters": _preset(
        "clusters", {"hip": "@hjc", "knee": "{s}_KNEE_LAT+{s}_KNEE_MED", "ankle": "{s}_ANKLE_LAT+{s}_ANKLE_MED",
                     "heel": "{s}_HEEL", "toe": ("{s}_MT_1+{s}_MT_5", "{s}_MT_5", "{s}_MT_1")},
        pelvis={"LASI": "L_ASIS", "RASI": "R_ASIS", "SACR": "SACRUM"},
        signature=("R_ASIS", "L_ASIS", "SACRUM", "R_THIGH_1", "R_THIGH_2", "R_SHANK_1", "R_SHANK_2", "R_HEEL",
                   "R_MT_1", "R_MT_5", "R_KNEE_LAT", "R_ANKLE_LAT"),
        clusters={"thigh": ("{s}_THIGH_1", "{s}_THIGH_2", "{s}_THIGH_3", "{s}_THIGH_4"),
                  "shank": ("{s}_SHANK_1", "{s}_SHANK_2", "{s}_SHANK_3", "{s}_SHANK_4")}),
    "isb": _preset(
        "isb", {"hip": "@hjc", "knee": ("{s}_FLE+{s}_FME", "{s}_FLE"), "ankle": ("{s}_FAL+{s}_TAM", "{s}_FAL"),
                "heel": "{s}_FCC", "toe": ("{s}_FM1+{s}_FM5", "{s}_FM2", "{s}_FM5", "{s}_FM1")},
        pelvis={"LASI": "L_IAS", "RASI": "R_IAS", "LPSI": "L_IPS", "RPSI": "R_IPS"},
        trunk=("L_SAE+R_SAE", "CV7", "C7"),
        signature=("L_IAS", "R_IAS", "L_IPS", "R_IPS", "R_FTC", "R_FLE", "R_FME", "R_TTC", "R_FAL", "R_TAM",
                   "R_FCC", "R_FM1", "R_FM5")),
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


def _index(labels) -> dict:
    """Normalised label → label as in the trial (the first of any that normalise alike)."""
    out = {}
    for lab in labels:
        out.setdefault(normalise_label(lab), lab)
    return out


def _find(alt, index):
    """Trial labels of the ``+``-parts of ``alt``, or None when one is absent."""
    parts = [index.get(normalise_label(p)) for p in alt.split("+")]
    return None if any(p is None for p in parts) else parts


def _pelvis_ok(ms, index):
    pel = ms.pelvis or _PELVIS
    has = {k: any(_find(a, index) for a in _alternatives(v)) for k, v in pel.items()}
    return has.get("LASI") and has.get("RASI") and ((has.get("LPSI") and has.get("RPSI")) or has.get("SACR"))


def _present(alt, index, ms=None):
    if alt == "@hjc":
        return ms is None or bool(_pelvis_ok(ms, index))
    return _find(alt, index) is not None


def match_presets(labels, static_labels=()) -> list[tuple[MarkerSet, list[str]]]:
    """Every preset with the landmarks it lacks in ``labels``, best first.

    ``static_labels`` are the labels of a standing trial: landmarks rebuilt from clusters by
    static calibration count as present when the preset has clusters there.

    Examples
    --------
    >>> ms, lacking = match_presets(["LASI", "RASI", "SACR", "RKNE", "RANK", "RHEE", "RTOE"])[0]
    >>> ms.name, lacking
    ('plug-in-gait', ['Left knee', 'Left ankle', 'Left heel', 'Left toe'])
    """
    index = _index(labels)
    both = _index(list(labels) + list(static_labels))

    def lacking(ms):
        have = both if (static_labels and ms.clusters) else index
        return [f"{side} {name}" for side, entries in ms.sides.items() for name, e in entries.items()
                if not any(_present(a, have, ms) for a in _alternatives(e))]

    def score(ms):
        sig = sum(normalise_label(lab) in index for lab in ms.signature) / max(len(ms.signature), 1)
        found = sum(len(e) for e in ms.sides.values()) - len(lacking(ms))
        return (found, sig)

    ranked = sorted(PRESETS.values(), key=score, reverse=True)
    return [(ms, lacking(ms)) for ms in ranked]


def detect_markerset(labels, static_labels=()) -> MarkerSet:
    """Pick the preset with the most landmarks present (ties: most signature labels present).

    Examples
    --------
    >>> detect_markerset(["RIB CAGE", "RIGHT HIP", "RIGHT KNEE", "RIGHT ANKLE"]).name
    'winter'
    >>> detect_markerset(["LASI", "RASI", "LPSI", "RPSI", "RKNE", "RTIB", "RFMH"]).name
    'cgm2'
    >>> detect_markerset(["Sub:L_IAS", "Sub:R_IAS", "Sub:L_IPS", "Sub:R_IPS", "Sub:R_FLE"]).name
    'isb'
    """
    labels = list(labels)
    best, lacking = match_presets(labels, static_labels)[0]
    if len(lacking) == sum(len(e) for e in best.sides.values()):
        raise MissingMarkerError(
            f"no marker-set preset ({', '.join(PRESETS)}) matches the labels "
            f"{sorted(labels)[:12]}…; run `gaitdyn markers FILE -o map.json` and give the map"
        )
    return best


def load_markerset(source) -> MarkerSet:
    """A marker set from a preset name, a dict, or a JSON file with the same keys.

    The dict/JSON holds ``name``, ``sides`` (side → landmark → label or list of alternatives),
    and optionally ``trunk``, ``pelvis``, ``signature`` and ``clusters`` (see the module notes).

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
            raise InputShapeError(f"{source}: not a marker-set preset ({', '.join(PRESETS)}) or JSON file "
                                  f"({exc})") from exc
    if not isinstance(source, dict) or "sides" not in source:
        raise InputShapeError("a marker-set map needs a 'sides' entry: side → landmark → label")

    def tup(v):
        return v if isinstance(v, str) or v is None else tuple(v)

    sides = {s: {k: tup(v) for k, v in d.items()} for s, d in source["sides"].items()}
    for s, d in sides.items():
        if s not in _SIDE_LETTER:
            raise InputShapeError(f"marker-set side {s!r} is not 'Right' or 'Left'")
        missing = [k for k in LANDMARKS if not d.get(k)]
        if missing:
            raise InputShapeError(f"marker-set side {s!r} lacks landmarks {missing}")
    clusters = {s: {seg: tuple(v) for seg, v in d.items()} for s, d in (source.get("clusters") or {}).items()}
    return MarkerSet(
        str(source.get("name", "user")), sides, tup(source.get("trunk")),
        {k: tup(v) for k, v in (source.get("pelvis") or {}).items()},
        tuple(source.get("signature", ())), clusters,
    )


def _resolve(entry, markers, index=None):
    index = _index(markers) if index is None else index
    for alt in _alternatives(entry):
        parts = _find(alt, index)
        if parts is not None:
            return np.mean([np.asarray(markers[p], float) for p in parts], axis=0)
    return None


def _labels_of(entry, index):
    """Trial labels the first present alternative of ``entry`` uses ([] when none)."""
    for alt in _alternatives(entry):
        if alt != "@hjc":
            parts = _find(alt, index)
            if parts is not None:
                return parts
    return []


def foot_labels(ms, labels) -> dict:
    """``{side: label}`` of one marker on each foot (heel, else toe, else ankle), from the marker set.

    Examples
    --------
    >>> foot_labels("qualisys", ["r_heel", "l_toe", "l_ankle"])
    {'Right': 'r_heel', 'Left': 'l_toe'}
    """
    ms, index = load_markerset(ms), _index(labels)
    out = {}
    for side, entries in ms.sides.items():
        for name in ("heel", "toe", "ankle"):
            found = _labels_of(entries[name], index)
            if found:
                out[side] = found[0]
                break
    return out


def pelvis_labels(ms, labels) -> list[str]:
    """Trial labels of the marker set's pelvis markers (for the walking direction).

    Examples
    --------
    >>> pelvis_labels("davis", ["r asis", "l asis", "sacrum", "c7"])
    ['l asis', 'r asis', 'sacrum']
    """
    ms, index = load_markerset(ms), _index(labels)
    out = []
    for entry in (ms.pelvis or _PELVIS).values():
        out += [p for p in _labels_of(entry, index) if p not in out]
    if not out:  # a set without pelvis markers (Winter's): its hips
        for entries in ms.sides.values():
            out += [p for p in _labels_of(entries["hip"], index) if p not in out]
    return out


def markerset_template(labels, static_labels=()) -> dict:
    """A JSON-ready map for these labels: the nearest preset, with the labels found filled in.

    Entries whose landmark is absent keep the preset's candidates, for the user to replace.

    Examples
    --------
    >>> t = markerset_template(["r asis", "l asis", "sacrum", "r knee 1", "r heel", "r met"])
    >>> t["name"], t["sides"]["Right"]["knee"], t["sides"]["Right"]["ankle"]
    ('davis-user', 'r knee 1', ['R mall', 'R ankle'])
    """
    ms, _ = match_presets(labels, static_labels)[0]
    index = _index(list(labels) + list(static_labels))

    def fill(entry):
        if entry == "@hjc":
            return entry
        for alt in _alternatives(entry):
            parts = _find(alt, index)
            if parts is not None:
                return "+".join(parts)
        return list(_alternatives(entry)) if not isinstance(entry, str) else entry

    out = {"name": f"{ms.name}-user",
           "sides": {s: {k: fill(v) for k, v in d.items()} for s, d in ms.sides.items()},
           "pelvis": {k: fill(v) for k, v in (ms.pelvis or {}).items()},
           "trunk": fill(ms.trunk) if ms.trunk else None}
    if ms.clusters:
        out["clusters"] = {s: {seg: [index.get(normalise_label(m), m) for m in v] for seg, v in d.items()}
                           for s, d in ms.clusters.items()}
    return out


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
            f"marker set {ms.name!r}: absent landmarks: {'; '.join(missing)}: no label of the trial is one "
            "of these. If the trial has these landmarks under other labels, give a marker map (`gaitdyn "
            "markers FILE -o map.json` writes one to fill in; --markers map.json); a trial without them has "
            "no joint centre there, which gaitdyn does not guess"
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
    index = _index(labels)
    entries = [e for side in ms.sides.values() for e in side.values()]
    if any(_alternatives(e) == ("@hjc",) for e in entries):
        entries += [e for e in ms.pelvis.values() if e]
    if ms.trunk:
        entries.append(ms.trunk)
    out = []
    for entry in entries:
        out += [p for p in _labels_of(entry, index) if p not in out]
    return out
