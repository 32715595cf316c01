"""From landmark trajectories to a subject-scaled planar model and its configurations.

The anthropometric table gives each segment's mass, CoM fraction and radius of gyration; the
markers give its length. :func:`scale_to_landmarks` keeps the table's masses and CoM fractions,
sets thigh, shank and foot lengths to the median marker distances of the trial (hip-knee,
knee-ankle, heel-toe), places the ankle on the foot where the markers put it, and scales each
moment of inertia with the square of the length ratio (same mass, same radius of gyration as a
fraction of length).

The model's foot is the heel->toe *marker* line: with no standing trial to calibrate against, the
ankle angle of the model (and the dorsiflexion gaitdyn reports) is the angle between that line and
the perpendicular to the shank.

:func:`planar_coordinates` turns landmarks into Pinocchio configurations of ``leg3`` (one side,
root at its hip joint centre) or ``body7`` (root at the mid-hip point, both legs), using the
absolute segment angles of :mod:`gaitdyn.mocap.kinematics` (from the vertical, counter-clockwise
about +Z positive; the foot from the horizontal):

- root rotation: the thigh's angle (``leg3``) or the HAT's, hip -> trunk point (``body7``);
- ``q_hip = thigh - HAT``, ``q_knee = shank - thigh``, ``q_ankle = foot - shank``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from gaitdyn.anthropometry import Segment, SubjectParameters
from gaitdyn.conventions import Side, joint_name
from gaitdyn.errors import InputShapeError
from gaitdyn.mocap.kinematics import angle_from_vertical, segment_angles
from gaitdyn.models import body7, leg3


@dataclass(frozen=True)
class ModelKind:
    """How a planar model covers the legs: one whole-body model (``body7``: HAT and both legs) or
    one model per leg (``leg3``: root at that leg's hip joint centre)."""

    name: str
    whole_body: bool

    def builds(self, params: SubjectParameters, all_sides, sides) -> list[tuple[str, str, tuple[Side, ...]]]:
        """``(model name, URDF, legs it carries)`` for each model the job runs.

        A whole-body model carries every leg the markers give (``all_sides``); a one-leg model is
        built for each reported side (``sides``).
        """
        if self.whole_body:
            return [(self.name, body7(params), tuple(all_sides))]
        return [(f"{self.name}_{s.code}", leg3(params, side=s.code), (s,)) for s in sides]


#: The models the moments job runs, by name.
MODEL_KINDS = {"body7": ModelKind("body7", whole_body=True), "leg3": ModelKind("leg3", whole_body=False)}


def _resize(seg: Segment, length: float, **extra) -> Segment:
    k = length / seg.length
    return dataclasses.replace(seg, length=float(length), com=seg.com * k,
                               inertia=tuple(i * k * k for i in seg.inertia), **extra)


def landmark_geometry(lm: dict, side: str = "Right") -> dict[str, float]:
    """Median segment lengths and the ankle's place on the foot from one side's landmarks.

    Returns
    -------
    dict
        ``thigh``, ``shank``, ``foot`` lengths (m; 3-D marker distances), ``ankle_from_heel``
        (m along heel -> toe) and ``ankle_height`` (m from the heel-toe line, positive above it).

    Notes
    -----
    Two segment-length definitions exist in gaitdyn and disagree: this one (the median 3-D distance
    between the landmarks) and :func:`gaitdyn.mocap.kinematics.segment_lengths` (the sagittal X-Y
    projection, per frame). For sizing the model this one is right: a rigid segment's length is the
    3-D distance between its joint centres and does not change, while its sagittal projection is
    shorter by the cosine of the segment's out-of-plane angle (hip abduction, a knee marker's lateral
    offset, a toe-out foot) and changes frame by frame, so its median would shrink the model's
    segments and their inertia. The projection is what the planar kinematics see: use it to check how
    far a trial departs from the planar assumption, not to scale a model.

    Examples
    --------
    >>> import numpy as np
    >>> one = lambda *p: np.array([p], float)
    >>> lm = {"Right": {"hip": one(0, .9, 0), "knee": one(0, .5, 0), "ankle": one(0, .1, 0),
    ...                 "heel": one(-.05, .05, 0), "toe": one(.15, .05, 0)}}
    >>> {k: round(v, 3) for k, v in landmark_geometry(lm).items()}
    {'thigh': 0.4, 'shank': 0.4, 'foot': 0.2, 'ankle_from_heel': 0.05, 'ankle_height': 0.05}
    """
    s = lm[side]

    def dist(a, b):
        return float(np.nanmedian(np.linalg.norm(s[a] - s[b], axis=1)))

    u = s["toe"][:, :2] - s["heel"][:, :2]
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    a = s["ankle"][:, :2] - s["heel"][:, :2]
    along = np.nanmedian(np.sum(a * u, axis=1))
    above = np.nanmedian(u[:, 0] * a[:, 1] - u[:, 1] * a[:, 0])
    return {"thigh": dist("hip", "knee"), "shank": dist("knee", "ankle"), "foot": dist("heel", "toe"),
            "ankle_from_heel": float(along), "ankle_height": float(above)}


def scale_to_landmarks(params: SubjectParameters, lm: dict, sides=("Right", "Left")) -> SubjectParameters:
    """The subject's segment table with thigh, shank and foot sized to the markers.

    Lengths are averaged over the sides given (the planar models have two identical legs).

    Examples
    --------
    >>> import numpy as np
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> one = lambda *p: np.array([p], float)
    >>> lm = {"Right": {"hip": one(0, .9, 0), "knee": one(0, .5, 0), "ankle": one(0, .1, 0),
    ...                 "heel": one(-.05, .05, 0), "toe": one(.15, .05, 0)}}
    >>> p = scale_to_landmarks(segment_parameters(1.75, 70.0), lm, sides=("Right",))
    >>> round(p["thigh"].length, 3), round(p["thigh"].mass, 3)
    (0.4, 9.912)
    """
    geos = [landmark_geometry(lm, s) for s in sides]
    geo = {k: float(np.mean([g[k] for g in geos])) for k in geos[0]}
    segs = dict(params.segments)
    segs["thigh"] = _resize(segs["thigh"], geo["thigh"])
    segs["shank"] = _resize(segs["shank"], geo["shank"])
    segs["foot"] = _resize(segs["foot"], geo["foot"], ankle_from_heel=geo["ankle_from_heel"],
                           ankle_height=geo["ankle_height"])
    return dataclasses.replace(params, segments=segs)


def model_segment_angles(lm: dict, model, *, side: str = "Right") -> tuple[np.ndarray, np.ndarray]:
    """Root position and absolute segment angles of a ``leg3`` or ``body7`` model from landmarks.

    Parameters
    ----------
    lm : dict
        Landmarks (ISB) as from :func:`gaitdyn.mocap.markersets.landmarks`. ``body7`` takes the
        HAT's angle from the mid-hip -> trunk line; with no trunk landmark the HAT is upright.
    model : pinocchio.Model
        A ``leg3`` (of ``side``) or ``body7`` model.

    Returns
    -------
    root : ndarray, shape (N, 2)
        The root joint's world x, y (the hip joint centre for ``leg3``, the mid-hip point for
        ``body7``), m.
    angles : ndarray, shape (N, n_segments)
        Absolute angles, rad, in the column order of
        :func:`gaitdyn.dynamics.segment_names`: thigh, shank (from the vertical),
        foot (heel -> toe from the horizontal), HAT (from the vertical); unwrapped in time.

    Examples
    --------
    >>> import numpy as np
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> one = lambda *p: np.array([p], float)
    >>> lm = {"Right": {"hip": one(0, .9, 0), "knee": one(.1, .5, 0), "ankle": one(.1, .1, 0),
    ...                 "heel": one(.05, .05, 0), "toe": one(.25, .05, 0)}}
    >>> root, angles = model_segment_angles(lm, load(leg3(segment_parameters(1.75, 70))).model)
    >>> root.tolist(), (angles.round(3) + 0.0).tolist()
    ([[0.0, 0.9]], [[0.245, 0.0, 0.0]])
    """
    from gaitdyn.dynamics import segment_names

    names = segment_names(model)
    if "hat" in names:
        mid = 0.5 * (lm[Side.RIGHT]["hip"] + lm[Side.LEFT]["hip"])
        hat = angle_from_vertical(mid, lm["trunk"]) if lm.get("trunk") is not None else np.zeros(len(mid))
        by_name, root = {"hat": hat}, mid
        legs = (Side.RIGHT, Side.LEFT)
    else:
        by_name, root, legs = {}, lm[side]["hip"], (side,)
    for s in legs:
        for seg, angle in segment_angles(lm[s]).items():
            by_name[joint_name(seg, s)] = angle
    missing = [n for n in names if n not in by_name]
    if missing:
        raise InputShapeError(f"no landmarks give the angle of segment(s) {', '.join(missing)}")
    angles = np.unwrap(np.column_stack([by_name[n] for n in names]), axis=0)
    return np.asarray(root)[:, :2], angles
