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


class LoadedModel(NamedTuple):
    """What :func:`load` returns: Pinocchio's model, a data workspace and the visual geometry."""

    model: pin.Model
    data: pin.Data
    visual_model: pin.GeometryModel


def _urdf_text(urdf: str | os.PathLike) -> str:
    text = str(urdf)
    if text.lstrip().startswith("<"):
        return text
    path = Path(urdf)
    if not path.is_file():
        raise ModelError(f"URDF file {path} does not exist")
    return path.read_text()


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
    text = check_urdf_text(_urdf_text(urdf))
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

    text = check_urdf_text(_urdf_text(urdf))
    with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
        fh.write(text)
    try:
        return yourdfpy.URDF.load(fh.name, load_meshes=False, build_scene_graph=False,
                                  load_collision_meshes=False)
    finally:
        os.unlink(fh.name)
