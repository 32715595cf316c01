"""The seed's active 5-DOF body (eq. 11) with the stance ankle pinned: D(phi) phi'' + H + G = T.

Coordinates
    ``phi = (stance shank, stance thigh, HAT, swing thigh, swing shank)``: the absolute angles (rad,
    about +Z, counter-clockwise positive seen from the right) of the body5 links of
    :mod:`gaitdyn.models.subject`, i.e. the same numbers as
    :func:`gaitdyn.dynamics.q_to_segments` gives for ``body5``: thigh and shank from the downward
    vertical (hip -> knee, knee -> ankle), the HAT from the upward vertical. The stance side is the
    leg whose ankle is pinned to the ground (a frictionless revolute pivot, actuated by ``T[0]``).

How Pinocchio gives the equations
    :class:`PinnedBody5` re-roots body5 at the stance ankle: a serial chain of five revolute joints
    about +Z (ankle -> knee -> hip -> hip -> knee), whose link frames keep the orientation of the
    body5 links, so every link frame turns by its absolute angle. Each body5 inertia is moved
    exactly (``pin.Inertia.se3Action``) into its new frame (the stance shank's origin moves from
    the knee to the ankle, the stance thigh's from the hip to the knee); the swing leg and the HAT
    keep theirs. Pinocchio's relative coordinates ``q`` (the joint angles of the re-rooted chain)
    and the absolute ones are related by a constant lower-triangular matrix of ones,

    ``phi = A q``,  ``q = A^-1 phi`` (``A^-1`` takes differences of neighbours),

    so that with Pinocchio's ``M(q)`` (CRBA), ``h(q, qdot)`` (nonlinear effects) and
    ``g(q)`` (generalized gravity):

    ``D(phi) = A^-T M A^-1``, ``H(phi, phidot) = A^-T (h - g)``, ``G(phi) = A^-T g``,
    ``T = A^-T tau``.

    ``T[k]`` is the generalized force conjugate to ``phi[k]``: the net moment on segment ``k`` of
    the joint moments at its two ends, ``T[k] = tau[k] - tau[k+1]`` (N m), with ``tau[k]`` the
    moment that segment ``k-1`` (the ground for ``k = 0``) exerts on segment ``k`` along the chain,
    counter-clockwise positive (Pinocchio's ``tau`` of the pinned chain). Along the re-rooted
    stance leg the parent and child are swapped with respect to body5, so there
    ``tau_knee_pinned = -tau_knee_body5`` and ``tau_hip_pinned = -tau_hip_body5``; the swing leg's
    moments keep body5's sign.

Support change
    At a heel strike of the swing leg the roles swap (instantaneous, no double support, as in the
    seed): ``phi_new = phi[::-1]`` (the former swing shank becomes the stance shank, etc.), and
    the new pivot is the former swing ankle. The absolute angles of each body segment are
    continuous through the switch; no impact map is applied (the recorded motion passes through
    heel strike with continuous velocities at 100 Hz; :mod:`gaitdyn.passive` models impacts).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from gaitdyn.errors import InputShapeError, ModelError

#: Order of the absolute angles phi (and of T).
PHI_NAMES = ("stance_shank", "stance_thigh", "hat", "swing_thigh", "swing_shank")


def absolute_matrix(n: int = 5) -> np.ndarray:
    """The constant map ``A`` from the pinned chain's relative angles to absolute ones, ``phi = A q``.

    Examples
    --------
    >>> absolute_matrix(3)
    array([[1., 0., 0.],
           [1., 1., 0.],
           [1., 1., 1.]])
    >>> np.linalg.inv(absolute_matrix(3)).round(0) + 0.0  # q = differences of neighbours
    array([[ 1.,  0.,  0.],
           [-1.,  1.,  0.],
           [ 0., -1.,  1.]])
    """
    return np.tril(np.ones((n, n)))


def _other(side: str) -> str:
    if side not in ("r", "l"):
        raise ModelError(f"stance side must be 'r' or 'l', got {side!r}")
    return "l" if side == "r" else "r"


def segment_columns(body5_model: pin.Model, stance: str) -> list[int]:
    """Columns of body5's segment-angle array (:func:`gaitdyn.dynamics.segment_names`) in phi order.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import body5, load
    >>> segment_columns(load(body5(segment_parameters(1.8, 75.0))).model, "r")
    [4, 3, 0, 1, 2]
    """
    from gaitdyn.dynamics import segment_names

    w = _other(stance)
    names = segment_names(body5_model)
    want = (f"shank_{stance}", f"thigh_{stance}", "hat", f"thigh_{w}", f"shank_{w}")
    missing = [n for n in want if n not in names]
    if missing:
        raise ModelError(f"model {body5_model.name!r} lacks segment(s) {', '.join(missing)}: give a body5 model")
    return [names.index(n) for n in want]


class PinnedBody5:
    """body5 re-rooted at the stance ankle: the seed's 5-DOF equations in absolute angles.

    Parameters
    ----------
    body5_model : pinocchio.Model
        A body5 model (:func:`gaitdyn.models.body5`, loaded with its gravity).
    stance : {"r", "l"}
        The side whose ankle is pinned.

    Attributes
    ----------
    model : pinocchio.Model
        The pinned chain (5 revolute joints, pivot at the world origin).
    stance, swing : str
    A : numpy.ndarray, shape (5, 5)
        ``phi = A q``.
    offsets : dict of str to numpy.ndarray
        Positions (x, y; m) in the link frames of the pinned chain: ``knee_s``, ``hip_s``,
        ``mid_hip`` (the body5 root), ``swing_ankle``.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import body5, load
    >>> sys5 = PinnedBody5(load(body5(segment_parameters(1.8, 75.0))).model, "r")
    >>> D, H, G = sys5.dynamics(np.zeros(5), np.zeros(5))
    >>> bool(np.allclose(D, D.T)), float(np.abs(H).max()), float(np.abs(G).max())  # upright: balanced
    (True, 0.0, 0.0)
    """

    def __init__(self, body5_model: pin.Model, stance: str = "r"):
        w = _other(stance)
        src = body5_model
        for name in (f"hip_{stance}", f"knee_{stance}", f"hip_{w}", f"knee_{w}"):
            if not src.existJointName(name):
                raise ModelError(f"model {src.name!r} has no joint {name!r}: give a body5 model")
        jid = {n: src.getJointId(n) for n in ("root", f"hip_{stance}", f"knee_{stance}", f"hip_{w}", f"knee_{w}")}
        ankle = {s: src.frames[src.getFrameId(f"ajc_{s}")].placement.translation.copy() for s in (stance, w)}
        knee_s = src.jointPlacements[jid[f"knee_{stance}"]].translation.copy()  # knee in stance thigh
        hip_s = src.jointPlacements[jid[f"hip_{stance}"]].translation.copy()  # stance hip in HAT

        def moved(inertia, origin_in_new):
            return inertia.se3Action(pin.SE3(np.eye(3), origin_in_new))

        m = pin.Model()
        m.name = f"{src.name}_pinned_{stance}"
        m.gravity = pin.Motion(src.gravity)
        chain = [
            # (name, parent, placement translation in parent, inertia in the new frame)
            (f"ankle_{stance}", 0, np.zeros(3), moved(src.inertias[jid[f"knee_{stance}"]], -ankle[stance])),
            (f"knee_{stance}", 1, -ankle[stance], moved(src.inertias[jid[f"hip_{stance}"]], -knee_s)),
            (f"hip_{stance}", 2, -knee_s - hip_s, src.inertias[jid["root"]]),
            (f"hip_{w}", 3, src.jointPlacements[jid[f"hip_{w}"]].translation.copy(), src.inertias[jid[f"hip_{w}"]]),
            (f"knee_{w}", 4, src.jointPlacements[jid[f"knee_{w}"]].translation.copy(),
             src.inertias[jid[f"knee_{w}"]]),
        ]
        for name, parent, xyz, inertia in chain:
            j = m.addJoint(parent, pin.JointModelRZ(), pin.SE3(np.eye(3), np.asarray(xyz, float)), name)
            m.appendBodyToJoint(j, inertia, pin.SE3.Identity())
        self.model, self.data = m, m.createData()
        self.stance, self.swing = stance, w
        self.A = absolute_matrix(5)
        self._Ainv = np.linalg.inv(self.A)
        self.offsets = {"knee_s": -ankle[stance][:2], "hip_s": -knee_s[:2], "mid_hip": (-knee_s - hip_s)[:2],
                        "swing_ankle": ankle[w][:2]}
        self.body5_model = src
        self.columns = segment_columns(src, stance)

    # -- coordinates ---------------------------------------------------------------------------
    def to_relative(self, phi) -> np.ndarray:
        """Pinocchio's q (or qdot, qddot) of the pinned chain from absolute phi (rad): ``A^-1 phi``."""
        return np.asarray(phi, float) @ self._Ainv.T

    def to_absolute(self, q) -> np.ndarray:
        """Absolute angles from the pinned chain's relative ones: ``A q``."""
        return np.asarray(q, float) @ self.A.T

    def phi_from_body5(self, angles) -> np.ndarray:
        """phi (N, 5) from body5's absolute segment angles (N, 5) in its segment-name order."""
        return np.asarray(angles, float)[..., self.columns]

    def body5_from_phi(self, phi) -> np.ndarray:
        """body5's segment-angle array (segment-name order) from phi."""
        phi = np.asarray(phi, float)
        out = np.empty_like(phi)
        out[..., self.columns] = phi
        return out

    # -- dynamics --------------------------------------------------------------------------------
    def dynamics(self, phi, phidot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``D(phi)`` (5, 5; kg m^2), ``H(phi, phidot)`` and ``G(phi)`` (5,; N m) in absolute angles.

        ``H`` holds the centripetal and Coriolis terms, ``G`` gravity, so that
        ``D phi'' + H + G = T``.
        """
        q, v = self.to_relative(phi), self.to_relative(phidot)
        m, d = self.model, self.data
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(m, d, q)
        h = pin.nonLinearEffects(m, d, q, v)
        Ait = self._Ainv.T
        D = Ait @ M @ self._Ainv
        return 0.5 * (D + D.T), Ait @ (h - g), Ait @ g  # (symmetric to the last bit)

    def inverse(self, phi, phidot, phiddot) -> np.ndarray:
        """Torques ``T`` (N, 5; N m, conjugate to phi) of a motion, frames on the first axis (RNEA)."""
        phi, phidot, phiddot = (np.atleast_2d(np.asarray(x, float)) for x in (phi, phidot, phiddot))
        if phi.shape[1] != 5 or phi.shape != phidot.shape or phi.shape != phiddot.shape:
            raise InputShapeError(f"phi, phidot, phiddot must have the same shape (N, 5), got {phi.shape}, "
                                  f"{phidot.shape}, {phiddot.shape}")
        q, v, a = self.to_relative(phi), self.to_relative(phidot), self.to_relative(phiddot)
        tau = np.empty_like(q)
        for i in range(q.shape[0]):
            tau[i] = pin.rnea(self.model, self.data, q[i], v[i], a[i])
        return tau @ self._Ainv  # T = A^-T tau, row-wise

    def forward(self, phi, phidot, T) -> np.ndarray:
        """Absolute accelerations ``phi''`` (rad/s^2) from torques ``T`` (one state, ABA)."""
        q, v = self.to_relative(phi), self.to_relative(phidot)
        tau = self.A.T @ np.asarray(T, float)
        return self.A @ pin.aba(self.model, self.data, q, v, tau)

    def positions(self, phi, pivot=(0.0, 0.0)) -> dict[str, np.ndarray]:
        """World x, y (m) of the pivot (stance ankle), stance knee, mid-hip and swing ankle, (N, 2) each.

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> from gaitdyn.models import body5, load
        >>> sys5 = PinnedBody5(load(body5(segment_parameters(1.8, 75.0))).model, "l")
        >>> p = sys5.positions(np.zeros((1, 5)))
        >>> bool(abs(p["swing_ankle"][0, 1]) < 1e-12)  # standing: both ankles on the ground
        True
        """
        phi = np.atleast_2d(np.asarray(phi, float))

        def rot(theta, r):
            c, s = np.cos(theta), np.sin(theta)
            return np.column_stack([c * r[0] - s * r[1], s * r[0] + c * r[1]])

        o = self.offsets
        ankle = np.broadcast_to(np.asarray(pivot, float), (phi.shape[0], 2))
        knee = ankle + rot(phi[:, 0], o["knee_s"])
        hip = knee + rot(phi[:, 1], o["hip_s"])
        mid = knee + rot(phi[:, 1], o["mid_hip"])
        # swing leg: HAT (mid-hip) -> swing hip (same x, y) -> swing knee -> swing ankle
        knee_w = self.body5_model.jointPlacements[self.body5_model.getJointId(f"knee_{self.swing}")].translation
        kw = mid + rot(phi[:, 3], knee_w[:2])
        aw = kw + rot(phi[:, 4], o["swing_ankle"])
        return {"stance_ankle": ankle.copy(), "stance_knee": knee, "stance_hip": hip, "mid_hip": mid,
                "swing_knee": kw, "swing_ankle": aw}


def switch_support(phi, phidot=None):
    """Relabel the state at a support change (heel strike of the swing leg): reverse phi's order.

    Examples
    --------
    >>> switch_support([1, 2, 3, 4, 5])
    array([5., 4., 3., 2., 1.])
    """
    phi = np.asarray(phi, float)[..., ::-1].copy()
    if phidot is None:
        return phi
    return phi, np.asarray(phidot, float)[..., ::-1].copy()


def _perp(theta, r):
    """d/dtheta of R(theta) r (2-D), for arrays of theta."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([-s * r[0] - c * r[1], c * r[0] - s * r[1]])


def projected_dynamics(pinned: PinnedBody5, phi, phidot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """D, H, G of the pinned body from the *floating* body5 with its stance ankle held fixed.

    An independent evaluation of :meth:`PinnedBody5.dynamics`: the floating-base body5 model's
    ``M(q)`` and ``h(q, v)`` (Pinocchio, relative joint angles, planar root at the mid-hip) are
    projected on the pinned motions. With ``v = J phidot`` (``J`` from the chain geometry through
    :func:`gaitdyn.dynamics.segment_velocities_to_v`) and ``c`` the velocity-product part of the
    body5 accelerations (:func:`gaitdyn.dynamics.segment_accelerations_to_a` with zero angular
    accelerations): ``D = J^T M J``, ``H + G = J^T (M c + h)``, ``G = J^T g``.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import body5, load
    >>> sys5 = PinnedBody5(load(body5(segment_parameters(1.8, 75.0))).model, "r")
    >>> phi, w = np.array([0.2, -0.3, 0.1, 0.4, 0.6]), np.array([1.0, -2.0, 0.5, 3.0, -1.0])
    >>> all(np.allclose(x, y, atol=1e-10) for x, y in zip(sys5.dynamics(phi, w), projected_dynamics(sys5, phi, w)))
    True
    """
    from gaitdyn.dynamics import (
        mass_matrix,
        nonlinear_effects,
        segment_accelerations_to_a,
        segment_velocities_to_v,
        segments_to_q,
    )

    m5 = pinned.body5_model
    phi, w = np.asarray(phi, float), np.asarray(phidot, float)
    ang = pinned.body5_from_phi(phi[None])
    q = segments_to_q(m5, pinned.positions(phi[None])["mid_hip"], ang)
    levers = ((0, pinned.offsets["knee_s"]), (1, pinned.offsets["mid_hip"]))  # ankle -> knee -> mid-hip
    J = np.zeros((m5.nv, 5))
    for k in range(5):
        rv = _perp(phi[k], dict(levers)[k]) if k in dict(levers) else np.zeros(2)
        J[:, k] = segment_velocities_to_v(m5, ang, rv[None], pinned.body5_from_phi(np.eye(5)[k][None]))[0]
    rv = sum(_perp(phi[k], r) * w[k] for k, r in levers)
    ra = sum(_perp(phi[k] + np.pi / 2, r) * w[k] ** 2 for k, r in levers)  # R'' r w^2
    c = segment_accelerations_to_a(m5, ang, rv[None], pinned.body5_from_phi(w[None]), ra[None],
                                   np.zeros((1, 5)))[0]
    M = mass_matrix(m5, q)[0]
    h = nonlinear_effects(m5, q, (J @ w)[None])[0]
    g = nonlinear_effects(m5, q, np.zeros((1, m5.nv)))[0]
    return J.T @ M @ J, J.T @ (M @ c + h) - J.T @ g, J.T @ g
