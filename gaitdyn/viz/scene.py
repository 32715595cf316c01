"""A trajectory as a meshcat scene: the drawing commands that both the HTML file and the server send.

:func:`build_scene` turns a :class:`~gaitdyn.trajectory.Trajectory` into a :class:`Scene`, the
ordered list of meshcat commands (msgpack-encoded, exactly what meshcat's own server would forward
to a browser) that draws

- every visual geometry of the model's URDF, one three.js mesh each (plain shapes, or for gaitdyn's
  subject models example-robot-data's human meshes fitted to the same shapes, see
  :mod:`gaitdyn.viz.meshes`);
- the ground, tilted by the trajectory's slope;
- the whole-body centre of mass (a sphere; computed with Pinocchio when the trajectory has none);
- a ground-reaction-force arrow per contact frame, starting at the centre of pressure, coloured per
  foot, its shaft ``|F| * force_scale`` long (hidden while the foot is unloaded);

and one animation that plays at real speed and loops.

Scene layout (meshcat paths)::

    /meshcat/gaitdyn                        ISB -> meshcat rotation (the only one: X forward,
                                            Y up, Z right becomes meshcat's Z up), and a shift
                                            centring the path on meshcat's origin
    /meshcat/gaitdyn/model/<joint>          animated: the joint frame's pose
    /meshcat/gaitdyn/model/<joint>/<geom>   fixed: the geometry's placement; holds the mesh
    /meshcat/gaitdyn/ground, /com, /grf/<frame>/shaft, /grf/<frame>/head

Animation keyframes carry the pose of the joint nodes only; the shapes' sizes live in the geometry
(human meshes are stretched in their vertices), and an arrow's length is a ``scale`` track of its
own node, so nothing is lost when a keyframe sets a pose.

Examples
--------
>>> import numpy as np
>>> from gaitdyn.models import compass
>>> from gaitdyn.trajectory import Trajectory
>>> t = np.linspace(0, 1, 51)
>>> traj = Trajectory(compass(), t, np.c_[0.3 * np.cos(2 * np.pi * t), -0.6 * np.cos(2 * np.pi * t)])
>>> scene = build_scene(traj)
>>> sorted(scene.geometry_paths)
['hip_mass_0', 'stance_leg_0', 'swing_leg_0']
>>> round(scene.duration, 3)
1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import umsgpack
from meshcat import geometry as mg
from meshcat.commands import SetObject, SetProperty, SetTransform
from meshcat.path import Path as MeshcatPath

from gaitdyn.conventions import GRAVITY, side_of
from gaitdyn.errors import InputShapeError, ModelError
from gaitdyn.models import load
from gaitdyn.trajectory import Trajectory
from gaitdyn.viz.meshes import fitted_part, human_part_for

#: ISB (X forward, Y up, Z right) to meshcat (Z up): a rotation of +90 deg about X.
ISB_TO_MESHCAT = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])

ROOT = ("meshcat", "gaitdyn")
MODEL = (*ROOT, "model")

#: Arrow colours per foot (RGB): right red, left blue, as the models' legs; walker legs a, b.
FOOT_COLOURS = {"r": (0.80, 0.15, 0.10), "l": (0.10, 0.30, 0.85), "a": (0.80, 0.15, 0.10),
                "b": (0.10, 0.30, 0.85)}
_PALETTE = ((0.1, 0.6, 0.2), (0.6, 0.2, 0.7), (0.9, 0.6, 0.0))
GROUND_RGB = (0.82, 0.80, 0.74)
COM_RGB = (0.95, 0.75, 0.05)

_RX90 = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])  # meshcat Y -> URDF Z
_FLOAT32 = 0x17  # meshcat's msgpack extension code for a Float32Array


@dataclass
class Scene:
    """The drawing commands of a replay and what a test or a page needs to know about them.

    Attributes
    ----------
    commands : list of bytes
        msgpack-encoded meshcat commands, in the order to apply them.
    duration : float
        Length of the animation, s (0 for a single configuration).
    geometry_paths : dict of str to tuple of str
        meshcat path of the node holding each visual geometry's mesh, by Pinocchio geometry name.
    joint_paths : dict of str to tuple of str
        meshcat path of each animated joint node, by joint name.
    meshes : str
        ``"human"`` or ``"plain"``: what was asked for the subject models' segments.
    origin : ndarray (3,)
        Where ISB's origin lies in meshcat's world, m: the root node maps an ISB point ``p`` to
        ``ISB_TO_MESHCAT @ p + origin`` (the shift centres the path for the viewer's camera).
    cycles : list of (str, float, float)
        Gait cycles the page's readout shows as percent: ``(side, start, end)``, side ``"right"`` or
        ``"left"``, times in s from the animation's start.
    follow_path : tuple of str or None
        meshcat path of the node the page's camera follows (the CoM, else the root joint).
    slope : float
        Ground slope, rad (positive downhill in +X): the camera follows down it.
    drawn : dict of str to bool
        What the page's legend lists besides the sides: ``"com"`` (the CoM ball), ``"grf"`` (arrows).
    """

    commands: list[bytes] = field(default_factory=list)
    duration: float = 0.0
    geometry_paths: dict[str, tuple[str, ...]] = field(default_factory=dict)
    joint_paths: dict[str, tuple[str, ...]] = field(default_factory=dict)
    meshes: str = "plain"
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))
    cycles: list[tuple[str, float, float]] = field(default_factory=list)
    follow_path: tuple[str, ...] | None = None
    slope: float = 0.0
    drawn: dict[str, bool] = field(default_factory=dict)

    def add(self, command) -> None:
        """Append a meshcat command object (anything with ``lower()``) or an already lowered dict."""
        lowered = command if isinstance(command, dict) else command.lower()
        self.commands.append(umsgpack.packb(lowered))

    @property
    def nbytes(self) -> int:
        """Total size of the encoded commands, bytes."""
        return sum(len(c) for c in self.commands)


def _colour(rgb) -> int:
    r, g, b = (min(255, max(0, int(round(255 * float(c))))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def _material(rgba) -> mg.MeshPhongMaterial:
    opacity = float(rgba[3]) if len(rgba) > 3 else 1.0
    return mg.MeshPhongMaterial(color=_colour(rgba), opacity=opacity, shininess=20)


def _path(parts) -> MeshcatPath:
    return MeshcatPath(tuple(parts))


def _homogeneous(rotation=None, translation=(0.0, 0.0, 0.0)) -> np.ndarray:
    m = np.eye(4)
    if rotation is not None:
        m[:3, :3] = rotation
    m[:3, 3] = np.asarray(translation, float)
    return m


def _set_transform(scene: Scene, parts, matrix) -> None:
    # float64 throughout: meshcat's helpers choke on float32 under numpy 2.
    scene.add(SetTransform(np.asarray(matrix, dtype=np.float64), _path(parts)))


def _f32(values) -> umsgpack.Ext:
    return umsgpack.Ext(_FLOAT32, np.ascontiguousarray(values, dtype="<f4").tobytes())


def _track(prop: str, kind: str, times, values) -> dict:
    """A three.js keyframe track in the JSON form ``THREE.AnimationClip.parse`` reads."""
    return {"name": f".{prop}", "type": kind, "times": _f32(times), "values": _f32(np.ravel(values))}


def _primitive(geom, placement: np.ndarray):
    """meshcat geometry, local transform and link-frame bounding box of a Pinocchio primitive."""
    kind = type(geom).__name__
    if kind == "Box":
        half = np.array(geom.halfSide, float)
        shape, local = mg.Box((2 * half).tolist()), placement
        corners_half = half
    elif kind == "Cylinder":
        r, h = float(geom.radius), float(geom.halfLength)
        shape, local = mg.Cylinder(2 * h, r), placement @ _RX90
        corners_half = np.array([r, r, h])
    elif kind == "Sphere":
        r = float(geom.radius)
        shape, local = mg.Sphere(r), placement
        corners_half = np.array([r, r, r])
    else:
        raise ModelError(f"the replay draws boxes, cylinders and spheres, not {kind}")
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    corners = (signs * corners_half) @ placement[:3, :3].T + placement[:3, 3]
    return kind, shape, local, corners.min(axis=0), corners.max(axis=0)


def _foot_key(frame: str) -> str | None:
    for key in FOOT_COLOURS:
        if frame.endswith(f"_{key}"):
            return key
    return None


def _quaternions(rotations: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations -> (N, 4) quaternions in three.js order (x, y, z, w), sign-continuous."""
    out = np.array([pin.Quaternion(np.asarray(r, float)).coeffs() for r in rotations])
    for i in range(1, len(out)):  # keep neighbours in the same hemisphere for smooth slerps
        if out[i] @ out[i - 1] < 0:
            out[i] = -out[i]
    return out


def _rotation_y_to(direction: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) turning +Y onto ``direction``."""
    n = np.linalg.norm(direction)
    if not np.isfinite(n) or n == 0:
        return np.array([0.0, 0.0, 0.0, 1.0])
    q = pin.Quaternion.FromTwoVectors(np.array([0.0, 1.0, 0.0]), np.asarray(direction, float) / n)
    return np.array(q.coeffs())


#: Longest and shortest gait cycle :func:`contact_cycles` believes, s (a longer one spans a strike
#: that no plate saw).
CYCLE_RANGE_S = (0.4, 2.5)
_SIDES = {"r": "right", "l": "left"}


def contact_cycles(trajectory: Trajectory) -> list[tuple[str, float, float]]:
    """Gait cycles from the onsets of each foot's contact force: ``(side, start, end)`` in s.

    A cycle runs from one onset of loading (a foot strike: the force turns finite and non-zero after
    a sample without) to the next onset on the same foot; right cycles come first. Only frames
    named for a side (``*_r``, ``*_l``) count, and only cycles lasting :data:`CYCLE_RANGE_S` (a
    longer one hides a strike off the plates). Times are from the trajectory's first sample.

    Examples
    --------
    >>> import numpy as np
    >>> from gaitdyn.models import compass
    >>> t = np.linspace(0, 3, 301)
    >>> f = np.where(((t - 0.1) % 1.2 < 0.7)[:, None], [0.0, 700.0, 0.0], np.nan)
    >>> contact_cycles(Trajectory(compass(), t, np.zeros((301, 2)), forces={"sole_r": f}))
    [('right', 0.1, 1.3), ('right', 1.3, 2.5)]
    """
    times = trajectory.time - trajectory.time[0]
    out = []
    for frame, force in trajectory.forces.items():
        sided = side_of(frame)
        if sided is None:
            continue
        side = _SIDES[sided.code]
        magnitude = np.linalg.norm(np.asarray(force, float), axis=1)
        loaded = np.isfinite(magnitude) & (magnitude > 1e-9)
        onsets = 1 + np.flatnonzero(loaded[1:] & ~loaded[:-1])  # loaded at the start is no strike
        lo, hi = CYCLE_RANGE_S
        out += [(side, round(float(times[a]), 9), round(float(times[b]), 9))
                for a, b in zip(onsets[:-1], onsets[1:], strict=True) if lo <= times[b] - times[a] <= hi]
    return sorted(out, key=lambda c: (c[0] != "right", c[1]))  # the readout prefers the right side


def build_scene(trajectory: Trajectory, /, *, urdf: str | None = None, meshes: str = "human",
                force_scale: float | None = None, com: bool = True, cycles=None) -> Scene:
    """The meshcat commands that replay ``trajectory`` (see the module docstring).

    Parameters
    ----------
    trajectory : Trajectory
        Configurations of one model over time, optionally with contact forces and a slope.
    urdf : str, optional, keyword-only
        URDF text or file to draw instead of the trajectory's own (same configuration space).
    meshes : {"human", "plain"}
        ``"human"`` draws gaitdyn's subject models with example-robot-data's human meshes
        (falling back to plain shapes when they are not installed, and for any other model);
        ``"plain"`` draws the URDF's own boxes, cylinders and spheres.
    force_scale : float, optional
        Arrow length per newton, m/N. Default: body weight draws 0.8 m long.
    com : bool
        Draw the whole-body centre of mass.
    cycles : list of (side, start, end), optional
        Gait cycles for the page's percent readout, times in s from the trajectory's first sample.
        Default: the trajectory's own :attr:`~gaitdyn.trajectory.Trajectory.cycles`, else
        :func:`contact_cycles` of its forces.

    Returns
    -------
    Scene

    Raises
    ------
    InputShapeError
        When ``q`` does not fit the model.
    ModelError
        When a force's frame is not in the model and the trajectory has no CoP for it.
    """
    if meshes not in ("human", "plain"):
        raise ModelError(f"meshes must be 'human' or 'plain', got {meshes!r}")
    model, data, visual = load(urdf if urdf is not None else trajectory.urdf)
    q = trajectory.q
    if q.shape[1] != model.nq:
        raise InputShapeError(f"trajectory q has {q.shape[1]} columns but model {model.name!r} has nq={model.nq}")
    if not np.all(np.isfinite(q)):
        raise InputShapeError("trajectory q holds non-finite values: fill or trim them before the replay")
    n = len(trajectory.time)
    times = trajectory.time - trajectory.time[0]
    scene = Scene(duration=float(times[-1]) if n > 1 else 0.0, meshes=meshes, slope=float(trajectory.slope))
    if cycles is None and trajectory.cycles:
        cycles = [(side.lower(), a - trajectory.time[0], b - trajectory.time[0])
                  for side in sorted(trajectory.cycles, key=lambda s: s.lower() != "right")
                  for a, b in trajectory.cycles[side]]
    scene.cycles = [(str(s), float(a), float(b)) for s, a, b in
                    (contact_cycles(trajectory) if cycles is None else cycles)]

    # Contact points: the trajectory's centre of pressure, else the force's frame on the model.
    frames = {}  # frame -> id, for the forces without a centre of pressure
    for frame in (f for f in trajectory.forces if f not in trajectory.cops):
        if not model.existFrame(frame):
            raise ModelError(f"force frame {frame!r} is not in model {model.name!r} and the trajectory "
                             "gives no centre of pressure for it")
        frames[frame] = model.getFrameId(frame)
    contact_points = {frame: np.empty((n, 3)) if frame in frames else np.asarray(trajectory.cops[frame], float)
                      for frame in trajectory.forces}

    # Kinematics of every sample, in ISB world coordinates (one forward kinematics per sample).
    joints = sorted({g.parentJoint for g in visual.geometryObjects})
    poses = {j: np.empty((n, 4, 4)) for j in joints}
    points = np.empty((n, model.njoints, 3))
    com_path = np.empty((n, 3))
    for k in range(n):
        pin.forwardKinematics(model, data, q[k])
        pin.updateFramePlacements(model, data)
        for j in joints:
            poses[j][k] = data.oMi[j].homogeneous
        points[k] = [data.oMi[j].translation for j in range(model.njoints)]
        for frame, fid in frames.items():
            contact_points[frame][k] = data.oMf[fid].translation
        com_path[k] = pin.centerOfMass(model, data, q[k]) if com and trajectory.com is None else 0.0
    if trajectory.com is not None:
        com_path = np.asarray(trajectory.com, float)

    # Root: the display rotation, and a shift that puts the middle of the path at meshcat's origin
    # (the viewer's orbit controls turn about the origin), and a tidy viewer.
    flat = points.reshape(-1, 3)
    centre = 0.5 * (flat.min(axis=0) + flat.max(axis=0))
    centre[1] = max(0.5 * float(flat[:, 1].max()), 0.3)
    scene.origin = -ISB_TO_MESHCAT @ centre
    _set_transform(scene, ROOT, _homogeneous(ISB_TO_MESHCAT, scene.origin))
    scene.add(SetProperty("visible", False, _path(("Grid",))))
    scene.add(SetProperty("visible", False, _path(("Axes",))))

    # Model geometry: one mesh per visual geometry, on a node per joint.
    for g in visual.geometryObjects:
        joint = model.names[g.parentJoint]
        jpath = (*MODEL, joint)
        gpath = (*jpath, g.name)
        placement = g.placement.homogeneous.copy()
        kind, shape, local, lo, hi = _primitive(g.geometry, placement)
        part = human_part_for(model.frames[g.parentFrame].name, kind) if meshes == "human" else None
        if part is not None:
            try:
                fitted, faces = fitted_part(*part, lo, hi)  # in the joint frame
            except (FileNotFoundError, OSError, ValueError):
                part = None
        if part is not None:
            local = placement
            in_node = (fitted - placement[:3, 3]) @ placement[:3, :3]
            shape = mg.TriangularMeshGeometry(in_node, faces)
        scene.add(SetObject(shape, _material(np.asarray(g.meshColor, float)), _path(gpath)))
        _set_transform(scene, gpath, local)
        scene.geometry_paths[g.name] = gpath
        scene.joint_paths[joint] = jpath

    # Ground: a slab whose top face is the walking surface through the origin, tilted downhill in +X.
    slope = float(trajectory.slope)
    along = np.array([math.cos(slope), -math.sin(slope), 0.0])
    normal = np.array([math.sin(slope), math.cos(slope), 0.0])
    reach = points.reshape(-1, 3) @ along
    lo_x, hi_x = float(reach.min()) - 1.0, float(reach.max()) + 1.0
    thickness = 0.02
    ground_rot = pin.rpy.rpyToMatrix(0.0, 0.0, -slope)
    ground_pos = 0.5 * (lo_x + hi_x) * along - 0.5 * thickness * normal
    scene.add(SetObject(mg.Box([hi_x - lo_x, thickness, 1.2]), _material((*GROUND_RGB, 1.0)),
                        _path((*ROOT, "ground"))))
    _set_transform(scene, (*ROOT, "ground"), _homogeneous(ground_rot, ground_pos))

    animations = []

    def animate(parts, tracks):
        if n > 1:
            animations.append({"path": _path(parts).lower(),
                               "clip": {"fps": 1.0, "name": "default", "tracks": tracks}})

    for j in joints:
        jpath = (*MODEL, model.names[j])
        _set_transform(scene, jpath, poses[j][0])
        animate(jpath, [_track("position", "vector3", times, poses[j][:, :3, 3]),
                        _track("quaternion", "quaternion", times, _quaternions(poses[j][:, :3, :3]))])

    scene.follow_path = (*MODEL, model.names[joints[0]]) if joints else None
    if com:
        cpath = (*ROOT, "com")
        scene.follow_path = cpath
        scene.drawn["com"] = True
        scene.add(SetObject(mg.Sphere(0.035), _material((*COM_RGB, 1.0)), _path(cpath)))
        _set_transform(scene, cpath, _homogeneous(None, com_path[0]))
        animate(cpath, [_track("position", "vector3", times, com_path)])

    # Ground reaction forces.
    total_mass = float(sum(inertia.mass for inertia in model.inertias))
    if force_scale is None:
        force_scale = 0.8 / (total_mass * GRAVITY) if total_mass > 0 else 1e-3
    scene.drawn["grf"] = bool(trajectory.forces)
    for i, (frame, force) in enumerate(trajectory.forces.items()):
        key = _foot_key(frame)
        rgb = FOOT_COLOURS[key] if key else _PALETTE[i % len(_PALETTE)]
        force = np.asarray(force, float)
        cop = contact_points[frame]
        magnitude = np.linalg.norm(force, axis=1)
        shown = np.isfinite(magnitude) & np.isfinite(cop).all(axis=1) & (magnitude > 1e-9)
        length = np.where(shown, np.nan_to_num(magnitude) * force_scale, 0.0)
        quats = np.array([_rotation_y_to(f) if s else [0.0, 0.0, 0.0, 1.0] for f, s in zip(force, shown, strict=True)])
        base = np.where(shown[:, None], np.nan_to_num(cop), 0.0)
        direction = np.where(shown[:, None], np.nan_to_num(force) / np.where(shown, magnitude, 1.0)[:, None], 0.0)
        tip = base + direction * length[:, None]
        tiny = 1e-6
        shaft_scale = np.where(shown[:, None], np.c_[np.ones(n), np.maximum(length, tiny), np.ones(n)], tiny)
        head_scale = np.where(shown[:, None], 1.0, tiny) * np.ones((n, 3))
        fpath = (*ROOT, "grf", frame)
        material = _material((*rgb, 1.0))
        head_len = 0.06
        scene.add(SetObject(mg.Cylinder(1.0, 0.012), material, _path((*fpath, "shaft", "geom"))))
        _set_transform(scene, (*fpath, "shaft", "geom"), _homogeneous(None, (0.0, 0.5, 0.0)))
        scene.add(SetObject(mg.Cylinder(head_len, radiusTop=0.0, radiusBottom=0.03), material,
                            _path((*fpath, "head", "geom"))))
        _set_transform(scene, (*fpath, "head", "geom"), _homogeneous(None, (0.0, 0.5 * head_len, 0.0)))
        for part_name, pos, scale in (("shaft", base, shaft_scale), ("head", tip, head_scale)):
            node = (*fpath, part_name)
            m = _homogeneous(pin.Quaternion(quats[0][3], *quats[0][:3]).toRotationMatrix(), pos[0])
            m[:3, :3] = m[:3, :3] * scale[0]
            _set_transform(scene, node, m)
            animate(node, [_track("position", "vector3", times, pos),
                           _track("quaternion", "quaternion", times, quats),
                           _track("scale", "vector3", times, scale)])

    # Camera: from the subject's right (ISB +Z, meshcat -Y); the page moves it along with follow_path.
    distance = max(2.5, 1.6 * float(np.ptp(flat[:, 1])))
    scene.add(SetProperty("position", [0.0, 0.3, distance], _path(("Cameras", "default", "rotated", "<object>"))))

    if animations:
        scene.add({"type": "set_animation", "path": "", "animations": animations,
                   "options": {"play": True, "repetitions": math.inf, "clampWhenFinished": False}})
    return scene
