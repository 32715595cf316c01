"""Planar (sagittal) kinematics from landmark trajectories in ISB axes.

Everything is projected on the sagittal XY plane (Z dropped). Angles are in radians.

Segment (absolute) angles, counter-clockwise about +Z positive (viewed from the subject's right,
X forward to the right of the picture, Y up):

- trunk, thigh, shank: angle from +Y (the vertical) of the vector from the segment's distal end
  to its proximal end (hip→shoulder for the trunk, knee→hip for the thigh, ankle→knee for the
  shank): ``theta = atan2(-v_x, v_y)``. A thigh swung forward (flexed) is positive; a trunk
  leaning forward is negative.
- foot: angle from +X (the horizontal) of the vector heel→toe, ``phi = atan2(v_y, v_x)``; toes
  up is positive.

Clinical joint angles:

- hip flexion = thigh − trunk (or − pelvis reference when given),
- knee flexion = thigh − shank (positive when flexed),
- ankle dorsiflexion = foot − shank (0 when the heel→toe line is perpendicular to the shank;
  heel and toe markers do not lie along the sole, so subtract a standing-trial offset for
  absolute values).

The model team's planar Pinocchio models use relative joint angles about +Z:
``q_hip = thigh − trunk = hip flexion``, ``q_knee = shank − thigh = −knee flexion``,
``q_ankle = foot − shank = dorsiflexion``.
"""

from __future__ import annotations

import numpy as np

from gaitdyn.conventions import ANGLE_SIGNS
from gaitdyn.errors import InputShapeError

__all__ = ["angle_from_vertical", "angle_from_horizontal", "segment_angles", "joint_angles",
           "pinocchio_q", "clinical_from_pinocchio", "segment_lengths"]


def _xy(a):
    a = np.asarray(a, float)
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise InputShapeError(f"expected an (N, 2) or (N, 3) trajectory, got shape {a.shape}")
    return a[:, :2]


def angle_from_vertical(distal, proximal):
    """Angle (rad) from +Y of the vector distal→proximal, CCW about +Z positive.

    Examples
    --------
    >>> import numpy as np
    >>> round(float(angle_from_vertical(np.array([[0.1, 0.0, 0]]), np.array([[0.0, 0.1, 0]]))[0]
    ...       / np.pi * 180), 1)
    45.0
    """
    v = _xy(proximal) - _xy(distal)
    return np.arctan2(-v[:, 0], v[:, 1])


def angle_from_horizontal(start, end):
    """Angle (rad) from +X of the vector start→end, CCW about +Z positive.

    Examples
    --------
    >>> import numpy as np
    >>> float(angle_from_horizontal(np.zeros((1, 3)), np.array([[1.0, 1.0, 0]]))[0]) == np.pi / 4
    True
    """
    v = _xy(end) - _xy(start)
    return np.arctan2(v[:, 1], v[:, 0])


