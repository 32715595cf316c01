"""Subject models: the seed's 3-link leg, 5-DOF body and 7-link body as URDF.

Every model stands in the ISB frame (X forward, Y up, Z to the subject's right). All joints rotate
about +Z, counter-clockwise positive when viewed from the right side, so that:

- ``hip_*`` positive is hip flexion (the thigh swings forward relative to the HAT);
- ``knee_*`` positive is knee *extension*: clinical knee flexion is ``-q_knee``;
- ``ankle_*`` positive is dorsiflexion (0 with the sole at right angles to the shank).

The root is a planar joint (``root``: X, Y translation and rotation about Z), at the hip joint
centre for ``leg3`` and at the mid-hip point (the HAT's origin) for ``body5`` and ``body7``. Its
configuration in Pinocchio is ``[x, y, cos(theta), sin(theta)]``, with ``theta`` the absolute
angle of the root segment: 0 when standing upright.

Each link's origin is at its proximal joint. Thigh and shank hang along -Y, the HAT rises along +Y,
the foot's sole lies along +X, ``ankle_height`` below the ankle.

Named frames (massless links fixed to a segment), with ``s`` the side ``r`` or ``l``:
``hjc_s``, ``kjc_s``, ``ajc_s`` (hip, knee, ankle joint centres), ``heel_s``, ``toe_s`` (sole
level at the heel and the toe tip), ``mth_s`` (metatarsal heads, 0.70 of the foot length from the
heel: the median of Winter's MT5 marker in Table A.1), ``sole_s`` (on the sole under the ankle),
``<link>_com`` (each segment's CoM), and on the HAT ``sjc`` (shoulder level) and ``vertex``.
``body5`` has no feet: its legs end at ``ajc_s``, the point where it touches the ground.

Joint limits are normal adult ranges of motion (AAOS 1965 via Soucie et al. 2011, Haemophilia
17:500-507): hip 30 deg extension to 120 deg flexion, knee 5 deg hyperextension to 140 deg flexion,
ankle 50 deg plantarflexion to 20 deg dorsiflexion.
"""

from __future__ import annotations

import math

from gaitdyn.anthropometry.scaling import Segment, SubjectParameters
from gaitdyn.errors import ModelError
from gaitdyn.models.urdf import UrdfBuilder

#: Joint ranges (rad) in gaitdyn's joint-angle convention (see the module docstring).
JOINT_LIMITS = {
    "hip": (math.radians(-30.0), math.radians(120.0)),
    "knee": (math.radians(-140.0), math.radians(5.0)),
    "ankle": (math.radians(-50.0), math.radians(20.0)),
}

#: Metatarsal heads as a fraction of foot length from the heel (Winter 2009 Table A.1, MT5 marker).
MTH_FRACTION = 0.70

SIDE_RGBA = {"r": (0.85, 0.35, 0.30, 1.0), "l": (0.30, 0.45, 0.85, 1.0)}
HAT_RGBA = (0.75, 0.75, 0.72, 1.0)
_HALF_PI = math.pi / 2


def _segments(params) -> dict[str, Segment]:
    segs = params.segments if isinstance(params, SubjectParameters) else dict(params)
    missing = {"thigh", "shank"} - set(segs)
    if missing:
        raise ModelError(f"segment parameters lack {', '.join(sorted(missing))}")
    for seg in segs.values():
        if not (seg.mass > 0 and seg.length > 0 and all(i >= 0 for i in seg.inertia)):
            raise ModelError(f"segment {seg.name}: mass and length must be > 0 and inertia >= 0")
    return segs


def _limb(b: UrdfBuilder, name: str, seg: Segment, rgba):
    """A thigh or shank link hanging along -Y from its proximal joint."""
    b.link(name, mass=seg.mass, com=(0.0, -seg.com, 0.0), inertia=seg.inertia)
    radius = (0.13 if name.startswith("thigh") else 0.09) * seg.length
    b.visual(name, "cylinder", (radius, seg.length), xyz=(0.0, -seg.length / 2, 0.0),
             rpy=(_HALF_PI, 0.0, 0.0), rgba=rgba)
    b.frame(f"{name}_com", name, (0.0, -seg.com, 0.0))


def _foot(b: UrdfBuilder, side: str, seg: Segment):
    name = f"foot_{side}"
    xa = seg.ankle_from_heel if seg.ankle_from_heel is not None else 0.0
    ha = seg.ankle_height if seg.ankle_height is not None else 0.0
    com = (seg.com - xa, -ha, 0.0)
    b.link(name, mass=seg.mass, com=com, inertia=seg.inertia)
    height = max(ha, 0.02 * seg.length)
    b.visual(name, "box", (seg.length, height, 0.35 * seg.length),
             xyz=(seg.length / 2 - xa, -ha + height / 2, 0.0), rgba=SIDE_RGBA[side])
    b.frame(f"{name}_com", name, com)
    b.frame(f"heel_{side}", name, (-xa, -ha, 0.0))
    b.frame(f"toe_{side}", name, (seg.length - xa, -ha, 0.0))
    b.frame(f"mth_{side}", name, (MTH_FRACTION * seg.length - xa, -ha, 0.0))
    b.frame(f"sole_{side}", name, (0.0, -ha, 0.0))


