"""Passive walkers as URDF: the compass gait and the kneed walker, with point masses.

The parameter classes are the single source of the walkers' numbers: the URDF builders here and
the CasADi equations of :mod:`gaitdyn.passive` read the same :class:`CompassParams` and
:class:`KneedParams`.

Both walkers are built level, with the stance foot pinned at the world origin by the revolute
joint ``stance_pivot``; a slope is a rotation of gravity (done by :mod:`gaitdyn.passive`). Angles
follow Goswami et al. (1998): each leg's angle is that of the line from its foot to the hip,
measured from the vertical, counter-clockwise about +Z positive (X forward, Y up). So

- ``q[0]`` (``stance_pivot``) is the stance leg's absolute angle ``theta_st``;
- ``q[1]`` (``hip``) is the swing leg relative to the stance leg: ``theta_sw - theta_st``;
- for the kneed walker, ``q[2]`` (``knee``) is the swing shank relative to the swing thigh,
  0 with the knee straight and negative in flexion (the knee locks at 0: the knee strike).

``compass_floating`` and ``kneed_floating`` are the same walkers with a planar floating base at the
hip and two identical full legs (``leg_a``, ``leg_b``; each kneed leg has its knee): a model whose
configuration can show successive steps with the legs swapping roles, for the replay. Their
configuration is ``[x_hip, y_hip, cos, sin, hip_b, (knee_a, knee_b)]`` with the rotation the
absolute angle of leg A (foot -> hip line from the vertical) and ``hip_b`` leg B relative to A.

Point masses have zero rotational inertia: the link inertias are positive semi-definite, not
definite, which Pinocchio's algorithms accept since every mass sits off its joint axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gaitdyn.errors import ModelError
from gaitdyn.models.urdf import UrdfBuilder

_HALF_PI = math.pi / 2


def _check_positive(**values):
    bad = [f"{k}={v!r}" for k, v in values.items() if not (math.isfinite(v) and v > 0)]
    if bad:
        raise ModelError(f"walker parameters must be positive and finite: {', '.join(bad)}")


@dataclass(frozen=True)
class CompassParams:
    """Compass gait (Goswami, Thuilot, Espiau 1998): two rigid legs with point masses.

    Attributes
    ----------
    m : float
        Mass of each leg, kg, a point at ``a`` from the foot (``b`` from the hip).
    m_H : float
        Hip point mass, kg.
    a, b : float
        m; the leg length is ``l = a + b``.
    """

    m: float = 5.0
    m_H: float = 10.0
    a: float = 0.5
    b: float = 0.5

    def __post_init__(self):
        _check_positive(m=self.m, m_H=self.m_H, a=self.a, b=self.b)

    @property
    def l(self) -> float:
        """Leg length, m."""
        return self.a + self.b


@dataclass(frozen=True)
class KneedParams:
    """Kneed walker with point feet (McGeer 1990; parameters of Hsu Chen 2007).

    Attributes
    ----------
    m_h, m_t, m_s : float
        Hip, thigh and shank point masses, kg.
    a1, b1 : float
        Shank mass position: ``a1`` from the foot, ``b1`` from the knee, m.
    a2, b2 : float
        Thigh mass position: ``a2`` from the knee, ``b2`` from the hip, m.
    """

    m_h: float = 0.5
    m_t: float = 0.5
    m_s: float = 0.05
    a1: float = 0.375
    b1: float = 0.125
    a2: float = 0.175
    b2: float = 0.325

    def __post_init__(self):
        _check_positive(m_h=self.m_h, m_t=self.m_t, m_s=self.m_s, a1=self.a1, b1=self.b1, a2=self.a2,
                        b2=self.b2)

    @property
    def l_s(self) -> float:
        """Shank length, m."""
        return self.a1 + self.b1

    @property
    def l_t(self) -> float:
        """Thigh length, m."""
        return self.a2 + self.b2

    @property
    def l(self) -> float:
        """Leg length, m."""
        return self.l_s + self.l_t


def _rod(b: UrdfBuilder, link: str, y0: float, y1: float, rgba):
    b.visual(link, "cylinder", (0.02, abs(y1 - y0)), xyz=(0.0, (y0 + y1) / 2, 0.0), rpy=(_HALF_PI, 0.0, 0.0),
             rgba=rgba)


def _point_mass(b: UrdfBuilder, name: str, parent: str, mass: float, xyz, radius: float, rgba):
    b.link(name, mass=mass)
    b.visual(name, "sphere", (radius,), rgba=rgba)
    b.joint(f"{name}_fixed", "fixed", parent, name, xyz=xyz)


_STANCE_RGBA = (0.85, 0.35, 0.30, 1.0)
_SWING_RGBA = (0.30, 0.45, 0.85, 1.0)
_HIP_RGBA = (0.3, 0.3, 0.3, 1.0)


def compass(m: float = 5.0, m_H: float = 10.0, a: float = 0.5, b: float = 0.5, *, name: str = "compass") -> str:
    """URDF of the compass-gait walker (defaults: Goswami's m=5, m_H=10, a=b=0.5).

    Examples
    --------
    >>> xml = compass()
    >>> xml.count('type="revolute"')
    2
    """
    p = CompassParams(m, m_H, a, b)
    u = UrdfBuilder(name)
    u.link("world")
    u.link("stance_leg", mass=p.m, com=(0.0, p.a, 0.0))
    _rod(u, "stance_leg", 0.0, p.l, _STANCE_RGBA)
    u.joint("stance_pivot", "revolute", "world", "stance_leg", limits=(-_HALF_PI, _HALF_PI))
    _point_mass(u, "hip_mass", "stance_leg", p.m_H, (0.0, p.l, 0.0), 0.06, _HIP_RGBA)
    u.frame("hip_point", "stance_leg", (0.0, p.l, 0.0))
    u.link("swing_leg", mass=p.m, com=(0.0, -p.b, 0.0))
    _rod(u, "swing_leg", 0.0, -p.l, _SWING_RGBA)
    u.joint("hip", "revolute", "stance_leg", "swing_leg", xyz=(0.0, p.l, 0.0), limits=(-math.pi, math.pi))
    u.frame("swing_foot", "swing_leg", (0.0, -p.l, 0.0))
    return u.to_xml()


def kneed(m_h: float = 0.5, m_t: float = 0.5, m_s: float = 0.05, a1: float = 0.375, b1: float = 0.125,
          a2: float = 0.175, b2: float = 0.325, *, name: str = "kneed") -> str:
    """URDF of the kneed walker in its three-link phase (stance leg rigid, swing knee free).

    The stance leg carries its shank mass at ``a1``, its thigh mass at ``l_s + a2`` and the hip
    mass at ``l`` from the foot; the swing thigh its mass ``b2`` below the hip, the swing shank its
    mass ``b1`` below the knee. Defaults: Hsu Chen (2007).

    Examples
    --------
    >>> xml = kneed()
    >>> xml.count('type="revolute"')
    3
    """
    p = KneedParams(m_h, m_t, m_s, a1, b1, a2, b2)
    u = UrdfBuilder(name)
    u.link("world")
    u.link("stance_leg", mass=p.m_s, com=(0.0, p.a1, 0.0))
    _rod(u, "stance_leg", 0.0, p.l, _STANCE_RGBA)
    u.joint("stance_pivot", "revolute", "world", "stance_leg", limits=(-_HALF_PI, _HALF_PI))
    _point_mass(u, "stance_thigh_mass", "stance_leg", p.m_t, (0.0, p.l_s + p.a2, 0.0), 0.04, _STANCE_RGBA)
    _point_mass(u, "hip_mass", "stance_leg", p.m_h, (0.0, p.l, 0.0), 0.05, _HIP_RGBA)
    u.frame("hip_point", "stance_leg", (0.0, p.l, 0.0))
    u.frame("stance_knee", "stance_leg", (0.0, p.l_s, 0.0))
    u.link("swing_thigh", mass=p.m_t, com=(0.0, -p.b2, 0.0))
    _rod(u, "swing_thigh", 0.0, -p.l_t, _SWING_RGBA)
    u.joint("hip", "revolute", "stance_leg", "swing_thigh", xyz=(0.0, p.l, 0.0), limits=(-math.pi, math.pi))
    u.frame("knee_point", "swing_thigh", (0.0, -p.l_t, 0.0))
    u.link("swing_shank", mass=p.m_s, com=(0.0, -p.b1, 0.0))
    _rod(u, "swing_shank", 0.0, -p.l_s, _SWING_RGBA)
    u.joint("knee", "revolute", "swing_thigh", "swing_shank", xyz=(0.0, -p.l_t, 0.0),
            limits=(-math.pi / 2, 0.0))
    u.frame("swing_foot", "swing_shank", (0.0, -p.l_s, 0.0))
    return u.to_xml()


def compass_floating(m: float = 5.0, m_H: float = 10.0, a: float = 0.5, b: float = 0.5, *,
                     name: str = "compass_floating") -> str:
    """The compass walker with a planar base at the hip and legs ``leg_a``, ``leg_b`` (for replay).

    Examples
    --------
    >>> from gaitdyn.models import load
    >>> load(compass_floating()).model.nq
    5
    """
    p = CompassParams(m, m_H, a, b)
    u = UrdfBuilder(name)
    u.link("world")
    u.link("leg_a", mass=p.m, com=(0.0, -p.b, 0.0))
    _rod(u, "leg_a", 0.0, -p.l, _STANCE_RGBA)
    u.joint("root", "planar", "world", "leg_a")
    _point_mass(u, "hip_mass", "leg_a", p.m_H, (0.0, 0.0, 0.0), 0.06, _HIP_RGBA)
    u.frame("foot_a", "leg_a", (0.0, -p.l, 0.0))
    u.link("leg_b", mass=p.m, com=(0.0, -p.b, 0.0))
    _rod(u, "leg_b", 0.0, -p.l, _SWING_RGBA)
    u.joint("hip_b", "revolute", "leg_a", "leg_b", limits=(-math.pi, math.pi))
    u.frame("foot_b", "leg_b", (0.0, -p.l, 0.0))
    return u.to_xml()


def kneed_floating(m_h: float = 0.5, m_t: float = 0.5, m_s: float = 0.05, a1: float = 0.375, b1: float = 0.125,
                   a2: float = 0.175, b2: float = 0.325, *, name: str = "kneed_floating") -> str:
    """The kneed walker with a planar base at the hip and two kneed legs ``a``, ``b`` (for replay).

    Examples
    --------
    >>> from gaitdyn.models import load
    >>> load(kneed_floating()).model.nq
    7
    """
    p = KneedParams(m_h, m_t, m_s, a1, b1, a2, b2)
    u = UrdfBuilder(name)
    u.link("world")
    for leg, rgba in (("a", _STANCE_RGBA), ("b", _SWING_RGBA)):
        thigh = f"thigh_{leg}"
        u.link(thigh, mass=p.m_t, com=(0.0, -p.b2, 0.0))
        _rod(u, thigh, 0.0, -p.l_t, rgba)
        if leg == "a":
            u.joint("root", "planar", "world", thigh)
            _point_mass(u, "hip_mass", thigh, p.m_h, (0.0, 0.0, 0.0), 0.05, _HIP_RGBA)
        else:
            u.joint("hip_b", "revolute", "thigh_a", thigh, limits=(-math.pi, math.pi))
        shank = f"shank_{leg}"
        u.link(shank, mass=p.m_s, com=(0.0, -p.b1, 0.0))
        _rod(u, shank, 0.0, -p.l_s, rgba)
        u.joint(f"knee_{leg}", "revolute", thigh, shank, xyz=(0.0, -p.l_t, 0.0), limits=(-math.pi / 2, 0.0))
        u.frame(f"foot_{leg}", shank, (0.0, -p.l_s, 0.0))
    return u.to_xml()
