"""Hybrid passive walkers as CasADi functions: swing phases, guards and impact maps.

Three walkers, all on a slope made by rotating gravity (the ground is the walker frame's x-axis,
walking in +x, downhill):

- :func:`simplest_walker`: Garcia, Chatterjee, Ruina and Coleman (1998), point hip mass ``M``,
  point feet ``m``, massless legs, the limit ``m/M -> 0``, ``g = l = 1``. Coordinates (Garcia's)
  ``theta`` (stance leg from the slope normal) and ``phi`` (angle between the legs):
  ``theta'' = sin(theta - gamma)``, ``phi'' = sin(theta - gamma) + (theta'^2 - cos(theta - gamma)) sin(phi)``;
  heel strike when ``phi = 2 theta`` (the factor of the foot height that is not the scuffing zero
  ``phi = 0``); impact ``theta+ = -theta-``, ``phi+ = -2 theta-``, ``theta'+ = cos(2 theta-) theta'-``,
  ``phi'+ = cos(2 theta-) (1 - cos(2 theta-)) theta'-``.
- :func:`compass_walker`: Goswami, Thuilot and Espiau (1998), the URDF coordinates of
  :func:`gaitdyn.models.compass` (``q = [theta_st, theta_sw - theta_st]``, angles from the slope
  normal, counter-clockwise positive); equations from the Lagrangian of
  :class:`~gaitdyn.models.walkers.CompassParams`.
- :func:`kneed_walker`: McGeer's walker with knees and point feet (Hsu Chen 2007 parameters),
  :class:`~gaitdyn.models.walkers.KneedParams`: a three-link phase (free swing knee, URDF
  coordinates of :func:`gaitdyn.models.kneed`), the knee strike (plastic, the knee locks), a
  two-link phase, the heel strike.

Impacts conserve angular momentum: of the whole walker about the point that strikes, and of the
part that the impulse at the hip cannot reach (the trailing leg about the hip at heel strike; the
swing leg about the hip at knee strike). The heel-strike guard is ``-(theta_st + theta_sw) = 0``
(angles from the slope normal): the factor of the swing foot's height
``l (cos theta_st - cos theta_sw) = 2 l sin((theta_sw + theta_st)/2) sin((theta_sw - theta_st)/2)``
that is not the scuffing zero at mid-swing (legs parallel).

Seed check
----------
The seed's compass equations (5)-(6) (point hip mass ``m_c``, point feet ``m``, massless legs,
Garcia's ``theta``, ``phi``) are recovered from the general Lagrangian (:func:`seed_compass_residuals`,
tested term by term). Misprint in (5): the last term is printed ``- m_c g sin(theta - gamma)``; it
is dimensionally inconsistent (N, not N m: the leg length ``l`` is missing) and its mass is also
incomplete: the Lagrangian gives ``- (m_c + m) g l sin(theta - gamma)`` (the swing foot is raised
with the hip). Every other term of (5) and all of (6) are as printed ((6) is the ``phi``
Euler-Lagrange equation multiplied by -1). Dividing (5) by ``m_c l^2``
and letting ``m/m_c -> 0`` gives Garcia's ``theta'' = (g/l) sin(theta - gamma)``; (6) divided by
``m l^2`` then gives Garcia's ``phi''``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from gaitdyn.models.walkers import CompassParams, KneedParams, compass_floating, kneed_floating
from gaitdyn.passive.lagrange import EquationsOfMotion, PointMass, angular_momentum, lagrangian_eom

if TYPE_CHECKING:
    from gaitdyn.passive.step_functions import StepFunctions

__all__ = ["Phase", "HybridWalker", "simplest_walker", "compass_walker", "kneed_walker",
           "seed_compass_residuals", "garcia_general_eom", "WALKERS"]


@dataclass
class Phase:
    """One continuous phase of a step, ending at an event and an impact.

    Attributes
    ----------
    name : str
    nq : int
        Number of coordinates; the state is ``x = [q, qd]`` (rad, rad/s).
    rhs : casadi.Function
        ``(x, gamma) -> xdot``.
    guard : casadi.Function
        ``(x) -> g``; the event is an upward zero crossing of ``g``.
    valid : casadi.Function
        ``(x, x_start) -> c``; a crossing counts only where ``c > 0`` (rules out spurious zeros).
    impact : casadi.Function
        ``(x, gamma) -> x_next``, the state of the next phase just after the event.
    points : casadi.Function
        ``(x) -> (2, k)`` positions of :attr:`point_names` in the phase's frame, m.
    energy : casadi.Function or None
        ``(x, gamma) -> (T, V)``, J.
    n_steps : int
        Fixed Runge-Kutta (DOP853) steps used for this phase in the periodic-gait search.
    eom : EquationsOfMotion or None
    """

    name: str
    nq: int
    rhs: ca.Function
    guard: ca.Function
    valid: ca.Function
    impact: ca.Function
    points: ca.Function
    point_names: tuple
    energy: ca.Function | None = None
    n_steps: int = 30
    eom: EquationsOfMotion | None = None


@dataclass
class HybridWalker:
    """A passive walker: its phases in order (the last impact leads back to the first phase).

    Everything that differs between walkers is a field here, so the gait search, the replay and
    the command line never ask a walker its name.

    Attributes
    ----------
    name : str
    phases : list of Phase
    labels : tuple of str
        Names of the post-impact state (first phase's ``x``).
    g, l : float
        Gravity, m/s^2, and leg length, m.
    total_mass : float
        kg (``nan`` for the simplest walker's massless limit).
    params : object
        The parameter object the walker was built from.
    guess : callable
        ``guess(gamma) -> x0``, a rough post-impact state.
    time_guess : callable or None
        ``time_guess(gamma) -> tau``, rough phase durations (s).
    swing_sign : int
        The swing leg's angle from the slope normal is ``x[0] + swing_sign * x[1]`` (+1: the second
        coordinate is the hip angle; -1: Garcia's ``phi = theta_st - theta_sw``).
    time_unit, length_unit : str
        Units of the phase times and lengths (``"s"``, ``"m"``; ``"sqrt(l/g)"``, ``"l"`` when
        dimensionless).
    publish : callable or None
        ``publish(state, gamma) -> (labels, values)``: the post-impact state in the convention of
        the walker's reference paper; None when that is the walker's own (:attr:`labels`).
    floating_model : callable or None
        ``floating_model() -> str``: URDF of the walker with a planar floating base at the hip (the
        replay model), knees included when the walker has them.
    short_guess : callable or None
        ``short_guess(gamma) -> (x0, tau)``: a start for a second, short-period gait, where one is known.
    compiled : StepFunctions or None
        The compiled CasADi step functions (built on first use by
        :func:`gaitdyn.passive.step_functions.step_functions`).
    """

    name: str
    phases: list
    labels: tuple
    g: float
    l: float
    total_mass: float
    params: object
    guess: Callable
    time_guess: Callable | None = None
    swing_sign: int = 1
    time_unit: str = "s"
    length_unit: str = "m"
    publish: Callable | None = None
    floating_model: Callable[[], str] | None = None
    short_guess: Callable | None = None
    compiled: StepFunctions | None = field(default=None, repr=False, compare=False)

    @property
    def nx(self) -> int:
        """Size of the post-impact state."""
        return 2 * self.phases[0].nq

    @property
    def has_knees(self) -> bool:
        """Whether the legs have knees (a knee-strike phase before heel strike)."""
        return "knee" in self.labels

    def leg_angles(self, x) -> tuple:
        """Stance and swing leg angles from the slope normal (rad) and the swing knee (rad, 0 when locked).

        Parameters
        ----------
        x : array_like
            (n, 2 nq) states of any phase, time on the first axis.

        Returns
        -------
        theta_st, theta_sw, knee : numpy.ndarray
            (n,) each; ``theta_sw`` is the thigh's angle for a kneed walker.

        Examples
        --------
        >>> th_st, th_sw, knee = simplest_walker().leg_angles([[0.2, 0.4, 0.0, 0.0]])
        >>> float(th_st[0]), float(th_sw[0]), float(knee[0])  # Garcia's phi = theta_st - theta_sw
        (0.2, -0.2, 0.0)
        """
        x = np.atleast_2d(np.asarray(x, float))
        knee = x[:, 2] if x.shape[1] == 6 else np.zeros(len(x))
        return x[:, 0], x[:, 0] + self.swing_sign * x[:, 1], knee

    def symmetric_perturbation(self, eps: float) -> np.ndarray:
        """A post-impact state change: stance leg ``+eps``, swing leg ``-eps`` (rad), rates unchanged.

        Examples
        --------
        >>> compass_walker().symmetric_perturbation(1e-4).tolist()
        [0.0001, -0.0002, 0.0, 0.0]
        """
        dz = np.zeros(self.nx)
        dz[0], dz[1] = eps, -2 * self.swing_sign * eps
        return dz


def _up(angle):
    return ca.vertcat(-ca.sin(angle), ca.cos(angle))


def _down(angle):
    return ca.vertcat(ca.sin(angle), -ca.cos(angle))


def _gravity(g, gam):
    return ca.vertcat(g * ca.sin(gam), -g * ca.cos(gam))


def _phase_from_chain(name, build, nq, g, *, guard, valid, impact_spec, next_build, next_nq, relabel, embed,
                      n_steps):
    """A phase of a point-mass chain, with its impact into the next chain.

    ``build(q) -> (masses, points)``; ``impact_spec`` is a list of
    ``(pre_pivot, pre_names, post_pivot, post_names)`` momentum balances; ``relabel(q) -> q+``;
    ``embed`` the (next_nq, k) matrix with ``qd+ = embed @ v``.
    """
    q, qd, gam = ca.SX.sym("q", nq), ca.SX.sym("qd", nq), ca.SX.sym("gamma")
    x = ca.vertcat(q, qd)
    masses, points = build(q)
    eom = lagrangian_eom(q, qd, masses, _gravity(g, gam))
    rhs = ca.Function(f"{name}_rhs", [x, gam], [ca.vertcat(qd, eom.qdd)])
    names = tuple(points)
    pts = ca.Function(f"{name}_points", [x], [ca.horzcat(*[points[k] for k in names])])
    energy = ca.Function(f"{name}_energy", [x, gam], [eom.T, eom.V])
    x0 = ca.SX.sym("x0", 2 * nq)
    guard_f = ca.Function(f"{name}_guard", [x], [guard(q, qd)])
    valid_f = ca.Function(f"{name}_valid", [x, x0], [valid(q, qd, x0)])
    # impact: momentum balances, post-impact velocities v with qd+ = embed v
    qp = ca.SX.sym("qp", next_nq)
    k = embed.shape[1]
    v = ca.SX.sym("v", k)
    post_masses, post_points = next_build(qp)
    rows, rhs_h = [], []
    for pre_pivot, pre_names, post_pivot, post_names in impact_spec:
        rhs_h.append(angular_momentum(masses, q, qd, points[pre_pivot], pre_names))
        h_post = angular_momentum(post_masses, qp, ca.SX(embed) @ v, post_points[post_pivot], post_names)
        rows.append(ca.jacobian(h_post, v))
    A = ca.substitute(ca.vertcat(*rows), qp, relabel(q))
    v_plus = ca.solve(A, ca.vertcat(*rhs_h))
    x_next = ca.vertcat(relabel(q), ca.SX(embed) @ v_plus)
    impact = ca.Function(f"{name}_impact", [x, gam], [x_next])
    return Phase(name, nq, rhs, guard_f, valid_f, impact, pts, names, energy, n_steps, eom)


def _heel_guard(q, qd):
    return -(2 * q[0] + q[1])  # -(theta_st + theta_sw): rises through 0 at heel strike


def _heel_valid(q, qd, x0):
    # swing leg ahead by at least half its initial lag, stance leg past the normal
    return ca.fmin(q[1] - 0.5 * ca.fabs(x0[1]), -q[0])


def compass_walker(params: CompassParams | None = None, *, g: float = 9.8, n_steps: int = 30) -> HybridWalker:
    """The compass-gait walker (Goswami et al. 1998) as a hybrid system.

    Parameters
    ----------
    params : CompassParams, optional
        Masses (kg) and lengths (m); Goswami's by default.
    g : float, keyword-only
        Gravity, m/s^2 (Goswami: 9.8).
    n_steps : int, keyword-only
        Runge-Kutta (DOP853) steps per swing phase in the periodic search.

    Returns
    -------
    HybridWalker
        State ``[theta_st, theta_sw - theta_st, rates]`` (rad, rad/s), angles from the slope normal.

    Examples
    --------
    >>> w = compass_walker()
    >>> w.labels
    ('theta_st', 'hip', 'theta_st_dot', 'hip_dot')
    """
    p = params or CompassParams()
    l = p.l

    def build(q):
        hip = l * _up(q[0])
        d2 = _down(q[0] + q[1])
        masses = [PointMass("stance_leg", p.m, p.a * _up(q[0])), PointMass("hip", p.m_H, hip),
                  PointMass("swing_leg", p.m, hip + p.b * d2)]
        return masses, {"stance_foot": ca.SX.zeros(2), "hip": hip, "swing_foot": hip + l * d2}

    spec = [("swing_foot", None, "stance_foot", None), ("hip", {"stance_leg"}, "hip", {"swing_leg"})]
    phase = _phase_from_chain("swing", build, 2, g, guard=_heel_guard, valid=_heel_valid, impact_spec=spec,
                              next_build=build, next_nq=2, relabel=lambda q: ca.vertcat(q[0] + q[1], -q[1]),
                              embed=np.eye(2), n_steps=n_steps)
    s = np.sqrt(g / l)

    def guess(gamma):
        alpha = 0.27 * (max(gamma, 1e-4) / 0.0524) ** (1 / 3)
        return np.array([alpha, -2 * alpha, -1.09 * s / np.sqrt(9.8) * alpha / 0.27,
                         0.714 * s / np.sqrt(9.8) * alpha / 0.27])

    def goswami(z, gamma):
        # Goswami's [theta_sw, theta_st, rates], angles from the vertical
        th_st, th_sw = z[0] - gamma, z[0] + z[1] - gamma
        return ("theta_sw", "theta_st", "thetadot_sw", "thetadot_st"), (th_sw, th_st, z[2] + z[3], z[2])

    return HybridWalker("compass", [phase], ("theta_st", "hip", "theta_st_dot", "hip_dot"), g, l,
                        2 * p.m + p.m_H, p, guess, lambda gamma: [0.7347 * np.sqrt(9.8 / g * l)],
                        publish=goswami, floating_model=lambda: compass_floating(p.m, p.m_H, p.a, p.b))


def kneed_walker(params: KneedParams | None = None, *, g: float = 9.8, n_steps: tuple = (30, 20)) -> HybridWalker:
    """The kneed walker with point feet (McGeer 1990; Hsu Chen 2007 parameters) as a hybrid system.

    Parameters
    ----------
    params : KneedParams, optional
        Masses (kg) and lengths (m).
    g : float, keyword-only
        Gravity, m/s^2.
    n_steps : (int, int), keyword-only
        Runge-Kutta (DOP853) steps of the three-link and two-link phases.

    Returns
    -------
    HybridWalker
        Post-heel-strike state ``[theta_st, hip, knee, rates]`` (knee 0 and its rate 0 after heel
        strike: the trailing leg leaves the ground straight).

    Examples
    --------
    >>> [ph.name for ph in kneed_walker().phases]
    ['three_link', 'two_link']
    """
    p = params or KneedParams()
    l, lt = p.l, p.l_t

    def build3(q):
        u1 = _up(q[0])
        hip = l * u1
        d2, d3 = _down(q[0] + q[1]), _down(q[0] + q[1] + q[2])
        knee = hip + lt * d2
        masses = [PointMass("stance_shank", p.m_s, p.a1 * u1), PointMass("stance_thigh", p.m_t, (p.l_s + p.a2) * u1),
                  PointMass("hip", p.m_h, hip), PointMass("swing_thigh", p.m_t, hip + p.b2 * d2),
                  PointMass("swing_shank", p.m_s, knee + p.b1 * d3)]
        return masses, {"stance_foot": ca.SX.zeros(2), "hip": hip, "knee": knee, "swing_foot": knee + p.l_s * d3}

    def build2(q):
        return build3(ca.vertcat(q[0], q[1], 0))

    swing_leg = {"swing_thigh", "swing_shank"}
    knee_spec = [("stance_foot", None, "stance_foot", None), ("hip", swing_leg, "hip", swing_leg)]
    heel_spec = [("swing_foot", None, "stance_foot", None),
                 ("hip", {"stance_shank", "stance_thigh"}, "hip", swing_leg)]
    three = _phase_from_chain(
        "three_link", build3, 3, g, guard=lambda q, qd: q[2], valid=lambda q, qd, x0: qd[2],
        impact_spec=knee_spec, next_build=build2, next_nq=2, relabel=lambda q: q[:2], embed=np.eye(2),
        n_steps=n_steps[0])
    two = _phase_from_chain(
        "two_link", build2, 2, g, guard=_heel_guard, valid=lambda q, qd, x0: ca.fmin(q[1], -q[0]),
        impact_spec=heel_spec, next_build=build3, next_nq=3,
        relabel=lambda q: ca.vertcat(q[0] + q[1], -q[1], 0), embed=np.vstack([np.eye(2), np.zeros((1, 2))]),
        n_steps=n_steps[1])

    def guess(gamma):
        # Hsu Chen's gait at gamma = 0.0504 (slope-normal angles), scaled like gamma^(1/3)
        f = (max(gamma, 1e-4) / 0.05036852) ** (1 / 3)
        return np.array([0.2381 * f, -0.4761 * f, 0.0, -1.1014, 1.0615, 0.0])

    def hsu_chen(z, gamma):
        # [theta_st, theta_thigh, theta_shank] from the vertical, and their rates
        a = (z[0], z[0] + z[1], z[0] + z[1] + z[2])
        r = (z[3], z[3] + z[4], z[3] + z[4] + z[5])
        return (("theta_st", "theta_thigh", "theta_shank", "thetadot_st", "thetadot_thigh", "thetadot_shank"),
                tuple(v - gamma for v in a) + r)

    return HybridWalker("kneed", [three, two],
                        ("theta_st", "hip", "knee", "theta_st_dot", "hip_dot", "knee_dot"), g, l,
                        2 * (p.m_s + p.m_t) + p.m_h, p, guess,
                        lambda gamma: [0.3488 * np.sqrt(9.8 / g * l), 0.2158 * np.sqrt(9.8 / g * l)],
                        publish=hsu_chen,
                        floating_model=lambda: kneed_floating(p.m_h, p.m_t, p.m_s, p.a1, p.b1, p.a2, p.b2))


def simplest_walker(*, n_steps: int = 30) -> HybridWalker:
    """Garcia et al.'s (1998) simplest walking model (``m/M -> 0``, ``g = l = 1``, time in sqrt(l/g)).

    Parameters
    ----------
    n_steps : int, keyword-only
        Runge-Kutta (DOP853) steps per step in the periodic search.

    Returns
    -------
    HybridWalker
        State ``[theta, phi, theta_dot, phi_dot]`` (Garcia's coordinates: rad, rad per unit time).

    Examples
    --------
    >>> w = simplest_walker()
    >>> float(w.phases[0].rhs([0.1, 0.2, 0.0, 0.0], 0.1)[2])  # theta'' = sin(theta - gamma)
    0.0
    """
    x, gam, x0 = ca.SX.sym("x", 4), ca.SX.sym("gamma"), ca.SX.sym("x0", 4)
    th, ph, thd, phd = x[0], x[1], x[2], x[3]
    thdd = ca.sin(th - gam)
    phdd = ca.sin(th - gam) + (thd**2 - ca.cos(th - gam)) * ca.sin(ph)
    rhs = ca.Function("simplest_rhs", [x, gam], [ca.vertcat(thd, phd, thdd, phdd)])
    guard = ca.Function("simplest_guard", [x], [ph - 2 * th])  # rises through 0 at heel strike
    valid = ca.Function("simplest_valid", [x, x0], [ca.fmin(-ph - 0.5 * ca.fabs(x0[1]), -th)])
    c = ca.cos(2 * th)
    impact = ca.Function("simplest_impact", [x, gam], [ca.vertcat(-th, -2 * th, c * thd, c * (1 - c) * thd)])
    hip = _up(th)
    points = ca.Function("simplest_points", [x], [ca.horzcat(ca.SX.zeros(2), hip, hip + _down(th - ph))])
    energy = ca.Function("simplest_energy", [x, gam], [0.5 * thd**2, ca.cos(th - gam)])  # per unit M l^2
    phase = Phase("swing", 2, rhs, guard, valid, impact, points, ("stance_foot", "hip", "swing_foot"), energy,
                  n_steps)

    def guess(gamma, short=False):
        gamma = max(gamma, 1e-5)
        th0 = 0.970956 * gamma ** (1 / 3) - 0.270837 * gamma
        if short:
            return np.array([0.968 * th0, 1.936 * th0, -1.0178 * th0, -(1 - np.cos(1.936 * th0)) * 1.0178 * th0])
        return np.array([th0, 2 * th0, -th0, -(1 - np.cos(2 * th0)) * th0])

    def time_guess(gamma):
        gamma = max(gamma, 1e-5)
        return [3.812092 + 1.579129 * gamma ** (2 / 3) + 0.932019 * gamma ** (4 / 3)]

    # massless legs of length 1, replayed with the compass geometry
    return HybridWalker("simplest", [phase], ("theta", "phi", "theta_dot", "phi_dot"), 1.0, 1.0, float("nan"),
                        None, guess, time_guess, swing_sign=-1, time_unit="sqrt(l/g)", length_unit="l",
                        floating_model=lambda: compass_floating(1e-3, 1.0, 0.5, 0.5),
                        short_guess=lambda gamma: (guess(gamma, short=True), [3.1]))


WALKERS = {"simplest": simplest_walker, "compass": compass_walker, "kneed": kneed_walker}


def garcia_general_eom(M: float = 1.0, m: float = 1e-3, l: float = 1.0, g: float = 1.0) -> EquationsOfMotion:
    """General Lagrangian of Garcia's walker (hip mass ``M``, foot masses ``m``, kg; ``l`` m; ``g`` m/s^2).

    Coordinates ``q = [theta, phi]`` (Garcia's, rad); the slope enters as the free symbol named
    ``"gamma"`` (rad) of ``eom.G``. Its equations are the seed's (5)-(6) once the misprint of (5)
    is corrected (:func:`seed_compass_residuals`); ``m/M -> 0`` gives :func:`simplest_walker`.

    Examples
    --------
    >>> eom = garcia_general_eom(M=2.0, m=0.5, l=1.0, g=9.8)
    >>> float(ca.Function("D", [eom.q], [eom.D])([0.3, 0.0])[0, 0])  # M l^2 at phi = 0
    2.0
    """
    return _garcia(M, m, l, g)[0]


def _garcia(M, m, l, g):
    q, qd, gam = ca.SX.sym("q", 2), ca.SX.sym("qd", 2), ca.SX.sym("gamma")
    th, ph = q[0], q[1]
    hip = l * _up(th)
    masses = [PointMass("hip", M, hip), PointMass("swing_foot", m, hip + l * _down(th - ph))]
    return lagrangian_eom(q, qd, masses, _gravity(g, gam)), gam


def seed_compass_residuals(q, qd, qdd, gamma, *, m_c: float, m: float, l: float, g: float, corrected: bool = True):
    """The seed's compass equations (5) and (6), as printed or corrected (residuals, N m).

    Parameters
    ----------
    q, qd, qdd : sequence of 2 float
        ``[theta, phi]`` (rad), rates (rad/s), accelerations (rad/s^2), Garcia's coordinates.
    gamma : float
        Slope, rad.
    m_c, m : float, keyword-only
        Hip and foot masses, kg.
    l, g : float, keyword-only
        Leg length, m, and gravity, m/s^2.
    corrected : bool, keyword-only
        Use ``-(m_c + m) g l sin(theta - gamma)`` for the last term of (5) instead of the printed
        ``-m_c g sin(theta - gamma)``.

    Returns
    -------
    numpy.ndarray
        (2,) the left-hand sides of (5) and (6).

    Examples
    --------
    >>> r = seed_compass_residuals([0.2, 0.4], [0, 0], [0, 0], 0.0, m_c=1.0, m=0.0, l=1.0, g=1.0)
    >>> bool(abs(r[0] + np.sin(0.2)) < 1e-15)
    True
    """
    th, ph = q
    thd, phd = qd
    thdd, phdd = qdd
    c, s = np.cos(ph), np.sin(ph)
    last = -(m_c + m) * g * l * np.sin(th - gamma) if corrected else -m_c * g * np.sin(th - gamma)
    e5 = (thdd * (m_c * l**2 + 2 * m * l**2 * (1 - c)) - m * l**2 * (1 - c) * phdd
          - m * l**2 * s * (phd**2 - 2 * thd * phd) + m * g * l * np.sin(th - ph - gamma) + last)
    e6 = (m * l**2 * (1 - c) * thdd - m * l**2 * phdd + m * l**2 * thd**2 * s
          + m * g * l * np.sin(th - ph - gamma))
    return np.array([e5, e6])
