"""Absolute segment angles and root position <-> Pinocchio's q, v, a for the planar models.

Segment angles
    The *absolute angle* of a segment is the rotation (rad, about +Z, counter-clockwise positive
    seen from the right) of its link frame from the world frame, i.e. from the standing posture of
    :mod:`gaitdyn.models.subject`: for the thigh and the shank it is the angle of the
    proximal -> distal line from the downward vertical, for the HAT the angle of its long axis from
    the upward vertical (the seed's theta's, measured from the vertical), and for the foot the
    inclination of its heel -> toe line (ankle -> toe for a foot built with ``ankle_from_heel=0``)
    from the forward horizontal. Columns follow :func:`segment_names` (Pinocchio's joint order).

Root
    ``root_position`` is the world position (x forward, y up; m) of the root joint's origin: the hip
    joint centre for ``leg3``, the mid-hip point for ``body5``/``body7``.

Pinocchio's velocities
    The planar root's velocity ``v[0:3]`` is expressed in the root segment's *local* frame:
    ``v[0:2] = R(theta)^T dp/dt`` with ``theta`` the root segment's absolute angle, ``v[2] =
    dtheta/dt``. Its acceleration is the time derivative of that vector, ``a[0:2] = R^T d2p/dt2 +
    dtheta/dt * (v[1], -v[0])``, not ``R^T d2p/dt2``. Each revolute joint's rate is the difference
    of the absolute rates of its child and parent segments.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from gaitdyn.dynamics.frames import as_frames
from gaitdyn.dynamics.planar.structure import planar_structure
from gaitdyn.errors import InputShapeError
from gaitdyn.processing.derivatives import differentiate


def segment_names(model: pin.Model) -> tuple[str, ...]:
    """Names of the segments (links), in the column order of the segment-angle arrays.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> segment_names(load(leg3(segment_parameters(1.8, 75.0))).model)
    ('thigh_r', 'shank_r', 'foot_r')
    """
    return planar_structure(model).segment_names


def _rel(st, angles):
    """Relative joint angles (N, nb) from absolute segment angles (N, nb)."""
    parent = np.where(st.parents >= 0, st.parents, 0)
    theta_parent = np.where(st.parents >= 0, angles[:, parent], 0.0)
    return angles - theta_parent - st.placement_angle


def _root_check(st, root, n, name):
    if not st.has_root:
        return None
    if root is None:
        raise InputShapeError(f"the model has a planar root joint: give {name}")
    return as_frames(name, root, 2, n)


def segments_to_q(model: pin.Model, root_position, angles) -> np.ndarray:
    """Pinocchio configurations from the root position and absolute segment angles.

    Parameters
    ----------
    model : pinocchio.Model
        A planar gaitdyn model.
    root_position : array_like, shape (N, 2)
        World x, y of the root joint's origin, m (ignored by a model without a planar root).
    angles : array_like, shape (N, n_segments)
        Absolute segment angles, rad, columns as :func:`segment_names`.

    Returns
    -------
    numpy.ndarray, shape (N, nq)

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> segments_to_q(model, [[0.1, 0.9]], [[0.3, 0.1, 0.2]]).round(4)
    array([[ 0.1   ,  0.9   ,  0.9553,  0.2955, -0.2   ,  0.1   ]])
    """
    st = planar_structure(model)
    ang = as_frames("angles", angles, len(st.segment_names))
    n = ang.shape[0]
    root = _root_check(st, root_position, n, "root_position")
    rel = _rel(st, ang)
    q = np.empty((n, model.nq))
    for k, kind in enumerate(st.kinds):
        i = st.idx_q[k]
        if kind == "JointModelPlanar":
            c, s = np.cos(st.placement_angle[k]), np.sin(st.placement_angle[k])
            d = root - st.placement_xy[k]
            q[:, i] = c * d[:, 0] + s * d[:, 1]
            q[:, i + 1] = -s * d[:, 0] + c * d[:, 1]
            q[:, i + 2] = np.cos(rel[:, k])
            q[:, i + 3] = np.sin(rel[:, k])
        else:
            q[:, i] = rel[:, k]
    return q


def q_to_segments(model: pin.Model, q) -> tuple[np.ndarray | None, np.ndarray]:
    """Root position and absolute segment angles from Pinocchio configurations.

    The root angle is unwrapped along time (:func:`numpy.unwrap`), so angle series are continuous.

    Parameters
    ----------
    model : pinocchio.Model
    q : array_like, shape (N, nq)

    Returns
    -------
    root_position : numpy.ndarray, shape (N, 2), or None
        m; None for a model without a planar root.
    angles : numpy.ndarray, shape (N, n_segments)
        rad.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> q = segments_to_q(model, [[0.1, 0.9]], [[0.3, 0.1, 0.2]])
    >>> root, angles = q_to_segments(model, q)
    >>> root.round(6), angles.round(6)
    (array([[0.1, 0.9]]), array([[0.3, 0.1, 0.2]]))
    """
    st = planar_structure(model)
    q = as_frames("q", q, model.nq)
    n = q.shape[0]
    rel = np.empty((n, len(st.kinds)))
    root = None
    for k, kind in enumerate(st.kinds):
        i = st.idx_q[k]
        if kind == "JointModelPlanar":
            rel[:, k] = np.unwrap(np.arctan2(q[:, i + 3], q[:, i + 2]))
            c, s = np.cos(st.placement_angle[k]), np.sin(st.placement_angle[k])
            root = np.column_stack([st.placement_xy[k, 0] + c * q[:, i] - s * q[:, i + 1],
                                    st.placement_xy[k, 1] + s * q[:, i] + c * q[:, i + 1]])
        else:
            rel[:, k] = q[:, i]
    angles = (rel + st.placement_angle) @ st.support.T
    return root, angles


def _root_angle(st, angles):
    return angles[:, 0]


def segment_velocities_to_v(model: pin.Model, angles, root_velocity, angular_velocity) -> np.ndarray:
    """Pinocchio velocities from world-frame root velocity and absolute segment angular velocities.

    Parameters
    ----------
    model : pinocchio.Model
    angles : array_like, shape (N, n_segments)
        Absolute segment angles, rad (the root's orients its local frame).
    root_velocity : array_like, shape (N, 2)
        World-frame velocity of the root joint's origin, m/s.
    angular_velocity : array_like, shape (N, n_segments)
        Absolute angular velocities, rad/s, CCW positive.

    Returns
    -------
    numpy.ndarray, shape (N, nv)
        The root's translational part in its local frame (see the module docstring).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> segment_velocities_to_v(model, [[np.pi / 2, 0, 0]], [[1.0, 0.0]], [[1.0, 3.0, 2.0]]).round(6)
    array([[ 0., -1.,  1.,  2., -1.]])
    """
    st = planar_structure(model)
    ang = as_frames("angles", angles, len(st.segment_names))
    n = ang.shape[0]
    om = as_frames("angular_velocity", angular_velocity, len(st.segment_names), n)
    rv = _root_check(st, root_velocity, n, "root_velocity")
    rel = _rel(st, om) + st.placement_angle  # rates: placement angles are constant
    v = np.empty((n, model.nv))
    for k, kind in enumerate(st.kinds):
        i = st.idx_v[k]
        if kind == "JointModelPlanar":
            c, s = np.cos(ang[:, k]), np.sin(ang[:, k])
            v[:, i] = c * rv[:, 0] + s * rv[:, 1]
            v[:, i + 1] = -s * rv[:, 0] + c * rv[:, 1]
            v[:, i + 2] = rel[:, k]
        else:
            v[:, i] = rel[:, k]
    return v


def segment_accelerations_to_a(model: pin.Model, angles, root_velocity, angular_velocity,
                               root_acceleration, angular_acceleration) -> np.ndarray:
    """Pinocchio accelerations from world-frame root acceleration and absolute angular accelerations.

    Parameters
    ----------
    model : pinocchio.Model
    angles, root_velocity, angular_velocity : array_like
        As for :func:`segment_velocities_to_v` (rad, m/s, rad/s).
    root_acceleration : array_like, shape (N, 2)
        World-frame acceleration of the root joint's origin, m/s^2.
    angular_acceleration : array_like, shape (N, n_segments)
        Absolute angular accelerations, rad/s^2.

    Returns
    -------
    numpy.ndarray, shape (N, nv)
        ``dv/dt``; for the root ``R^T d2p/dt2 + omega (v_y, -v_x)`` (local frame).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> segment_accelerations_to_a(model, [[0, 0, 0]], [[1.0, 0.0]], [[2.0, 2.0, 2.0]],
    ...                            [[0.0, 0.0]], [[0.0, 1.0, 1.0]]).round(6)
    array([[ 0., -2.,  0.,  1.,  0.]])
    """
    st = planar_structure(model)
    ang = as_frames("angles", angles, len(st.segment_names))
    n = ang.shape[0]
    v = segment_velocities_to_v(model, ang, root_velocity, angular_velocity)
    al = as_frames("angular_acceleration", angular_acceleration, len(st.segment_names), n)
    ra = _root_check(st, root_acceleration, n, "root_acceleration")
    rel = _rel(st, al) + st.placement_angle
    a = np.empty((n, model.nv))
    for k, kind in enumerate(st.kinds):
        i = st.idx_v[k]
        if kind == "JointModelPlanar":
            c, s = np.cos(ang[:, k]), np.sin(ang[:, k])
            w = v[:, i + 2]
            a[:, i] = c * ra[:, 0] + s * ra[:, 1] + w * v[:, i + 1]
            a[:, i + 1] = -s * ra[:, 0] + c * ra[:, 1] - w * v[:, i]
            a[:, i + 2] = rel[:, k]
        else:
            a[:, i] = rel[:, k]
    return a


def v_to_segment_velocities(model: pin.Model, q, v) -> tuple[np.ndarray | None, np.ndarray]:
    """World-frame root velocity (m/s) and absolute angular velocities (rad/s) from q and v.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> q = segments_to_q(model, [[0, 1]], [[np.pi / 2, 0, 0]])
    >>> rv, om = v_to_segment_velocities(model, q, [[0.0, -1.0, 1.0, 2.0, -1.0]])
    >>> (rv.round(6) + 0.0).tolist(), om.round(6).tolist()
    ([[1.0, 0.0]], [[1.0, 3.0, 2.0]])
    """
    st = planar_structure(model)
    q = as_frames("q", q, model.nq)
    v = as_frames("v", v, model.nv, q.shape[0])
    _, ang = q_to_segments(model, q)
    om = v[:, st.rot_v] @ st.support.T
    if not st.has_root:
        return None, om
    c, s = np.cos(ang[:, 0]), np.sin(ang[:, 0])
    i = st.idx_v[0]
    rv = np.column_stack([c * v[:, i] - s * v[:, i + 1], s * v[:, i] + c * v[:, i + 1]])
    return rv, om


class PlanarState(NamedTuple):
    """Pinocchio's q (N, nq), v (N, nv) and a (N, nv) of a trial."""

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


def planar_state(model: pin.Model, t, root_position, angles, *, method: str = "central",
                 k: int = 5) -> PlanarState:
    """q, v, a of a trial from root positions and absolute segment angles over time.

    The world-frame root position and the absolute angles are differentiated (see
    :mod:`gaitdyn.processing.derivatives` for ``method`` and ``k``), then mapped to Pinocchio's
    velocities and accelerations (local-frame root, relative joints).

    Parameters
    ----------
    model : pinocchio.Model
    t : float or array_like, shape (N,)
        Sampling interval or sample times, s.
    root_position : array_like, shape (N, 2)
        m (filtered already if the data are noisy).
    angles : array_like, shape (N, n_segments)
        Absolute segment angles, rad, continuous in time (unwrapped).
    method : {"central", "spline"}, keyword-only
    k : int, keyword-only
        Spline degree for ``method="spline"``.

    Returns
    -------
    PlanarState

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> t = np.linspace(0, 1, 101)
    >>> root = np.column_stack([1.2 * t, 0.9 + 0 * t])
    >>> angles = np.column_stack([0.3 * np.sin(t), 0.1 * t, 0 * t])
    >>> state = planar_state(model, t, root, angles)
    >>> state.q.shape, state.v.shape, state.a.shape
    ((101, 6), (101, 5), (101, 5))
    """
    st = planar_structure(model)
    ang = as_frames("angles", angles, len(st.segment_names))
    n = ang.shape[0]
    root = _root_check(st, root_position, n, "root_position")
    q = segments_to_q(model, root, ang)
    om, al = differentiate(ang, t, method=method, k=k)
    if root is not None:
        rv, ra = differentiate(root, t, method=method, k=k)
    else:
        rv = ra = None
    v = segment_velocities_to_v(model, ang, rv, om)
    a = segment_accelerations_to_a(model, ang, rv, om, ra, al)
    return PlanarState(q, v, a)
