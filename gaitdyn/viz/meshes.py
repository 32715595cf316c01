"""Human segment meshes from example-robot-data's ``human_description``, fitted to gaitdyn's shapes.

gaitdyn's subject models (:func:`~gaitdyn.models.body7` and friends) draw each segment as a plain
shape sized from the subject's segment lengths (a cylinder per thigh and shank, a box per foot, a
box and a sphere for the HAT). For the replay each of those shapes can be swapped for the matching
part of the Gepetto human model shipped with example-robot-data (BSD-2-Clause): the trunk (pelvis,
abdomen and thorax meshes merged), the head (head and neck), the thigh, the shank (shank and knee)
and the foot. The mesh is stretched, axis by axis, so that its bounding box is the plain shape's
bounding box: the subject's segment lengths set the size, and there is still exactly one mesh per
visual geometry of the URDF.

The human model stands in the same frame as gaitdyn's (X forward, Y up, Z to the right), so no
rotation is needed. The HAT segment's mass and inertia include the arms (Winter's head-arms-trunk),
so the trunk mesh carries them: both arms of the human model, hanging at the shoulders in its
standing pose, stretched by the same map as the trunk (:func:`fitted_part`), so they keep their
place at the shoulders and their length relative to the trunk.

Examples
--------
>>> import numpy as np
>>> v, f = human_part("thigh", "r")
>>> v.shape[1], f.shape[1]
(3, 3)
>>> lo, hi = np.array([-0.05, -0.4, -0.05]), np.array([0.05, 0.0, 0.05])
>>> fitted = fit_to_box(v, lo, hi)
>>> bool(np.allclose(fitted.min(axis=0), lo) and np.allclose(fitted.max(axis=0), hi))
True
>>> v, f = fitted_part("trunk", "r", [-0.1, 0.0, -0.15], [0.1, 0.6, 0.15])
>>> bool(v[:, 2].max() > 0.15 and v[:, 1].max() <= 0.6 + 1e-9)   # the arms hang outside the trunk
True
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import numpy as np

#: Parts of the human model, by the visual geometries of ``human.urdf`` they merge (``{s}`` is the
#: side, ``left`` or ``right``).
HUMAN_PARTS = {
    "trunk": ("middle_pelvis_0", "middle_abdomen_0", "middle_thorax_0"),
    "head": ("middle_head_0", "middle_head_1"),
    "thigh": ("{s}_upperleg_0",),
    "shank": ("{s}_lowerleg_0", "{s}_lowerleg_1"),
    "foot": ("{s}_foot_0",),
    "arms": tuple(f"{s}_{piece}" for s in ("left", "right")
                  for piece in ("upperarm_0", "upperarm_1", "lowerarm_0", "lowerarm_1", "hand_0")),
}

#: Parts drawn in the same mesh as another, under that part's stretch: the arms with the trunk.
ATTACHED = {"trunk": ("arms",)}

# (link-name pattern, geometry type) of a gaitdyn subject model -> human part.
_GAITDYN_VISUALS = (
    (re.compile(r"^hat$"), "Box", "trunk"),
    (re.compile(r"^hat$"), "Sphere", "head"),
    (re.compile(r"^thigh_([rl])$"), "Cylinder", "thigh"),
    (re.compile(r"^shank_([rl])$"), "Cylinder", "shank"),
    (re.compile(r"^foot_([rl])$"), "Box", "foot"),
)


def human_description_dir() -> Path | None:
    """Folder of example-robot-data's ``human_description`` (None when it is not installed).

    Examples
    --------
    >>> (human_description_dir() / "robots" / "human.urdf").is_file()
    True
    """
    candidates = []
    try:  # the Python module, when the installed wheel has one
        import example_robot_data  # type: ignore[import-not-found]

        candidates.append(Path(example_robot_data.getModelPath("human_description/robots/human.urdf")))
    except Exception:  # noqa: BLE001 - absent module or a path it cannot resolve
        pass
    import sys

    import pinocchio as pin

    # The cmeel wheels install their data under site-packages/cmeel.prefix/share.
    for parent in (*Path(pin.__file__).resolve().parents, Path(sys.prefix)):
        candidates.append(parent / "share" / "example-robot-data" / "robots")
        candidates.append(parent / "cmeel.prefix" / "share" / "example-robot-data" / "robots")
    for base in candidates:
        folder = base / "human_description" if base.name != "human_description" else base
        if (folder / "robots" / "human.urdf").is_file():
            return folder
    return None


def human_part_for(link: str, geometry_type: str) -> tuple[str, str] | None:
    """The human part ``(part, side)`` that replaces a gaitdyn visual, or None.

    Examples
    --------
    >>> human_part_for("thigh_l", "Cylinder")
    ('thigh', 'l')
    >>> human_part_for("stance_leg", "Cylinder") is None
    True
    """
    for pattern, gtype, part in _GAITDYN_VISUALS:
        match = pattern.match(link)
        if match and gtype == geometry_type:
            return part, (match.group(1) if match.groups() else "r")
    return None


@cache
def _human_neutral():
    import pinocchio as pin

    folder = human_description_dir()
    if folder is None:
        return None
    urdf = str(folder / "robots" / "human.urdf")
    model = pin.buildModelFromUrdf(urdf)
    visual = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.VISUAL,
                                   package_dirs=[str(folder.parent.parent.parent)])
    data = model.createData()
    gdata = visual.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    pin.updateGeometryPlacements(model, data, visual, gdata)
    return {g.name: (g.meshPath, np.array(g.meshScale, float), gdata.oMg[i].homogeneous.copy())
            for i, g in enumerate(visual.geometryObjects)}


@cache
def human_part(part: str, side: str = "r") -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) and faces (m, 3) of one human part, in the human model's standing frame.

    Raises
    ------
    FileNotFoundError
        When example-robot-data's ``human_description`` is not installed.
    """
    import trimesh

    neutral = _human_neutral()
    if neutral is None:
        raise FileNotFoundError("example-robot-data's human_description is not installed")
    vertices, faces, offset = [], [], 0
    for name in HUMAN_PARTS[part]:
        mesh_path, scale, placement = neutral[name.format(s="right" if side == "r" else "left")]
        mesh = trimesh.load(mesh_path, process=True)
        v = np.asarray(mesh.vertices, float) * scale
        vertices.append(v @ placement[:3, :3].T + placement[:3, 3])
        faces.append(np.asarray(mesh.faces, np.int64) + offset)
        offset += len(v)
    v, f = np.vstack(vertices), np.vstack(faces)
    v.setflags(write=False)
    f.setflags(write=False)
    return v, f


