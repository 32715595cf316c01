"""Planar rigid-body inverse dynamics as CasADi expressions, read from a Pinocchio model.

The ``pin`` wheel has no CasADi bindings, so the recursion is written here once, generically over
any planar kinematic tree of :mod:`gaitdyn.models` (a planar root and revolute joints about +Z).
Every number (joint placements, masses, centres of mass, inertias, frame placements) is read from
the Pinocchio model that :func:`gaitdyn.models.load` builds from the URDF, so the CasADi equations
and Pinocchio cannot diverge.

Coordinates
    The optimal-control layer uses *minimal world coordinates* ``s = [x, y, theta, q_1 ... q_n]``:
    the root joint's origin (m, world), the root's rotation (rad, about +Z) and the revolute joint
    angles (rad, Pinocchio's convention). Their rates ``sd`` and accelerations ``sdd`` are plain
    time derivatives. Pinocchio's planar root instead stores ``[x, y, cos, sin]`` and a velocity in
    the root's local frame; :func:`to_pinocchio` converts ``(s, sd, sdd)`` to Pinocchio's
    ``(q, v, a)``.

Inverse dynamics
    ``tau = sum_k  m_k J_k^T (c_k'' - g) + I_k w_k^T phi_k''`` with ``c_k`` the CoM of segment
    ``k``, ``J_k`` its Jacobian with respect to ``s`` and ``phi_k`` its absolute angle (``w_k`` the
    0/1 row of the joints that rotate it): the principle of virtual power, exact for a tree. The
    first three entries are the root's world force ``(Fx, Fy)`` (N) and moment about the root origin
    (N m), the others the joint torques (N m, proximal on distal, CCW positive), i.e. Pinocchio's
    ``tau`` with the root force rotated to world axes.

Examples
--------
>>> import numpy as np
>>> from gaitdyn.anthropometry import segment_parameters
>>> from gaitdyn.models import body7, load
>>> tree = PlanarTree(load(body7(segment_parameters(1.80, 72.6, "male"))).model)
>>> tree.ns, tree.joint_names[:2]
(9, ('hip_l', 'knee_l'))
>>> tau = np.asarray(tree.inverse_dynamics(np.zeros(9), np.zeros(9), np.zeros(9))).ravel()
>>> round(float(tau[1]), 3)   # standing still: the root carries the body weight
711.963
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin

from gaitdyn.dynamics.planar import planar_structure
from gaitdyn.errors import ModelError


def _rot(phi):
    c, s = ca.cos(phi), ca.sin(phi)
    return ca.vertcat(ca.horzcat(c, -s), ca.horzcat(s, c))


class PlanarTree:
    """CasADi kinematics and inverse dynamics of a planar Pinocchio model (see the module doc).

    Parameters
    ----------
    model : pinocchio.Model
        A planar model of :mod:`gaitdyn.models` with a planar root (``body5``, ``body7``, ``leg3``).

    Attributes
    ----------
    ns : int
        Number of minimal coordinates (``model.nv``).
    joint_names : tuple of str
        The revolute joints, in the order of ``s[3:]``.
    gravity : numpy.ndarray, shape (2,)
        m/s^2, world x, y.
    """

    def __init__(self, model: pin.Model):
        st = planar_structure(model)
        if not st.has_root or any(k != "JointModelRZ" for k in st.kinds[1:]):
            raise ModelError(f"model {model.name!r}: the CasADi dynamics needs a planar root and revolute joints")
        self.model = model
        self.structure = st
        self.ns = model.nv
        self.joint_names = st.joint_names[1:]
        self.gravity = np.array(model.gravity.linear[:2])
        self._lever = np.array([model.inertias[j].lever[:2] for j in range(1, model.njoints)])
        self._armature = np.array(model.armature, dtype=float)
        if np.any(self._armature[:3] != 0):
            raise ModelError(f"model {model.name!r}: a planar root with armature is not supported")
        s = ca.SX.sym("s", self.ns)
        self._s = s
        self._origins, self._angles = self._joint_frames(s)
        sd, sdd = ca.SX.sym("sd", self.ns), ca.SX.sym("sdd", self.ns)
        tau = self._inverse_dynamics(s, sd, sdd)
        self.inverse_dynamics = ca.Function("inverse_dynamics", [s, sd, sdd], [tau], ["s", "sd", "sdd"], ["tau"])

    def _joint_frames(self, s):
        """World origin (2,) and absolute angle of every joint frame, as SX of ``s``."""
        st = self.structure
        origins, angles = [], []
        coord = 3
        for k in range(len(st.kinds)):
            pa, pxy = st.placement_angle[k], st.placement_xy[k]
            if k == 0:
                origins.append(ca.DM(pxy) + _rot(pa) @ s[0:2])
                angles.append(pa + s[2])
                continue
            parent = st.parents[k]
            origins.append(origins[parent] + _rot(angles[parent]) @ ca.DM(pxy))
            angles.append(angles[parent] + pa + s[coord])
            coord += 1
        return origins, angles

    def _segment_index(self, k):
        return 2 if k == 0 else 2 + k

    def _inverse_dynamics(self, s, sd, sdd):
        st = self.structure
        g = ca.DM(self.gravity)
        tau = ca.SX.zeros(self.ns)
        for k in range(len(st.kinds)):
            com = self._origins[k] + _rot(self._angles[k]) @ ca.DM(self._lever[k])
            jac = ca.jacobian(com, s)
            vel = jac @ sd
            acc = jac @ sdd + ca.jacobian(vel, s) @ sd
            tau += st.masses[k] * jac.T @ (acc - g)
            w = ca.jacobian(self._angles[k], s)
            tau += st.izz[k] * w.T @ (w @ sdd)
        return tau + ca.DM(self._armature) * sdd

    def point(self, frame: str) -> ca.Function:
        """The world position (x, y, m) of a model frame as a CasADi function of ``s``.

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> from gaitdyn.models import body7, load
        >>> tree = PlanarTree(load(body7(segment_parameters(1.80, 72.6, "male"))).model)
        >>> np.asarray(tree.point("heel_r")(np.zeros(9))).ravel().round(4).tolist()
        [-0.064, -0.9554]
        """
        model = self.model
        if not model.existFrame(frame):
            raise ModelError(f"model {model.name!r} has no frame {frame!r}")
        f = model.frames[model.getFrameId(frame)]
        k = f.parentJoint - 1
        if k < 0:
            raise ModelError(f"frame {frame!r} is fixed to the world")
        xy = np.array(f.placement.translation[:2])
        p = self._origins[k] + _rot(self._angles[k]) @ ca.DM(xy)
        return ca.Function(f"point_{frame}", [self._s], [p])

    def segment_index(self, joint: str) -> int:
        """Index in ``s`` of a revolute joint's angle."""
        if joint not in self.joint_names:
            raise ModelError(f"no joint {joint!r}; joints: {', '.join(self.joint_names)}")
        return 3 + self.joint_names.index(joint)


