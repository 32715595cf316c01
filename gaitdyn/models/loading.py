"""Load a gaitdyn URDF into Pinocchio (model, data, visual geometry) and into yourdfpy."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import NamedTuple

import pinocchio as pin

from gaitdyn.conventions import GRAVITY_VECTOR
from gaitdyn.errors import ModelError
from gaitdyn.models.safe_xml import check_urdf_text
from gaitdyn.models.urdf_check import check_urdf_model


class LoadedModel(NamedTuple):
    """What :func:`load` returns: Pinocchio's model, a data workspace and the visual geometry."""

    model: pin.Model
    data: pin.Data
    visual_model: pin.GeometryModel


def read_urdf(path: str | os.PathLike) -> str:
    """The text of a URDF file, read as a path and never reinterpreted.

    A byte-order mark is dropped; a missing file, a folder, bytes that are not UTF-8 or content
    that is not XML raise :class:`~gaitdyn.errors.ModelError` naming the file.

    Examples
    --------
    >>> read_urdf("")
    Traceback (most recent call last):
    ...
    gaitdyn.errors.ModelError: no URDF file given (the path is empty)
    """
    if not str(path).strip():
        raise ModelError("no URDF file given (the path is empty)")
    path = Path(path)
    if path.is_dir():
        raise ModelError(f"URDF {path} is a folder, not a file")
    if not path.is_file():
        raise ModelError(f"URDF file {path} does not exist")
    try:
        text = path.read_bytes().decode("utf-8").lstrip("\ufeff")
    except UnicodeDecodeError as exc:
        raise ModelError(f"URDF file {path} is not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise ModelError(f"URDF file {path} cannot be read: {exc.strerror}") from None
    if not text.lstrip().startswith("<"):
        raise ModelError(f"URDF file {path} does not hold XML (it starts with {text.strip()[:20]!r})")
    return text


def _urdf_text(urdf: str | os.PathLike) -> str:
    """URDF text from text (a str starting with ``<``) or a path; checked for safety and physics."""
    text = urdf if isinstance(urdf, str) and urdf.lstrip("\ufeff").lstrip().startswith("<") else read_urdf(urdf)
    text = check_urdf_text(text.lstrip("\ufeff"))
    check_urdf_model(text)
    return text


def load(urdf: str | os.PathLike, *, gravity=GRAVITY_VECTOR) -> LoadedModel:
    """Build Pinocchio's model, data and visual geometry from URDF text or a URDF file.

    Parameters
    ----------
    urdf : str or path-like
        URDF text (starting with ``<``) or the path of a ``.urdf`` file.
    gravity : sequence of 3 float, keyword-only
        Gravity in the world frame, m/s^2 (default :data:`gaitdyn.conventions.GRAVITY_VECTOR`, ISB: Y up).

    Returns
    -------
    LoadedModel
        ``(model, data, visual_model)``.

    Examples
    --------
    >>> from gaitdyn.models import compass
    >>> model, data, visual = load(compass())
    >>> model.nq, len(visual.geometryObjects)
    (2, 3)
    """
    text = _urdf_text(urdf)
    try:
        model = pin.buildModelFromXML(text)
        visual = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
    except (RuntimeError, ValueError) as exc:
        raise ModelError(f"Pinocchio could not read the URDF: {exc}") from exc
    model.gravity.linear[:] = gravity
    return LoadedModel(model, model.createData(), visual)


def load_yourdfpy(urdf: str | os.PathLike):
    """Parse the URDF with yourdfpy (for a second reading of the same file; meshes not loaded).

    Examples
    --------
    >>> from gaitdyn.models import compass
    >>> sorted(load_yourdfpy(compass()).joint_map)[:2]
    ['hip', 'hip_mass_fixed']
    """
    import yourdfpy

    text = _urdf_text(urdf)
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
        fh.write(text)
    try:
        return yourdfpy.URDF.load(fh.name, load_meshes=False, build_scene_graph=False,
                                  load_collision_meshes=False)
    finally:
        os.unlink(fh.name)
