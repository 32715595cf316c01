"""Refuse URDF models that no body could have, before Pinocchio builds them.

Pinocchio takes a URDF's numbers as they are: a negative mass gives joint moments of 1e234 N·m, a
NaN mass silently becomes a massless link, and a joint that makes the links a loop crashes the
process. :func:`check_urdf_model` refuses, naming the link or joint:

- a tree that is not one tree: a joint without a parent or child link, a link named by no
  ``<link>``, a link that is the child of two joints, more or fewer than one root, a loop;
- an ``<inertial>`` whose mass is not a finite number in [0, 1e4] kg, whose inertia has a
  non-finite entry, is not positive semi-definite, or breaks the triangle inequality of the
  principal moments (each at most the sum of the other two: true of every real mass
  distribution), or a massless link with a non-zero inertia.

Point masses (a zero inertia with a positive mass, as in the passive walkers) are allowed.

Examples
--------
>>> check_urdf_model('<robot name="r"><link name="a"><inertial><mass value="-1"/>'
...                  '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>')
Traceback (most recent call last):
...
gaitdyn.errors.ModelError: URDF link 'a': mass -1 kg is not a physical mass (finite, 0 to 10000 kg)
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from gaitdyn.errors import ModelError

__all__ = ["check_urdf_model", "MAX_LINK_MASS"]

#: Heaviest link accepted, kg.
MAX_LINK_MASS = 1e4
_REL = 1e-9  # relative tolerance of the inertia checks


def check_urdf_model(text: str) -> None:
    """Raise :class:`~gaitdyn.errors.ModelError` when the URDF's tree or inertias are not physical."""
    root = ET.fromstring(text)
    links = [link.get("name") for link in root.findall("link")]
    _check_tree(root, links)
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is not None:
            _check_inertial(link.get("name"), inertial)


def _check_tree(root, links) -> None:
    known = set(links)
    parent_of = {}
    for joint in root.findall("joint"):
        name = joint.get("name")
        ends = [joint.find(tag) for tag in ("parent", "child")]
        if any(e is None or not e.get("link") for e in ends):
            raise ModelError(f"URDF joint {name!r} lacks a parent or a child link")
        parent, child = (e.get("link") for e in ends)
        for link in (parent, child):
            if link not in known:
                raise ModelError(f"URDF joint {name!r} names link {link!r}, which the file does not define")
        if child in parent_of:
            raise ModelError(f"URDF link {child!r} is the child of two joints ({parent_of[child][1]!r} and {name!r})")
        parent_of[child] = (parent, name)
    roots = [link for link in links if link not in parent_of]
    if len(roots) != 1:
        raise ModelError(f"URDF links form {len(roots)} trees (roots {roots[:5]}), not one; or they make a loop")
    for link in links:  # every link reaches the root within len(links) steps, else a loop
        seen, at = 0, link
        while at in parent_of:
            at, seen = parent_of[at][0], seen + 1
            if seen > len(links):
                raise ModelError(f"URDF joints make a loop through link {link!r}")


def _number(link, element, attr) -> float:
    raw = element.get(attr, "0")
    try:
        return float(raw)
    except ValueError:
        raise ModelError(f"URDF link {link!r}: {element.tag} {attr}={raw!r} is not a number") from None


def _check_inertial(link, inertial) -> None:
    mass_el = inertial.find("mass")
    mass = _number(link, mass_el, "value") if mass_el is not None else 0.0
    if not (math.isfinite(mass) and 0.0 <= mass <= MAX_LINK_MASS):
        raise ModelError(f"URDF link {link!r}: mass {mass:g} kg is not a physical mass (finite, 0 to "
                         f"{MAX_LINK_MASS:g} kg)")
    el = inertial.find("inertia")
    if el is None:
        return
    i = {k: _number(link, el, k) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    if not all(math.isfinite(v) for v in i.values()):
        raise ModelError(f"URDF link {link!r}: the inertia has a non-finite entry")
    tensor = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]])
    scale = max(np.abs(tensor).max(), 1e-300)
    if mass == 0.0 and np.abs(tensor).max() > 0:
        raise ModelError(f"URDF link {link!r}: a massless link with a non-zero inertia")
    principal = np.linalg.eigvalsh(tensor)
    if principal[0] < -_REL * scale:
        raise ModelError(f"URDF link {link!r}: the inertia is not positive semi-definite (principal moments "
                         f"{', '.join(f'{p:.4g}' for p in principal)} kg·m²)")
    if principal[2] > principal[0] + principal[1] + _REL * scale:
        raise ModelError(f"URDF link {link!r}: the principal moments {', '.join(f'{p:.4g}' for p in principal)} "
                         "kg·m² break the triangle inequality (each at most the sum of the other two)")