def to_pinocchio(s, sd, sdd=None):
    """Pinocchio's ``q, v, a`` (rows: frames) from minimal world coordinates and their derivatives.

    Parameters
    ----------
    s, sd, sdd : array_like, shape (N, ns)
        ``[x, y, theta, joints]`` (m, rad), their rates and accelerations.

    Returns
    -------
    q : numpy.ndarray, shape (N, ns + 1)
    v : numpy.ndarray, shape (N, ns)
        The root's linear velocity in the root's local frame, ``R(theta)^T dp/dt``.
    a : numpy.ndarray, shape (N, ns) or None
        ``dv/dt``: ``R^T d2p/dt2 + dtheta/dt * (v_y, -v_x)`` for the root.

    Examples
    --------
    >>> q, v, a = to_pinocchio([[0, 1, np.pi / 2, 0.1]], [[1, 0, 0, 0]], [[0, 0, 0, 0]])
    >>> q.round(6).tolist(), v.round(6).tolist()
    ([[0.0, 1.0, 0.0, 1.0, 0.1]], [[0.0, -1.0, 0.0, 0.0]])
    """
    s, sd = np.atleast_2d(np.asarray(s, float)), np.atleast_2d(np.asarray(sd, float))
    c, sn = np.cos(s[:, 2]), np.sin(s[:, 2])
    q = np.column_stack([s[:, :2], c, sn, s[:, 3:]])
    vx = c * sd[:, 0] + sn * sd[:, 1]
    vy = -sn * sd[:, 0] + c * sd[:, 1]
    v = np.column_stack([vx, vy, sd[:, 2:]])
    if sdd is None:
        return q, v, None
    sdd = np.atleast_2d(np.asarray(sdd, float))
    ax = c * sdd[:, 0] + sn * sdd[:, 1] + sd[:, 2] * vy
    ay = -sn * sdd[:, 0] + c * sdd[:, 1] - sd[:, 2] * vx
    return q, v, np.column_stack([ax, ay, sdd[:, 2:]])


def root_force_to_world(s, tau_pin):
    """Pinocchio's ``tau`` (root force in the root's local axes) with the root force in world axes.

    Examples
    --------
    >>> root_force_to_world([[0, 0, np.pi / 2, 0]], [[1.0, 0.0, 2.0, 3.0]]).round(6).tolist()
    [[0.0, 1.0, 2.0, 3.0]]
    """
    s, tau = np.atleast_2d(np.asarray(s, float)), np.array(tau_pin, float, ndmin=2)
    c, sn = np.cos(s[:, 2]), np.sin(s[:, 2])
    fx, fy = tau[:, 0].copy(), tau[:, 1].copy()
    tau[:, 0], tau[:, 1] = c * fx - sn * fy, sn * fx + c * fy
    return tau
