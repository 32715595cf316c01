"""A small URDF writer: links with inertia and visuals, joints, and massless marker frames.

Numbers are written with ``repr`` (17 significant digits) so that a model read back from its URDF
has the builder's masses and inertias to the last bit.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence


def _num(x: float) -> str:
    return repr(float(x))


def _vec(v: Sequence[float]) -> str:
    return " ".join(_num(x) for x in v)


class UrdfBuilder:
    """Accumulates links and joints of one robot and writes its URDF text.

    Examples
    --------
    >>> b = UrdfBuilder("demo")
    >>> b.link("world")
    >>> b.link("bar", mass=1.0, com=(0, -0.5, 0), inertia=(0.1, 0.0, 0.1))
    >>> b.joint("swing", "revolute", "world", "bar", limits=(-1.0, 1.0))
    >>> "<joint name=\\"swing\\" type=\\"revolute\\">" in b.to_xml()
    True
    """

    def __init__(self, name: str):
        self.root = ET.Element("robot", name=name)
        self._links: dict[str, ET.Element] = {}
        self.materials: set[str] = set()

    def link(self, name: str, *, mass: float | None = None, com=(0.0, 0.0, 0.0), inertia=(0.0, 0.0, 0.0)):
        """Add a link; with ``mass`` it gets an ``<inertial>`` (principal inertia about the CoM)."""
        el = ET.SubElement(self.root, "link", name=name)
        if mass is not None:
            inert = ET.SubElement(el, "inertial")
            ET.SubElement(inert, "origin", xyz=_vec(com), rpy="0 0 0")
            ET.SubElement(inert, "mass", value=_num(mass))
            ixx, iyy, izz = inertia
            ET.SubElement(inert, "inertia", ixx=_num(ixx), ixy="0", ixz="0", iyy=_num(iyy), iyz="0",
                          izz=_num(izz))
        self._links[name] = el

    def visual(self, link: str, shape: str, size: Sequence[float], *, xyz=(0, 0, 0), rpy=(0, 0, 0),
               rgba=(0.7, 0.7, 0.75, 1.0)):
        """Add a visual to ``link``: ``box`` (size x, y, z), ``cylinder`` (radius, length, along
        the local Z axis) or ``sphere`` (radius)."""
        vis = ET.SubElement(self._links[link], "visual")
        ET.SubElement(vis, "origin", xyz=_vec(xyz), rpy=_vec(rpy))
        geom = ET.SubElement(vis, "geometry")
        if shape == "box":
            ET.SubElement(geom, "box", size=_vec(size))
        elif shape == "cylinder":
            ET.SubElement(geom, "cylinder", radius=_num(size[0]), length=_num(size[1]))
        elif shape == "sphere":
            ET.SubElement(geom, "sphere", radius=_num(size[0]))
        else:
            raise ValueError(f"unknown visual shape {shape!r}")
        mat = ET.SubElement(vis, "material", name="c" + "_".join(f"{int(255 * c)}" for c in rgba))
        ET.SubElement(mat, "color", rgba=_vec(rgba))

    def joint(self, name: str, kind: str, parent: str, child: str, *, xyz=(0.0, 0.0, 0.0),
              axis=(0.0, 0.0, 1.0), limits: tuple[float, float] | None = None):
        """Add a joint. ``kind`` is ``revolute``, ``planar`` (XY plane, normal ``axis``) or ``fixed``."""
        el = ET.SubElement(self.root, "joint", name=name, type=kind)
        ET.SubElement(el, "parent", link=parent)
        ET.SubElement(el, "child", link=child)
        ET.SubElement(el, "origin", xyz=_vec(xyz), rpy="0 0 0")
        if kind != "fixed":
            ET.SubElement(el, "axis", xyz=_vec(axis))
        if kind == "revolute":
            lo, hi = limits if limits is not None else (-3.14159, 3.14159)
            ET.SubElement(el, "limit", lower=_num(lo), upper=_num(hi), effort="1000", velocity="30")

    def frame(self, name: str, parent: str, xyz: Sequence[float]):
        """A massless marker/contact frame: a link fixed to ``parent`` at ``xyz``."""
        self.link(name)
        self.joint(f"{name}_fixed", "fixed", parent, name, xyz=xyz)

    def to_xml(self) -> str:
        """The URDF document as a string (with an XML declaration)."""
        ET.indent(self.root, space="  ")
        return '<?xml version="1.0"?>\n' + ET.tostring(self.root, encoding="unicode") + "\n"
