"""The replay's scene commands, without a browser: what is drawn, where, and how it is animated."""

import math

import numpy as np
import pytest
import umsgpack

from gaitdyn.errors import InputShapeError, ModelError
from gaitdyn.models import compass_floating, load
from gaitdyn.passive import compass_walker, find_gait
from gaitdyn.passive.replay import walk as passive_walk
from gaitdyn.trajectory import Trajectory
from gaitdyn.viz.replay import html
from gaitdyn.viz.scene import build_scene


def _decoded(scene):
    return [umsgpack.unpackb(c) for c in scene.commands]


def _objects(scene):
    return {c["path"]: c["object"] for c in _decoded(scene) if c["type"] == "set_object"}


def _animation(scene):
    (anim,) = [c for c in _decoded(scene) if c["type"] == "set_animation"]
    return anim


def _f32(ext):
    return np.frombuffer(ext.data, dtype="<f4")


@pytest.fixture(scope="module")
def walk(synthetic_trial):
    """The first second (101 samples at 100 Hz) of the synthetic trial's true motion."""
    t = synthetic_trial.trajectory()
    return Trajectory(t.urdf, t.time[:101], t.q[:101], forces={k: f[:101] for k, f in t.forces.items()},
                      cops={k: c[:101] for k, c in t.cops.items()})


@pytest.mark.parametrize("meshes, kind", [("human", "BufferGeometry"), ("plain", None)])
def test_one_mesh_per_visual_geometry(walk, meshes, kind):
    _, _, visual = load(walk.urdf)
    scene = build_scene(walk, meshes=meshes)
    objects = _objects(scene)
    model_objects = {p: o for p, o in objects.items() if p.startswith("/meshcat/gaitdyn/model/")}
    assert len(model_objects) == len(visual.geometryObjects)
    types = {o["geometries"][0]["type"] for o in model_objects.values()}
    if kind:
        assert types == {kind}
    else:
        assert types == {"BoxGeometry", "CylinderGeometry", "SphereGeometry"}


def test_human_mesh_fits_the_segment(walk):
    """The thigh mesh spans the thigh's length (scale baked into the vertices, not the pose)."""
    model, _, _ = load(walk.urdf)
    thigh = model.jointPlacements[model.getJointId("knee_r")].translation[1]  # -length
    scene = build_scene(walk)
    geom = _objects(scene)["/meshcat/gaitdyn/model/hip_r/thigh_r_0"]["geometries"][0]
    v = _f32(geom["data"]["attributes"]["position"]["array"]).reshape(-1, 3)
    # node frame: the URDF cylinder's placement (axis along local Z), half-way down the thigh
    assert np.ptp(v[:, 2]) == pytest.approx(-thigh, rel=1e-5)
    assert abs(v[:, 2].min() + v[:, 2].max()) < 1e-5


def test_animation_real_speed_looping_pose_only_on_joints(walk):
    scene = build_scene(walk)
    anim = _animation(scene)
    assert anim["options"]["play"] is True and anim["options"]["repetitions"] == math.inf
    by_path = {a["path"]: a["clip"] for a in anim["animations"]}
    for joint, path in scene.joint_paths.items():
        clip = by_path["/" + "/".join(path)]
        assert clip["fps"] == 1.0, joint  # key times are seconds
        names = [t["name"] for t in clip["tracks"]]
        assert names == [".position", ".quaternion"]
        times = _f32(clip["tracks"][0]["times"])
        np.testing.assert_allclose(times, walk.time - walk.time[0], atol=1e-6)
    assert scene.duration == pytest.approx(1.0)


def test_grf_arrows_hidden_when_unloaded(walk):
    scene = build_scene(walk)
    clip = {a["path"]: a["clip"] for a in _animation(scene)["animations"]}["/meshcat/gaitdyn/grf/sole_r/shaft"]
    scale = _f32(clip["tracks"][2]["values"]).reshape(-1, 3)
    unloaded = np.isnan(walk.forces["sole_r"][:, 1])
    assert unloaded.any() and (~unloaded).any()
    assert np.all(scale[unloaded] < 1e-5)
    model, _, _ = load(walk.urdf)
    weight = sum(i.mass for i in model.inertias) * 9.80665
    length = np.linalg.norm(walk.forces["sole_r"][~unloaded], axis=1) * 0.8 / weight
    np.testing.assert_allclose(scale[~unloaded, 1], length, rtol=1e-5)


def test_ground_tilted_by_slope():
    scene = build_scene(passive_walk(find_gait(compass_walker(), 0.1), 1))
    (tf,) = [c for c in _decoded(scene) if c["type"] == "set_transform" and c["path"] == "/meshcat/gaitdyn/ground"]
    m = np.array(tf["matrix"]).reshape(4, 4).T
    # +X of the ground slab points downhill: rotated by -slope about Z
    np.testing.assert_allclose(m[:3, 0], [math.cos(0.1), -math.sin(0.1), 0.0], atol=1e-12)


def test_float32_inputs_and_passive_floating_walker():
    """q in float32 (meshcat's helpers fail on those under numpy 2) and the floating compass."""
    n = 30
    t = np.linspace(0, 0.6, n, dtype=np.float32)
    q = np.zeros((n, 5), dtype=np.float32)
    q[:, 0] = 0.5 * t
    q[:, 1] = 1.0
    q[:, 2], q[:, 3] = np.cos(0.2), np.sin(0.2)
    q[:, 4] = -0.4
    traj = Trajectory(compass_floating(), t, q, slope=0.05)
    scene = build_scene(traj)
    assert len(scene.geometry_paths) == 3
    assert "<html>" in html(scene)


def test_bad_inputs(walk):
    with pytest.raises(InputShapeError, match="nq"):
        build_scene(Trajectory(walk.urdf, walk.time, walk.q[:, :4]))
    with pytest.raises(ModelError, match="not in model"):
        build_scene(Trajectory(walk.urdf, walk.time, walk.q, forces={"nowhere": walk.forces["sole_r"]}))
    with pytest.raises(ModelError, match="meshes"):
        build_scene(walk, meshes="fancy")
