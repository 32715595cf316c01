"""Batched inverse dynamics of the planar models: joint moments, reactions, segment accelerations.

Sign conventions (all world axes ISB: x forward, y up, z right; moments about +Z, CCW positive
seen from the right)
    ``moments[:, j]`` is Pinocchio's ``tau`` of revolute joint ``j``: the net internal moment that
    the proximal (parent) segment exerts on the distal (child) one, about the joint centre, CCW
    positive. This is the ISB benchmark's convention. Clinically (see :func:`clinical_moments`):
    knee extension moment ``= +tau_knee``, hip extension moment ``= -tau_hip``, ankle
    plantarflexion moment ``= -tau_ankle``.

    ``reaction_forces[:, j]`` is the force (N) the proximal segment exerts on the distal one across
    joint ``j`` (for the root: what the world, i.e. the missing rest of the body, must exert on the
    root segment), world axes. ``residual`` is the root's ``(Fx, Fy, Mz)``: force (N, world axes)
    and moment (N m, about the root joint's origin) that the data fail to explain. For ``leg3``
    (root at the hip) it is the hip joint reaction: ``residual[:, 2]`` is the hip moment of the
    pelvis on the thigh.

How it is computed
    Pinocchio does every recursion. The model is copied once into a *reaction model*: the same
    bodies and placements with every revolute joint replaced by a planar joint held at zero
    translation. Its ``pin.rnea`` gives, per joint, ``S^T f`` with ``f`` the spatial force
    transmitted across the joint (``data.f``): the local-frame force ``(fx, fy)`` and the moment
    ``mz``, in one call. Contact loads enter by linearity, ``tau = rnea(q, v, a) - J(q)^T w`` with
    ``w`` each load's world wrench about the origin; for a planar chain ``J^T w`` at a joint is the
    load's force in the joint's axes and its moment about the joint origin, computed for all frames
    at once from the joint positions along the chain (the same number as ``pin.rnea`` with
    ``fext`` in the joint frames, and as ``J^T w`` with ``pin.computeJointJacobians``: the tests
    check both to 1e-9). The per-frame loop makes one Pinocchio call into a preallocated array;
    everything else is vectorised numpy over frames.

    Segment CoM accelerations follow from Newton's law on each segment with the forces the motion
    alone needs (``m a_com = F_in - sum F_out + m g``, the recursion without the loads): an identity
    of the recursion, checked in the tests against ``pin.getFrameClassicalAcceleration``. Angular
    accelerations are the sums of the joint accelerations along the chain (planar).

Filtering the loads' contribution
    ``load_filter`` (a function of arrays with time on the first axis, e.g. a low-pass filter) is
    applied to the loads' part ``J(q)^T w`` of every joint's generalised force, frame by frame
    computed from unfiltered loads, before it is subtracted: ``tau = rnea(q, v, a) - filter(J^T w)``.
    Since ``tau`` is linear in the loads, filtering that part filters the loads' effect on each
    joint, lever arms included. Filtering the wrench instead and applying it at the joints'
    positions multiplies two filtered factors, ``p_joint(t)`` and ``F(t)``, which differs from the
    filtered product where the force changes fast while the joint moves (a heel strike under a hip
    moving at walking speed; :mod:`gaitdyn.moments.pipeline`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gaitdyn.conventions import MOMENT_SIGNS, parse_joint
from gaitdyn.dynamics.contacts import ContactLoad, resolve_contact
from gaitdyn.dynamics.frames import as_frames
from gaitdyn.dynamics.planar.structure import PLANAR, planar_structure
from gaitdyn.errors import InputShapeError

RESIDUAL_NAMES = ("Fx_N", "Fy_N", "Mz_Nm")


@dataclass(frozen=True)
class InverseDynamicsResult:
    """What :func:`inverse_dynamics` returns (time on the first axis; see the module docstring).

    Attributes
    ----------
    joint_names : tuple of str
        The actuated (revolute) joints, columns of ``moments``.
    moments : numpy.ndarray, shape (N, n_joints)
        Net joint moments, N m: proximal on distal, about +Z (Pinocchio's tau).
    residual : numpy.ndarray, shape (N, 3)
        Root's ``Fx`` (N), ``Fy`` (N), world axes, and ``Mz`` (N m) about the root joint's origin
        (:data:`RESIDUAL_NAMES`); zeros for a fixed-base model.
    reaction_joint_names : tuple of str
        All joints (root first), the second axis of ``reaction_forces``.
    reaction_forces : numpy.ndarray, shape (N, n_all_joints, 3)
        Inter-segment force of the proximal segment on the distal one, N, world x, y, z.
    segment_names : tuple of str
        Links, the second axis of the segment arrays.
    com_accelerations : numpy.ndarray, shape (N, n_segments, 3)
        Each segment's CoM linear acceleration, m/s^2, world axes.
    angular_accelerations : numpy.ndarray, shape (N, n_segments)
        Each segment's absolute angular acceleration about +Z, rad/s^2.
    inertial_torques : numpy.ndarray, shape (N, n_segments)
        ``Izz * alpha`` of each segment about its CoM, N m (the seed's ``I alpha`` terms).
    """

    joint_names: tuple[str, ...]
    moments: np.ndarray
    residual: np.ndarray
    reaction_joint_names: tuple[str, ...]
    reaction_forces: np.ndarray
    segment_names: tuple[str, ...]
    com_accelerations: np.ndarray
    angular_accelerations: np.ndarray
    inertial_torques: np.ndarray

    def moment(self, joint: str) -> np.ndarray:
        """The moment series (N m) of one joint by name.

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> from gaitdyn.models import leg3, load
        >>> model = load(leg3(segment_parameters(1.8, 75.0)), gravity=(0, -10.0, 0)).model
        >>> r = inverse_dynamics(model, [[0, 1, 1, 0, 0, 0]], np.zeros((1, 5)), np.zeros((1, 5)))
        >>> round(float(r.moment("knee_r")[0]), 4)  # the foot's CoM lies in front of the ankle
        0.5525
        """
        if joint not in self.joint_names:
            raise InputShapeError(f"no joint {joint!r}; joints: {', '.join(self.joint_names)}")
        return self.moments[:, self.joint_names.index(joint)]


def _reaction_model(model: pin.Model, st) -> pin.Model:
    """The same bodies with every joint planar (revolute ones will be held at zero translation)."""
    mx = pin.Model()
    mx.name = f"{model.name}_reactions"
    mx.gravity = pin.Motion(model.gravity)
    for j in range(1, model.njoints):
        jid = mx.addJoint(model.parents[j], pin.JointModelPlanar(), model.jointPlacements[j], model.names[j])
        mx.appendBodyToJoint(jid, model.inertias[j], pin.SE3.Identity())
    arm = np.zeros(mx.nv)
    arm[3 * np.arange(len(st.kinds)) + 2] = model.armature[st.rot_v]
    arm[:3] = model.armature[st.idx_v[0]: st.idx_v[0] + 3] if st.has_root else arm[:3]
    mx.armature = arm
    return mx


class InverseDynamics:
    """Reusable inverse-dynamics engine for one planar model (holds the reaction model and workspace).

    Parameters
    ----------
    model : pinocchio.Model
        A planar gaitdyn model (planar root, revolute joints about +Z), with its gravity set.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import body7, load
    >>> engine = InverseDynamics(load(body7(segment_parameters(1.8, 72.6))).model)
    >>> engine.joint_names
    ('hip_l', 'knee_l', 'ankle_l', 'hip_r', 'knee_r', 'ankle_r')
    """

    def __init__(self, model: pin.Model):
        self.model = model
        self.structure = st = planar_structure(model)
        self._mx = _reaction_model(model, st)
        self._dx = self._mx.createData()
        nb = len(st.kinds)
        self.joint_names = tuple(n for n, k in zip(st.joint_names, st.kinds, strict=True) if k != PLANAR)
        self._rev = np.array([k for k in range(nb) if st.kinds[k] != PLANAR], dtype=int)
        self._children = [np.flatnonzero(st.parents == k) for k in range(nb)]

    def _expand(self, q, v, a):
        st, n, nb = self.structure, q.shape[0], len(self.structure.kinds)
        qx = np.zeros((n, 4 * nb))
        vx = np.zeros((n, 3 * nb))
        ax = np.zeros((n, 3 * nb))
        for k, kind in enumerate(st.kinds):
            iq, iv = st.idx_q[k], st.idx_v[k]
            if kind == PLANAR:
                qx[:, 4 * k: 4 * k + 4] = q[:, iq: iq + 4]
                vx[:, 3 * k: 3 * k + 3] = v[:, iv: iv + 3]
                ax[:, 3 * k: 3 * k + 3] = a[:, iv: iv + 3]
            else:
                qx[:, 4 * k + 2] = np.cos(q[:, iq])
                qx[:, 4 * k + 3] = np.sin(q[:, iq])
                vx[:, 3 * k + 2] = v[:, iv]
                ax[:, 3 * k + 2] = a[:, iv]
        return qx, vx, ax

    def _joint_positions(self, q, c, s):
        """World x, y of every joint origin (N, nb, 2) from the placements along the planar chain."""
        st = self.structure
        pos = np.empty((q.shape[0], len(st.kinds), 2))
        for k, kind in enumerate(st.kinds):
            t = st.placement_xy[k]
            par = st.parents[k]
            if par < 0:
                base, cp, sp = np.zeros(2), np.ones(1), np.zeros(1)
            else:
                base, cp, sp = pos[:, par], c[:, par], s[:, par]
            if kind == PLANAR:
                ca, sa = np.cos(st.placement_angle[k]), np.sin(st.placement_angle[k])
                x, y = q[:, st.idx_q[k]], q[:, st.idx_q[k] + 1]
                t = np.column_stack([t[0] + ca * x - sa * y, t[1] + sa * x + ca * y])
            else:
                t = np.broadcast_to(t, (q.shape[0], 2))
            pos[:, k, 0] = base[..., 0] + cp * t[:, 0] - sp * t[:, 1]
            pos[:, k, 1] = base[..., 1] + sp * t[:, 0] + cp * t[:, 1]
        return pos

    def __call__(self, q, v, a, contacts=(), *, load_filter=None) -> InverseDynamicsResult:
        """Run inverse dynamics over all frames; see :func:`inverse_dynamics`."""
        model, st = self.model, self.structure
        q = as_frames("q", q, model.nq)
        n = q.shape[0]
        v = as_frames("v", v, model.nv, n)
        a = as_frames("a", a, model.nv, n)
        if st.has_root:
            i = st.idx_q[0]
            norm = np.hypot(q[:, i + 2], q[:, i + 3])
            bad = np.abs(norm - 1.0) > 1e-6
            if bad.any():
                from gaitdyn.dynamics.frames import frames_list

                raise InputShapeError(f"q: the root's (cos, sin) is not a unit vector at frames {frames_list(bad)} "
                                      "(0-based): build q with gaitdyn.dynamics.segments_to_q")
        resolved = [resolve_contact(model, c, n) for c in contacts]
        nb = len(st.kinds)
        qx, vx, ax = self._expand(q, v, a)
        mx, dx = self._mx, self._dx
        gen = np.empty((n, mx.nv))
        rnea = pin.rnea
        for i in range(n):
            gen[i] = rnea(mx, dx, qx[i], vx[i], ax[i])
        # absolute segment angles (planar): sums of the joint angles along the chain
        rel = np.empty((n, nb))
        for k, kind in enumerate(st.kinds):
            rel[:, k] = np.arctan2(qx[:, 4 * k + 3], qx[:, 4 * k + 2]) if kind == PLANAR else q[:, st.idx_q[k]]
        theta = (rel + st.placement_angle) @ st.support.T
        c, s = np.cos(theta), np.sin(theta)
        # Newton on each segment with the forces the motion alone needs: m a = F_in - sum F_children + m g
        motion = self._world_forces(gen, c, s)
        net = motion.copy()
        for k in range(nb):
            for ch in self._children[k]:
                net[:, k] -= motion[:, ch]
        with np.errstate(divide="ignore", invalid="ignore"):
            acc = net / st.masses[None, :, None] + model.gravity.linear[None, None, :]
        if resolved:
            # J^T w of each load, joint by joint along its support: the world wrench about the origin
            # moved to the joint origin p_k and turned into the joint's local axes
            pos = self._joint_positions(q, c, s)
            loads = np.zeros_like(gen)
            for jid, w in resolved:
                for k in np.flatnonzero(st.support[jid - 1]):
                    loads[:, 3 * k] += c[:, k] * w[:, 0] + s[:, k] * w[:, 1]
                    loads[:, 3 * k + 1] += -s[:, k] * w[:, 0] + c[:, k] * w[:, 1]
                    loads[:, 3 * k + 2] += w[:, 5] - (pos[:, k, 0] * w[:, 1] - pos[:, k, 1] * w[:, 0])
            gen -= loads if load_filter is None else np.asarray(load_filter(loads), float).reshape(loads.shape)
        forces = self._world_forces(gen, c, s) if resolved else motion
        residual = np.zeros((n, 3))
        if st.has_root:
            residual[:, :2] = forces[:, 0, :2]
            residual[:, 2] = gen[:, 2]
        alpha = a[:, st.rot_v] @ st.support.T
        return InverseDynamicsResult(
            joint_names=self.joint_names,
            moments=gen[:, 2::3][:, self._rev],
            residual=residual,
            reaction_joint_names=st.joint_names,
            reaction_forces=forces,
            segment_names=st.segment_names,
            com_accelerations=acc,
            angular_accelerations=alpha,
            inertial_torques=alpha * st.izz,
        )

    @staticmethod
    def _world_forces(gen, c, s):
        """The joints' transmitted forces in world axes, (N, nb, 3), from the reaction model's
        generalised forces (local ``fx, fy`` per joint) and the absolute segment angles."""
        fxl, fyl = gen[:, 0::3], gen[:, 1::3]
        out = np.zeros((*fxl.shape, 3))
        out[..., 0] = c * fxl - s * fyl
        out[..., 1] = s * fxl + c * fyl
        return out


def inverse_dynamics(model: pin.Model, q, v, a, contacts: list[ContactLoad] | tuple = (), *,
                     load_filter=None) -> InverseDynamicsResult:
    """Inverse dynamics of a trial: joint moments, residual, reactions and segment accelerations.

    Parameters
    ----------
    model : pinocchio.Model
        A planar gaitdyn model (``leg3``, ``body5``, ``body7``) with its gravity set
        (:func:`gaitdyn.models.load`).
    q : array_like, shape (N, nq)
        Configurations (root ``[x, y, cos, sin]`` then joint angles, rad; see
        :func:`gaitdyn.dynamics.segments_to_q`).
    v, a : array_like, shape (N, nv)
        Velocities and accelerations (root translational part in its local frame; see
        :mod:`gaitdyn.dynamics.planar.coordinates`).
    contacts : sequence of ContactLoad
        External loads (ground reactions) in world coordinates, any number (one per foot or plate);
        NaN or zero rows when unloaded.
    load_filter : callable, optional
        Applied to the loads' contribution ``J(q)^T w`` (an array of shape (N, ...), time first)
        before it is subtracted (see the module docstring); e.g. ``lambda x: butter(x, rate)``.
        The frames must then be evenly spaced in time. None: the loads as they are.

    Returns
    -------
    InverseDynamicsResult
        Sign conventions in the module docstring: moments proximal-on-distal, CCW positive.

    Raises
    ------
    InputShapeError
        Arrays of the wrong shape or length; NaN in q, v, a (the message lists the frames).
    ModelError
        A contact frame the model lacks, or a model that is not planar.

    Examples
    --------
    A standing leg3 (hip 1 m up) holding a 100 N upward push under the ankle, at rest:

    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0)), gravity=(0, 0, 0)).model
    >>> q = [[0.0, 1.0, 1.0, 0.0, 0.0, 0.0]]
    >>> push = ContactLoad("foot_r", force=[[0.0, 100.0]], cop=[[0.05, 0.0]])
    >>> r = inverse_dynamics(model, q, np.zeros((1, 5)), np.zeros((1, 5)), [push])
    >>> r.joint_names, r.moments.round(6).tolist()
    (('knee_r', 'ankle_r'), [[-5.0, -5.0]])
    >>> r.residual.round(6).tolist()  # the hip must push down 100 N and hold -5 N m
    [[0.0, -100.0, -5.0]]
    """
    return InverseDynamics(model)(q, v, a, contacts, load_filter=load_filter)


def clinical_moments(result: InverseDynamicsResult, *, body_mass: float | None = None) -> dict[str, np.ndarray]:
    """Joint moments under clinical names: ``hip_r_extension_moment_Nm`` and the like.

    ``knee_s_extension_moment_Nm = +tau_knee``, ``hip_s_extension_moment_Nm = -tau_hip``,
    ``ankle_s_plantarflexion_moment_Nm = -tau_ankle`` (net internal moments). For a model whose root
    segment is a thigh (``leg3``), the hip moment is the residual's ``Mz``. With ``body_mass`` (kg),
    each column also comes normalised, ``..._Nm_per_kg``.

    Parameters
    ----------
    result : InverseDynamicsResult
    body_mass : float, optional, keyword-only
        kg.

    Returns
    -------
    dict of str to numpy.ndarray, each shape (N,)

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0)), gravity=(0, 0, 0)).model
    >>> push = ContactLoad("foot_r", force=[[0.0, 100.0]], cop=[[0.05, 0.0]])
    >>> r = inverse_dynamics(model, [[0, 1, 1, 0, 0, 0]], np.zeros((1, 5)), np.zeros((1, 5)), [push])
    >>> {k: round(float(x[0]), 6) for k, x in clinical_moments(r).items()}
    {'hip_r_extension_moment_Nm': 5.0, 'knee_r_extension_moment_Nm': -5.0, 'ankle_r_plantarflexion_moment_Nm': 5.0}
    """
    signs = MOMENT_SIGNS
    out: dict[str, np.ndarray] = {}
    root_seg = result.segment_names[0] if result.segment_names else ""
    series = []
    if root_seg.startswith("thigh") and result.reaction_joint_names[0] not in result.joint_names:
        series.append(("hip" + root_seg[len("thigh"):], result.residual[:, 2]))
    series += list(zip(result.joint_names, result.moments.T, strict=True))
    for name, tau in series:
        kind = parse_joint(name)[0]
        if kind not in signs:
            continue
        label, sign = signs[kind]
        out[f"{name}_{label}_moment_Nm"] = sign * tau
        if body_mass is not None:
            out[f"{name}_{label}_moment_Nm_per_kg"] = sign * tau / body_mass
    return out
