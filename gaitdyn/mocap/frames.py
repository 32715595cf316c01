"""Laboratory axes → ISB axes (X forward, Y up, Z to the subject's right).

The rotation ``R`` maps lab components to ISB components, ``v_isb = R @ v_lab``; its rows are the
ISB axes written in lab coordinates. It is always a proper rotation (right-handed, det +1).
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np

from gaitdyn.errors import InputShapeError, MissingMarkerError
from gaitdyn.mocap import markersets

__all__ = ["parse_mapping", "lab_to_isb", "apply_rotation"]
_AXES = {"x": 0, "y": 1, "z": 2}
_ISB = {"X": 0, "Y": 1, "Z": 2}


def _unit(i, sign=1.0):
    e = np.zeros(3)
    e[i] = sign
    return e


def _complete(rows: dict[int, np.ndarray]) -> np.ndarray:
    """Fill the missing ISB axis so the result is right-handed."""
    if len(rows) == 2:
        missing = ({0, 1, 2} - set(rows)).pop()
        a, b = (missing + 1) % 3, (missing + 2) % 3
        rows[missing] = np.cross(rows[a], rows[b])
    rot = np.array([rows[0], rows[1], rows[2]], float)
    return rot


def _check_rotation(rot):
    rot = np.asarray(rot, float)
    if rot.shape != (3, 3) or not np.allclose(rot @ rot.T, np.eye(3), atol=1e-6):
        raise InputShapeError(f"lab→ISB mapping must be a 3×3 orthonormal matrix, got {rot!r}")
    if np.linalg.det(rot) < 0:
        raise InputShapeError("lab→ISB mapping is a reflection (det −1); flip one axis")
    return rot


def parse_mapping(mapping) -> np.ndarray:
    """Rotation from a mapping such as ``"x->X, z->Y"`` or ``"-y->X, z->Y, x->Z"``, or a 3×3 matrix.

    Each item ``[±]lab->ISB`` says which lab axis (with sign) becomes an ISB axis; two items are
    enough, the third axis is completed right-handed.

    Examples
    --------
    >>> parse_mapping("x->X, z->Y")
    array([[ 1.,  0.,  0.],
           [ 0.,  0.,  1.],
           [ 0., -1.,  0.]])
    """
    if not isinstance(mapping, str):
        return _check_rotation(mapping)
    rows = {}
    for item in filter(None, (s.strip() for s in mapping.split(","))):
        m = re.fullmatch(r"([+-]?)\s*([xyzXYZ])\s*->\s*([XYZ])", item)
        if not m:
            raise InputShapeError(f"cannot parse lab→ISB mapping item {item!r}; write e.g. 'x->X'")
        sign = -1.0 if m.group(1) == "-" else 1.0
        rows[_ISB[m.group(3)]] = _unit(_AXES[m.group(2).lower()], sign)
    if len(rows) < 2:
        raise InputShapeError(f"mapping {mapping!r} must name at least two ISB axes")
    return _check_rotation(_complete(rows))


def _axis_name(v):
    i = int(np.argmax(np.abs(v)))
    return ("+" if v[i] > 0 else "-") + "xyz"[i]


def _snap(v):
    i = int(np.argmax(np.abs(v)))
    return _unit(i, np.sign(v[i]))


def _vertical(trial):
    plates = getattr(trial, "forceplates", []) or []
    total, n = np.zeros(3), 0
    for p in plates:
        f = p.force[p.loaded]
        if len(f):
            total += f.mean(axis=0)
            n += 1
    if n:
        up = _snap(total)
        return up, (f"vertical: lab {_axis_name(up)}, the direction of the mean loaded ground "
                    f"reaction of {n} force plate(s) ({np.linalg.norm(total) / n:.0f} N per plate)")
    return None, ""


def _progression(markers, names, up):
    names = [m for m in names if m in markers]
    if not names:
        names = list(markers)
    if not names:
        raise InputShapeError("no markers to find the walking direction from; give a mapping")
    stack = np.stack([np.asarray(markers[m], float) for m in names])
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            mean = np.nanmean(stack, axis=0)
    ok = np.isfinite(mean).all(axis=1)
    if ok.sum() < 2:
        raise InputShapeError(f"markers {names} are never seen; cannot find the walking direction")
    idx = np.flatnonzero(ok)
    slope = np.polyfit(idx, mean[idx], 1)[0]  # per frame, lab axes
    horiz = slope - np.dot(slope, up) * up
    return horiz, names, np.linalg.norm(horiz) * (idx[-1] - idx[0])


def lab_to_isb(trial=None, mapping=None, *, markers=None, snap=True):
    """Find the rotation from a trial's lab axes to ISB axes, and say how it was chosen.

    Parameters
    ----------
    trial : Trial, optional
        Source of force plates (vertical) and markers (walking direction).
    mapping : str or array_like, optional
        Explicit mapping (see :func:`parse_mapping`); when given, nothing is detected.
    markers : list of str, optional
        Markers whose mean progression defines forward (default the pelvis markers of the
        trial's marker set, :func:`~gaitdyn.mocap.markersets.detect_markerset`, else all markers).
    snap : bool, optional
        Snap the walking direction to the nearest lab axis (default True); otherwise use the
        exact horizontal progression direction.

    Returns
    -------
    rotation : ndarray, shape (3, 3)
        ``v_isb = rotation @ v_lab``.
    report : str
        What was chosen and why.

    Notes
    -----
    Vertical (ISB +Y) is the direction of the mean loaded ground reaction on the force plates
    (it points up, against gravity); without plates, the direction from the feet markers to the
    pelvis markers. Forward (ISB +X) is the horizontal part of the pelvis markers' mean velocity
    over the trial. ISB +Z = X × Y, the subject's right.

    Examples
    --------
    >>> import numpy as np
    >>> from gaitdyn.mocap.trial import Trial
    >>> t = np.arange(10) / 100
    >>> tr = Trial({"SACR": np.column_stack([0 * t, -t, 0 * t + 1.0]),
    ...             "RHEE": np.column_stack([0 * t, -t, 0 * t])}, 100.0, t)
    >>> R, report = lab_to_isb(tr)
    >>> R @ [0, -1, 0], R @ [0, 0, 1]
    (array([1., 0., 0.]), array([0., 1., 0.]))
    """
    if mapping is not None:
        rot = parse_mapping(mapping)
        return rot, f"explicit mapping {mapping if isinstance(mapping, str) else 'matrix'}"
    if trial is None:
        raise InputShapeError("lab_to_isb needs a trial or an explicit mapping")
    up, why_up = _vertical(trial)
    mk = trial.markers
    try:
        ms = markersets.detect_markerset(mk)
        pelvis = markersets.pelvis_labels(ms, mk)
        feet = list(markersets.foot_labels(ms, mk).values())
    except MissingMarkerError:
        pelvis, feet = [], []
    if up is None:
        if not feet or not pelvis:
            raise InputShapeError(
                "no loaded force plate and no pelvis or foot markers: the lab's vertical cannot be found; "
                "check the file's plates and marker labels"
            )
        with np.errstate(all="ignore"):
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                d = np.nanmean(np.concatenate([mk[m] for m in pelvis]), axis=0) - np.nanmean(
                    np.concatenate([mk[m] for m in feet]), axis=0)
        up = _snap(d)
        why_up = f"vertical: lab {_axis_name(up)}, from the feet markers up to the pelvis markers"
    horiz, names, dist = _progression(mk, markers or pelvis, up)
    fwd = _snap(horiz) if snap else horiz / np.linalg.norm(horiz)
    rot = np.array([fwd, up, np.cross(fwd, up)])
    rot[np.abs(rot) < 1e-15] = 0.0
    rot = _check_rotation(rot)
    report = (
        f"{why_up}; forward: lab {_axis_name(fwd)}"
        f"{'' if snap else ' (exact direction)'}, markers {', '.join(names[:6])} progressed "
        f"{dist * 1000:.0f} mm; right (ISB Z): lab {_axis_name(rot[2])}"
    )
    return rot, report


def apply_rotation(trial, rotation):
    """Rotate a trial's markers and force plates; returns a new Trial with ``lab_to_isb`` set.

    Applying a rotation to a trial already rotated composes them (``lab_to_isb`` becomes
    ``rotation @ old``). Model outputs (angles, moments stored as points) are left untouched.

    Examples
    --------
    >>> isb = apply_rotation(trial, parse_mapping("y->X, z->Y"))  # doctest: +SKIP
    """
    rot = _check_rotation(rotation)
    prev = trial.lab_to_isb if trial.lab_to_isb is not None else np.eye(3)
    return dataclasses.replace(
        trial,
        markers={k: np.asarray(v) @ rot.T for k, v in trial.markers.items()},
        forceplates=[p.rotated(rot) for p in trial.forceplates],
        lab_to_isb=rot @ prev,
    )
