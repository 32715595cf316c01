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


def parse_untrusted_xml(text: str, what: str, error=ModelError) -> ET.Element:
    """Parse XML that may not declare a DOCTYPE or ENTITY (no external entities, no expansion bombs).

    ``what`` names the document in the messages; ``error`` is the exception raised.

    Examples
    --------
    >>> parse_untrusted_xml("<a><b/></a>", "settings").tag
    'a'
    """
    if _DECL.search(text):
        raise error(f"{what} refused: it declares a DOCTYPE or ENTITY (external entities are not allowed)")
    try:
        return ET.fromstring(text)
    except ET.ParseError as exc:
        raise error(f"{what} is not well-formed XML: {exc}") from exc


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
    root = parse_untrusted_xml(text, "URDF")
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
