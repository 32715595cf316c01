"""Refuse URDF text that could reach outside its folder or expand entities.

URDF files are untrusted input. Before any parser sees one, gaitdyn rejects document type
declarations (``<!DOCTYPE``/``<!ENTITY``: external entities, entity-expansion bombs) and mesh
references that leave the allowed folders (absolute paths, ``..``, ``file://`` or any URL other
than ``package://``).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from gaitdyn.errors import ModelError

_DECL = re.compile(r"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)


def check_urdf_text(text: str) -> str:
    """Return ``text`` unchanged if it is a URDF gaitdyn may parse; raise ``ModelError`` if not.

    Examples
    --------
    >>> check_urdf_text('<robot name="r"><link name="a"/></robot>')[:6]
    '<robot'
    >>> check_urdf_text('<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="&x;"/>')
    Traceback (most recent call last):
    ...
    gaitdyn.errors.ModelError: URDF refused: it declares a DOCTYPE or ENTITY (external entities are not allowed)
    """
    if _DECL.search(text):
        raise ModelError("URDF refused: it declares a DOCTYPE or ENTITY (external entities are not allowed)")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ModelError(f"URDF is not well-formed XML: {exc}") from exc
    if root.tag != "robot":
        raise ModelError(f"URDF root element must be <robot>, got <{root.tag}>")
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        inner = name[len("package://"):] if name.startswith("package://") else name
        if ".." in inner.replace("\\", "/").split("/") or inner.startswith(("/", "\\")) or (
            "://" in inner or re.match(r"^[A-Za-z]:", inner)
        ):
            raise ModelError(f"URDF refused: mesh path {name!r} leaves the allowed folders")
    return text