def segment_angles(lm, *, side="Right", trunk=None):
    """Absolute sagittal segment angles (rad) of one side.

    Parameters
    ----------
    lm : dict
        Either one side's landmarks (``hip, knee, ankle, heel, toe``) or the output of
        :func:`gaitdyn.mocap.markersets.landmarks` (then ``side`` selects).
    trunk : ndarray, shape (N, 3), optional
        Trunk point; default ``lm['trunk']`` when present.

    Returns
    -------
    dict
        ``thigh``, ``shank`` (from vertical), ``foot`` (from horizontal) and ``trunk`` (from
        vertical, hip→trunk point) when a trunk point exists.

    Examples
    --------
    >>> import numpy as np
    >>> lm = {"hip": np.array([[0, 0.9, 0]]), "knee": np.array([[0, 0.5, 0]]),
    ...       "ankle": np.array([[0, 0.1, 0]]), "heel": np.array([[-0.05, 0.05, 0]]),
    ...       "toe": np.array([[0.15, 0.05, 0]])}
    >>> {k: abs(float(v[0])) for k, v in segment_angles(lm).items()}
    {'thigh': 0.0, 'shank': 0.0, 'foot': 0.0}
    """
    s = lm[side] if side in lm else lm
    if trunk is None:
        trunk = lm.get("trunk") if isinstance(lm, dict) else None
    out = {
        "thigh": angle_from_vertical(s["knee"], s["hip"]),
        "shank": angle_from_vertical(s["ankle"], s["knee"]),
        "foot": angle_from_horizontal(s["heel"], s["toe"]),
    }
    if trunk is not None:
        out["trunk"] = angle_from_vertical(s["hip"], trunk)
    return out


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def joint_angles(seg, *, reference=None, ankle_offset=0.0):
    """Clinical joint angles (rad) from segment angles.

    Parameters
    ----------
    seg : dict
        Output of :func:`segment_angles`.
    reference : ndarray, optional
        Angle (from vertical) that hip flexion is measured from; default ``seg['trunk']`` when
        present, else 0 (the vertical: then hip flexion is the thigh angle).
    ankle_offset : float
        Subtracted from dorsiflexion (e.g. its value in a standing trial).

    Returns
    -------
    dict
        ``hip_flexion``, ``knee_flexion``, ``ankle_dorsiflexion`` (all positive in the named
        direction), wrapped to (−π, π].

    Examples
    --------
    >>> import numpy as np
    >>> seg = {"thigh": np.array([0.3]), "shank": np.array([-0.5]), "foot": np.array([0.0])}
    >>> {k: round(float(v[0]), 3) for k, v in joint_angles(seg).items()}
    {'hip_flexion': 0.3, 'knee_flexion': 0.8, 'ankle_dorsiflexion': 0.5}
    """
    if reference is None:
        reference = seg.get("trunk", 0.0)
    return {
        "hip_flexion": _wrap(seg["thigh"] - reference),
        "knee_flexion": _wrap(seg["thigh"] - seg["shank"]),
        "ankle_dorsiflexion": _wrap(seg["foot"] - seg["shank"] - ankle_offset),
    }


def pinocchio_q(joints):
    """Relative joint angles about +Z of the planar Pinocchio models from clinical angles.

    Examples
    --------
    >>> import numpy as np
    >>> pinocchio_q({"hip_flexion": np.array([0.2]), "knee_flexion": np.array([0.5]),
    ...              "ankle_dorsiflexion": np.array([0.1])})["q_knee"]
    array([-0.5])
    """
    return {f"q_{j}": sign * joints[f"{j}_{word}"] for j, (word, sign) in ANGLE_SIGNS.items()}


def clinical_from_pinocchio(q):
    """Inverse of :func:`pinocchio_q`.

    Examples
    --------
    >>> clinical_from_pinocchio({"q_hip": 0.2, "q_knee": -0.5, "q_ankle": 0.1})["knee_flexion"]
    0.5
    """
    return {f"{j}_{word}": sign * q[f"q_{j}"] for j, (word, sign) in ANGLE_SIGNS.items()}


def segment_lengths(lm, *, side="Right"):
    """Sagittal lengths (m) per frame of thigh (hip–knee), shank (knee–ankle), foot (heel–toe).

    The planar projection, not a segment's length (see :func:`gaitdyn.moments.planar.landmark_geometry`).

    Examples
    --------
    >>> import numpy as np
    >>> lm = {"hip": np.array([[0, 0.9, 0]]), "knee": np.array([[0, 0.5, 0]]),
    ...       "ankle": np.array([[0, 0.1, 0]]), "heel": np.array([[-0.05, 0.05, 0]]),
    ...       "toe": np.array([[0.15, 0.05, 0]])}
    >>> {k: round(float(v[0]), 2) for k, v in segment_lengths(lm).items()}
    {'thigh': 0.4, 'shank': 0.4, 'foot': 0.2}
    """
    s = lm[side] if side in lm else lm

    def d(a, b):
        return np.linalg.norm(_xy(a) - _xy(b), axis=1)

    return {"thigh": d(s["hip"], s["knee"]), "shank": d(s["knee"], s["ankle"]),
            "foot": d(s["heel"], s["toe"])}