def _leg(b: UrdfBuilder, segs, side: str, parent: str | None, hip_xyz, with_foot: bool):
    thigh, shank = segs["thigh"], segs["shank"]
    rgba = SIDE_RGBA[side]
    _limb(b, f"thigh_{side}", thigh, rgba)
    if parent is not None:
        b.joint(f"hip_{side}", "revolute", parent, f"thigh_{side}", xyz=hip_xyz, limits=JOINT_LIMITS["hip"])
        b.frame(f"hjc_{side}", parent, hip_xyz)
    else:
        b.frame(f"hjc_{side}", f"thigh_{side}", (0.0, 0.0, 0.0))
    _limb(b, f"shank_{side}", shank, rgba)
    b.joint(f"knee_{side}", "revolute", f"thigh_{side}", f"shank_{side}", xyz=(0.0, -thigh.length, 0.0),
            limits=JOINT_LIMITS["knee"])
    b.frame(f"kjc_{side}", f"thigh_{side}", (0.0, -thigh.length, 0.0))
    b.frame(f"ajc_{side}", f"shank_{side}", (0.0, -shank.length, 0.0))
    if with_foot:
        if "foot" not in segs:
            raise ModelError("segment parameters lack foot")
        _foot(b, side, segs["foot"])
        b.joint(f"ankle_{side}", "revolute", f"shank_{side}", f"foot_{side}", xyz=(0.0, -shank.length, 0.0),
                limits=JOINT_LIMITS["ankle"])


def _hat(b: UrdfBuilder, seg: Segment):
    b.link("hat", mass=seg.mass, com=(0.0, seg.com, 0.0), inertia=seg.inertia)
    L = seg.length
    b.visual("hat", "box", (0.22 * L, 0.72 * L, 0.38 * L), xyz=(0.0, 0.36 * L, 0.0), rgba=HAT_RGBA)
    b.visual("hat", "sphere", (0.11 * L,), xyz=(0.0, 0.87 * L, 0.0), rgba=HAT_RGBA)
    b.frame("hat_com", "hat", (0.0, seg.com, 0.0))
    b.frame("sjc", "hat", (0.0, 0.72 * L, 0.0))
    b.frame("vertex", "hat", (0.0, L, 0.0))


def leg3(params, *, side: str = "r", name: str = "leg3") -> str:
    """The seed's 3-link leg (thigh, shank, foot) with a planar floating base at the hip.

    Parameters
    ----------
    params : SubjectParameters or mapping of str to Segment
        Needs ``thigh``, ``shank`` and ``foot``.
    side : {"r", "l"}
        Suffix of the link, joint and frame names.

    Returns
    -------
    str
        The URDF document.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> xml = leg3(segment_parameters(1.741, 73.0))
    >>> 'name="knee_r"' in xml
    True
    """
    segs = _segments(params)
    b = UrdfBuilder(name)
    b.link("world")
    _leg(b, segs, side, None, None, with_foot=True)
    b.joint("root", "planar", "world", f"thigh_{side}")
    return b.to_xml()


def _body(params, name: str, with_feet: bool) -> str:
    segs = _segments(params)
    if "hat" not in segs:
        raise ModelError("segment parameters lack hat")
    half = params.hip_half_width if isinstance(params, SubjectParameters) else 0.0
    b = UrdfBuilder(name)
    b.link("world")
    _hat(b, segs["hat"])
    b.joint("root", "planar", "world", "hat")
    for side, z in (("r", half), ("l", -half)):
        _leg(b, segs, side, "hat", (0.0, 0.0, z), with_foot=with_feet)
    return b.to_xml()


def body5(params, *, name: str = "body5") -> str:
    """The seed's 5-DOF body: HAT and two thigh-shank legs, no feet, planar base at the pelvis.

    Its total mass is the body mass less the two feet (the seed's 5-DOF model has none).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> 'name="ankle_r"' in body5(segment_parameters(1.741, 73.0))
    False
    """
    return _body(params, name, with_feet=False)


def body7(params, *, name: str = "body7") -> str:
    """The seed's 7-link body: HAT and two thigh-shank-foot legs, planar base at the pelvis.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> xml = body7(segment_parameters(1.735, 61.9, "female"))
    >>> xml.count('type="revolute"')
    6
    """
    return _body(params, name, with_feet=True)
