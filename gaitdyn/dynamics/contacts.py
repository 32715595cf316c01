"""External contact loads (ground reactions) and the generalized forces they produce.

A :class:`ContactLoad` is a force plate's (or a foot's) load per frame in world coordinates: the
ground reaction force acting *on* the body, the centre of pressure where it acts, and the free
moment. It is applied to the segment that carries the named frame or link; the frame itself only
picks the segment (the CoP gives the point of application). Its spatial force about the world
origin is ``w = [F, p x F + M]``, and the generalized force it exerts is ``J(q)^T w``, with ``J``
the segment's joint Jacobian in Pinocchio's WORLD convention (spatial velocity about the world
origin): exact, and what ``pin.rnea(..., fext)`` would add with the same force in the joint frame.

Frames where the force is NaN or exactly zero are *unloaded*: their CoP and moment are ignored
(a plate's CoP is meaningless without load).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gaitdyn.dynamics.frames import frames_list
from gaitdyn.errors import InputShapeError, ModelError


@dataclass(frozen=True)
class ContactLoad:
    """An external load per frame, world coordinates, acting on the segment carrying ``frame``.

    Attributes
    ----------
    frame : str
        A frame or link name of the model (e.g. ``"foot_r"``, ``"sole_r"``, ``"toe_r"``).
    force : array_like, shape (N, 3) or (N, 2)
        Force on the body (the ground reaction), N, world axes (x forward, y up, z right).
        NaN or all-zero rows: unloaded.
    cop : array_like, shape (N, 3) or (N, 2)
        Point of application (centre of pressure), m, world; z taken as 0 when 2 columns.
    moment : array_like, shape (N, 3), optional
        Free moment at the CoP, N m, world axes (a plate's free moment about the vertical is
        ``(0, Ty, 0)``; it does not act in the sagittal plane). None: zero.

    Examples
    --------
    >>> load = ContactLoad("foot_r", force=[[0.0, 700.0]], cop=[[0.1, 0.0]])
    >>> load.frame
    'foot_r'
    """

    frame: str
    force: np.ndarray
    cop: np.ndarray
    moment: np.ndarray | None = None


def _pad3(name, x, n):
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise InputShapeError(f"contact {name} must have shape (frames, 2 or 3), got {arr.shape}")
    if arr.shape[0] != n:
        raise InputShapeError(f"contact {name} has {arr.shape[0]} frames but q has {n}: give every array "
                              "one row per frame")
    if arr.shape[1] == 2:
        arr = np.column_stack([arr, np.zeros(n)])
    return arr


def resolve_contact(model: pin.Model, load: ContactLoad, n: int) -> tuple[int, np.ndarray]:
    """The joint id that carries ``load`` and its world wrench about the origin, shape (N, 6).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> jid, w = resolve_contact(model, ContactLoad("toe_r", [[0.0, 700.0]], [[0.1, 0.0]]), 1)
    >>> model.names[jid], w.round(6).tolist()
    ('ankle_r', [[0.0, 700.0, 0.0, 0.0, 0.0, 70.0]])
    """
    if not isinstance(load, ContactLoad):
        raise InputShapeError(f"contacts must be ContactLoad objects, got {type(load).__name__}")
    if not model.existFrame(load.frame):
        bodies = sorted({f.name for f in model.frames if f.type == pin.FrameType.BODY})
        raise ModelError(f"contact frame {load.frame!r} does not exist in model {model.name!r}; "
                         f"frames and links: {', '.join(bodies)}")
    jid = model.frames[model.getFrameId(load.frame)].parentJoint
    if jid == 0:
        raise ModelError(f"contact frame {load.frame!r} is fixed to the world: a load on it moves nothing")
    force = _pad3("force", load.force, n)
    cop = _pad3("cop", load.cop, n)
    moment = np.zeros((n, 3)) if load.moment is None else _pad3("moment", load.moment, n)
    unloaded = np.isnan(force).any(axis=1) | (force == 0.0).all(axis=1)
    loaded = ~unloaded
    bad = loaded & ~(np.isfinite(force).all(axis=1) & np.isfinite(cop).all(axis=1)
                     & np.isfinite(moment).all(axis=1))
    if bad.any():
        raise InputShapeError(f"contact on {load.frame!r}: non-finite CoP, force or moment in loaded frames "
                              f"{frames_list(bad)} (0-based)")
    w = np.zeros((n, 6))
    f, p, m = force[loaded], cop[loaded], moment[loaded]
    w[loaded, :3] = f
    w[loaded, 3:] = np.cross(p, f) + m
    return jid, w


def support_columns(model: pin.Model, jid: int) -> np.ndarray:
    """Indices of v of the joints that move joint ``jid`` (its support), universe excluded."""
    cols = []
    for j in model.supports[jid]:
        if j == 0:
            continue
        start = model.joints[j].idx_v
        cols.extend(range(start, start + model.joints[j].nv))
    return np.array(cols, dtype=int)


def contact_generalized_forces(model: pin.Model, q, contacts) -> np.ndarray:
    """Generalized forces ``sum J_c(q)^T w_c`` of external contact loads, per frame.

    Parameters
    ----------
    model : pinocchio.Model
        Any Pinocchio model.
    q : array_like, shape (N, nq)
    contacts : sequence of ContactLoad

    Returns
    -------
    numpy.ndarray, shape (N, nv)
        N or N m per coordinate: what the loads add to the joint torques (``M a + h = tau + Q``).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> q = np.array([[0.0, 1.0, 1.0, 0.0, 0.0, 0.0]])   # standing leg, hip at 1 m
    >>> c = ContactLoad("foot_r", [[0.0, 100.0]], [[0.1, 0.0]])
    >>> contact_generalized_forces(model, q, [c]).round(6).tolist()  # 100 N up, 0.1 m in front
    [[0.0, 100.0, 10.0, 10.0, 10.0]]
    """
    q = np.ascontiguousarray(q, dtype=float)
    n = q.shape[0]
    out = np.zeros((n, model.nv))
    resolved = [resolve_contact(model, c, n) for c in contacts]
    if not resolved:
        return out
    data = model.createData()
    cjj = pin.computeJointJacobians
    jac = np.empty((n, 6, model.nv))
    for i in range(n):
        jac[i] = cjj(model, data, q[i])
    for jid, w in resolved:
        cols = support_columns(model, jid)
        out[:, cols] += np.einsum("nrk,nr->nk", jac[:, :, cols], w)
    return out