def _box_map(vertices: np.ndarray, lo, hi):
    """The axis-by-axis stretch ``v -> lo + (v - vlo) * scale`` that brings ``vertices``' box to ``[lo, hi]``."""
    vertices = np.asarray(vertices, float)
    vlo, vhi = vertices.min(axis=0), vertices.max(axis=0)
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    scale = (hi - lo) / np.where(vhi > vlo, vhi - vlo, 1.0)
    return lambda v: lo + (np.asarray(v, float) - vlo) * scale


def fit_to_box(vertices: np.ndarray, lo, hi) -> np.ndarray:
    """Stretch ``vertices`` axis by axis so that their bounding box is ``[lo, hi]``."""
    return _box_map(vertices, lo, hi)(vertices)


def fitted_part(part: str, side: str, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """One human part fitted to the box ``[lo, hi]``, with the parts :data:`ATTACHED` to it, as one mesh.

    The part's own vertices fill the box exactly; attached parts (the arms of the trunk) follow the
    same stretch, so they stay where they were relative to it (and may reach out of the box).

    Returns
    -------
    vertices : ndarray (n, 3)
        In the frame of ``lo`` and ``hi``, m.
    faces : ndarray (m, 3)
        Vertex indices, int.

    Raises
    ------
    FileNotFoundError
        When example-robot-data's ``human_description`` is not installed.
    """
    vertices, faces = human_part(part, side)
    stretch = _box_map(vertices, lo, hi)
    all_v, all_f, offset = [stretch(vertices)], [faces], len(vertices)
    for extra in ATTACHED.get(part, ()):
        v, f = human_part(extra, side)
        all_v.append(stretch(v))
        all_f.append(f + offset)
        offset += len(v)
    return np.vstack(all_v), np.vstack(all_f)
