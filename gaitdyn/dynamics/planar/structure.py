"""Structure of a planar (sagittal) Pinocchio model, shared by the planar dynamics modules.

A *planar model* is what every gaitdyn builder makes: a tree whose joints are Pinocchio
``JointModelPlanar`` (only as the root, child of the universe) or ``JointModelRZ`` (revolute about
+Z), with joint placements that rotate, if at all, about Z. Each joint carries one segment (link).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gaitdyn.errors import ModelError

PLANAR = "JointModelPlanar"
REVOLUTE_Z = "JointModelRZ"


@dataclass(frozen=True)
class PlanarStructure:
    """Precomputed indices of a planar model (joint order = Pinocchio's joint ids 1..njoints-1)."""

    joint_names: tuple[str, ...]
    segment_names: tuple[str, ...]
    kinds: tuple[str, ...]
    parents: np.ndarray  # (nb,) index into the segment list, -1 for a child of the universe
    support: np.ndarray  # (nb, nb) float: support[k, j] = 1 if joint j moves segment k
    placement_angle: np.ndarray  # (nb,) rad, the z-rotation of each joint placement
    placement_xy: np.ndarray  # (nb, 2) m
    idx_q: np.ndarray
    idx_v: np.ndarray
    rot_v: np.ndarray  # (nb,) index in v of the rotation of each joint
    masses: np.ndarray  # (nb,) kg
    izz: np.ndarray  # (nb,) kg m^2 about the CoM
    has_root: bool


def _body_name(model: pin.Model, jid: int) -> str:
    joint_frame = None
    for fid, frame in enumerate(model.frames):
        if frame.type == pin.FrameType.JOINT and frame.parentJoint == jid:
            joint_frame = fid
            break
    for frame in model.frames:
        if frame.type == pin.FrameType.BODY and frame.parentFrame == joint_frame:
            return frame.name
    return model.names[jid]


_STRUCTURES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def planar_structure(model: pin.Model) -> PlanarStructure:
    """Analyse ``model``; raise :class:`ModelError` unless it is planar (see the module docstring).

    The result is cached per model object (a Pinocchio ``Model`` is constant once built, as
    Pinocchio's own algorithms assume): callers may ask for it at every step of a simulation.
    """
    try:
        return _STRUCTURES[model]
    except (KeyError, TypeError):
        pass
    structure = _analyse(model)
    try:
        _STRUCTURES[model] = structure
    except TypeError:  # not weak-referenceable: no cache
        pass
    return structure


def _analyse(model: pin.Model) -> PlanarStructure:
    nb = model.njoints - 1
    if nb < 1:
        raise ModelError("the model has no joints")
    kinds, parents, angles, xy = [], [], [], []
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        if kind not in (PLANAR, REVOLUTE_Z) or (kind == PLANAR and model.parents[j] != 0):
            raise ModelError(
                f"joint {model.names[j]!r} is {kind}: gaitdyn's planar dynamics needs a planar root "
                "joint and revolute joints about +Z (the models of gaitdyn.models)")
        placement = model.jointPlacements[j]
        R = placement.rotation
        if abs(R[2, 2] - 1.0) > 1e-12:
            raise ModelError(f"joint {model.names[j]!r} is placed with a rotation out of the XY plane")
        kinds.append(kind)
        parents.append(model.parents[j] - 1)
        angles.append(math.atan2(R[1, 0], R[0, 0]))
        xy.append(placement.translation[:2].copy())
    support = np.zeros((nb, nb))
    for k in range(nb):
        j = k
        while j >= 0:
            support[k, j] = 1.0
            j = parents[j]
    idx_v = np.array([model.joints[j].idx_v for j in range(1, model.njoints)])
    rot_v = idx_v + np.array([2 if k == PLANAR else 0 for k in kinds])
    return PlanarStructure(
        joint_names=tuple(model.names[j] for j in range(1, model.njoints)),
        segment_names=tuple(_body_name(model, j) for j in range(1, model.njoints)),
        kinds=tuple(kinds),
        parents=np.array(parents),
        support=support,
        placement_angle=np.array(angles),
        placement_xy=np.array(xy),
        idx_q=np.array([model.joints[j].idx_q for j in range(1, model.njoints)]),
        idx_v=idx_v,
        rot_v=rot_v,
        masses=np.array([model.inertias[j].mass for j in range(1, model.njoints)]),
        izz=np.array([model.inertias[j].inertia[2, 2] for j in range(1, model.njoints)]),
        has_root=kinds[0] == PLANAR,
    )
