"""Equations of motion of planar point-mass chains from the Lagrangian, as CasADi expressions.

For point masses ``m_i`` at positions ``r_i(q)`` in a uniform gravity field ``g`` (a 2-vector
in the walker's frame), the Lagrangian ``L = T - V`` with ``T = 1/2 sum m_i |J_i qd|^2`` and
``V = -sum m_i g . r_i`` gives, through Euler-Lagrange (seed eq. 1, 2, 8),

    D(q) qdd + H(q, qd) qd + G(q) = 0,

``D = sum m_i J_i^T J_i``, ``H(q, qd) qd = d/dt(D) qd - dT/dq`` and ``G = dV/dq``. Everything is
built with CasADi's symbolic differentiation (no hand-written terms), so the same code serves the
compass gait, the kneed walker and the seed's equations.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

__all__ = ["PointMass", "EquationsOfMotion", "lagrangian_eom", "angular_momentum"]


@dataclass(frozen=True)
class PointMass:
    """A named point mass of a planar walker.

    Attributes
    ----------
    name : str
        Identifier, kept across impacts (e.g. ``"leg_a"``) so momenta can be matched.
    mass : float
        kg.
    position : casadi.SX
        (2, 1) position in the walker's (slope-aligned) frame, m, as an expression of ``q``.
    """

    name: str
    mass: float
    position: ca.SX


@dataclass(frozen=True)
class EquationsOfMotion:
    """``D(q) qdd + h(q, qd) = 0`` with ``h = H(q, qd) qd + G(q)`` (SI units).

    Attributes
    ----------
    q, qd : casadi.SX
        Generalised coordinates (rad) and velocities (rad/s).
    D : casadi.SX
        Mass matrix, kg m^2.
    Hqd : casadi.SX
        Coriolis and centrifugal terms ``H(q, qd) qd``, N m.
    G : casadi.SX
        Gravity terms ``dV/dq``, N m.
    T, V : casadi.SX
        Kinetic and potential energy, J.
    qdd : casadi.SX
        Accelerations ``-D^-1 (Hqd + G)``, rad/s^2.
    """

    q: ca.SX
    qd: ca.SX
    D: ca.SX
    Hqd: ca.SX
    G: ca.SX
    T: ca.SX
    V: ca.SX
    qdd: ca.SX


def lagrangian_eom(q: ca.SX, qd: ca.SX, masses: list[PointMass], gravity: ca.SX) -> EquationsOfMotion:
    """Euler-Lagrange equations of point masses whose positions are expressions of ``q``.

    Parameters
    ----------
    q, qd : casadi.SX
        (n, 1) coordinates, rad, and their rates, rad/s.
    masses : list of PointMass
        The point masses and their positions, m.
    gravity : casadi.SX or sequence
        (2,) gravitational acceleration in the same frame, m/s^2.

    Returns
    -------
    EquationsOfMotion

    Examples
    --------
    A simple pendulum of length 2 m: ``D = m l^2`` and ``G = m g l sin(q)``.

    >>> import casadi as ca
    >>> q, qd = ca.SX.sym("q"), ca.SX.sym("qd")
    >>> bob = PointMass("bob", 3.0, ca.vertcat(2 * ca.sin(q), -2 * ca.cos(q)))
    >>> eom = lagrangian_eom(q, qd, [bob], [0.0, -9.8])
    >>> round(float(ca.Function("G", [q], [eom.G])(0.5)), 6)  # 3 * 9.8 * 2 * sin(0.5)
    28.190222
    """
    gravity = ca.vertcat(*[gravity[i] for i in range(2)]) if not isinstance(gravity, ca.SX) else gravity
    n = q.numel()
    D = ca.SX.zeros(n, n)
    V = 0
    for pm in masses:
        J = ca.jacobian(pm.position, q)
        D += pm.mass * (J.T @ J)
        V -= pm.mass * ca.dot(gravity, pm.position)
    T = 0.5 * ca.dot(qd, D @ qd)
    p = D @ qd  # generalised momenta dT/dqd
    Hqd = ca.jacobian(p, q) @ qd - ca.gradient(T, q)
    G = ca.gradient(V, q)
    qdd = -ca.solve(D, Hqd + G)
    return EquationsOfMotion(q, qd, D, Hqd, G, T, V, qdd)


def angular_momentum(masses: list[PointMass], q: ca.SX, qd: ca.SX, pivot, names=None) -> ca.SX:
    """Angular momentum about ``pivot`` (z-component, kg m^2/s) of the named point masses.

    Parameters
    ----------
    masses : list of PointMass
    q, qd : casadi.SX
        Coordinates and rates the positions depend on.
    pivot : casadi.SX or sequence
        (2,) point about which the moment of momentum is taken, m.
    names : collection of str, optional
        Masses to include (all by default).

    Returns
    -------
    casadi.SX
        ``sum m_i (r_i - pivot) x v_i``, linear in ``qd``.

    Examples
    --------
    >>> import casadi as ca
    >>> q, qd = ca.SX.sym("q"), ca.SX.sym("qd")
    >>> bob = PointMass("bob", 3.0, ca.vertcat(2 * ca.sin(q), -2 * ca.cos(q)))
    >>> h = ca.Function("h", [q, qd], [angular_momentum([bob], q, qd, [0, 0])])
    >>> float(h(0.3, 1.5))  # m l^2 qd
    18.0
    """
    h = 0
    for pm in masses:
        if names is not None and pm.name not in names:
            continue
        r = pm.position - ca.vertcat(pivot[0], pivot[1])
        v = ca.jacobian(pm.position, q) @ qd
        h += pm.mass * (r[0] * v[1] - r[1] * v[0])
    return h
