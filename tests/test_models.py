"""URDF builders: masses, inertias, CRBA, a second URDF reader, standing CoM, reference files."""

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.cli import main
from gaitdyn.errors import ModelError
from gaitdyn.models import (
    body5,
    body7,
    compass,
    compass_floating,
    kneed,
    kneed_floating,
    leg3,
    load,
    load_yourdfpy,
)
from gaitdyn.models.reference import reference_urdfs

ROOT = Path(__file__).resolve().parents[1]
SUBJECTS = [(1.741, 73.0, "male", "de_leva"), (1.735, 61.9, "female", "de_leva"), (1.80, 80.0, "male", "dempster")]


def _all_urdfs():
    out = {}
    for h, m, sex, table in SUBJECTS:
        p = segment_parameters(h, m, sex, table)
        for b in (leg3, body5, body7):
            out[f"{b.__name__}-{sex}-{table}"] = b(p)
    out.update(compass=compass(), kneed=kneed(), compass_floating=compass_floating(), kneed_floating=kneed_floating())
    return out


URDFS = _all_urdfs()
HUMAN = [k for k in URDFS if "-" in k]


def random_q(model, rng):
    """Random configuration: joint angles inside the limits, a random planar root pose."""
    q = np.empty(model.nq)
    for j in range(1, model.njoints):
        idx, jm = model.idx_qs[j], model.joints[j]
        if jm.shortname() == "JointModelPlanar":
            th = rng.uniform(-np.pi, np.pi)
            q[idx:idx + 4] = [*rng.uniform(-1, 1, 2), np.cos(th), np.sin(th)]
        else:
            q[idx] = rng.uniform(model.lowerPositionLimit[idx], model.upperPositionLimit[idx])
    return q


@pytest.mark.parametrize("h, m, sex, table", SUBJECTS)
def test_body7_total_mass_is_body_mass(h, m, sex, table):
    model = load(body7(segment_parameters(h, m, sex, table))).model
    assert pin.computeTotalMass(model) == pytest.approx(m, rel=1e-9)


def test_leg3_mass_is_thigh_shank_foot():
    model = load(leg3(segment_parameters(1.741, 73.0, "male"))).model
    assert pin.computeTotalMass(model) == pytest.approx((14.16 + 4.33 + 1.37) / 100 * 73.0, rel=1e-9)


def test_body5_has_no_feet():
    p = segment_parameters(1.741, 73.0, "male")
    model = load(body5(p)).model
    assert pin.computeTotalMass(model) == pytest.approx(73.0 - 2 * 0.0137 * 73.0, rel=1e-9)
    assert model.nv == 7


@pytest.mark.parametrize("name", HUMAN)
def test_link_inertias_positive_definite_and_triangle(name):
    model = load(URDFS[name]).model
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        eig = np.linalg.eigvalsh(inertia.inertia)  # rotational inertia about the link's CoM
        assert inertia.mass > 0 and eig.min() > 0
        assert eig.sum() - 2 * eig.max() >= -1e-12


@pytest.mark.parametrize("name", list(URDFS))
def test_crba_symmetric_positive_definite(name):
    model = load(URDFS[name]).model
    data = model.createData()
    rng = np.random.default_rng(1)
    for _ in range(100):
        q = random_q(model, rng)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T  # Pinocchio fills the upper triangle
        # CRBA's matrix must equal the mass matrix the RNEA gives column by column
        v0 = np.zeros(model.nv)
        g = pin.rnea(model, data, q, v0, v0)
        cols = np.column_stack([pin.rnea(model, data, q, v0, e) - g for e in np.eye(model.nv)])
        np.testing.assert_allclose(M, cols, atol=1e-9)
        assert np.linalg.eigvalsh(M).min() > 0


def _yourdfpy_rigid_inertia(robot, link):
    """Mass, CoM and rotational inertia (about the CoM) of ``link`` and its fixed descendants, in its frame."""
    bodies = []

    def walk(name, T):
        lk = robot.link_map[name]
        if lk.inertial is not None and lk.inertial.mass > 0:
            bodies.append((lk.inertial.mass, T @ lk.inertial.origin, lk.inertial.inertia))
        for j in robot.joint_map.values():
            if j.parent == name and j.type == "fixed":
                walk(j.child, T @ j.origin)

    walk(link, np.eye(4))
    m = sum(b[0] for b in bodies)
    c = sum(b[0] * b[1][:3, 3] for b in bodies) / m
    inertia = np.zeros((3, 3))
    for mi, T, I in bodies:
        R, d = T[:3, :3], T[:3, 3] - c
        inertia += R @ I @ R.T + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, inertia


@pytest.mark.parametrize("name", list(URDFS))
def test_yourdfpy_and_pinocchio_read_the_same_inertia(name):
    text = URDFS[name]
    model = load(text).model
    robot = load_yourdfpy(text)
    for j in range(1, model.njoints):
        child = robot.joint_map[model.names[j]].child
        m, c, inertia = _yourdfpy_rigid_inertia(robot, child)
        pin_inertia = model.inertias[j]
        assert pin_inertia.mass == pytest.approx(m, rel=1e-12)
        np.testing.assert_allclose(pin_inertia.lever, c, atol=1e-12)
        np.testing.assert_allclose(pin_inertia.inertia, inertia, atol=1e-12)


@pytest.mark.parametrize("h, m, sex, table", SUBJECTS)
def test_standing_body7_com_height(h, m, sex, table):
    model, data, _ = load(body7(segment_parameters(h, m, sex, table)))
    q = pin.neutral(model)
    com = pin.centerOfMass(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    sole = data.oMf[model.getFrameId("sole_r")].translation[1]
    ratio = (com[1] - sole) / h
    print(f"{sex} {table}: standing CoM at {ratio:.3f} of height")
    assert 0.53 <= ratio <= 0.60


def test_frames_sit_where_the_segments_say():
    p = segment_parameters(1.741, 73.0, "male")
    model, data, _ = load(body7(p))
    q = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q)
    pos = {f.name: data.oMf[i].translation.copy() for i, f in enumerate(model.frames)}
    assert np.linalg.norm(pos["kjc_r"] - pos["hjc_r"]) == pytest.approx(p["thigh"].length, abs=1e-12)
    assert np.linalg.norm(pos["ajc_r"] - pos["kjc_r"]) == pytest.approx(p["shank"].length, abs=1e-12)
    assert np.linalg.norm(pos["toe_r"] - pos["heel_r"]) == pytest.approx(p["foot"].length, abs=1e-12)
    assert pos["ajc_r"][1] - pos["sole_r"][1] == pytest.approx(0.039 * 1.741, abs=1e-12)
    assert pos["toe_r"][0] > pos["ajc_r"][0] > pos["heel_r"][0]  # feet point forward (+X)
    assert pos["hjc_r"][2] > 0 > pos["hjc_l"][2]  # Z to the subject's right


def test_joint_signs_follow_isb():
    """Hip flexion moves the knee forward; positive knee angle is extension; dorsiflexion lifts the toe."""
    p = segment_parameters(1.741, 73.0, "male")
    model, data, _ = load(body7(p))

    def frame_at(joint, angle, frame):
        q = pin.neutral(model)
        q[model.idx_qs[model.getJointId(joint)]] = angle
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[model.getFrameId(frame)].translation

    assert frame_at("hip_r", 0.3, "kjc_r")[0] > 0
    assert frame_at("knee_r", -0.3, "ajc_r")[0] < 0  # negative knee angle = flexion: ankle goes back
    assert frame_at("ankle_r", 0.2, "toe_r")[1] > frame_at("ankle_r", 0.0, "toe_r")[1]


def test_reference_urdfs_are_up_to_date():
    expected = reference_urdfs()
    folder = ROOT / "urdf"
    on_disk = {p.name for p in folder.glob("*.urdf")}
    assert on_disk == set(expected), "run pipelines/build_reference_urdfs.py"
    for name, text in expected.items():
        assert (folder / name).read_text() == text, f"urdf/{name} is stale: run pipelines/build_reference_urdfs.py"


def test_untrusted_urdf_is_refused(tmp_path):
    evil = '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]><robot name="&x;"/>'
    with pytest.raises(ModelError, match="DOCTYPE"):
        load(evil)
    outside = compass().replace("<sphere", '<mesh filename="package://../../secret.stl"/><sphere', 1)
    with pytest.raises(ModelError, match="leaves the allowed folders"):
        load(outside)
    with pytest.raises(ModelError, match="does not exist"):
        load(tmp_path / "missing.urdf")


def test_walker_parameters_refuse_nonphysical_values():
    with pytest.raises(ModelError, match="positive"):
        compass(m=-1.0)
    with pytest.raises(ModelError, match="positive"):
        kneed(a1=0.0)


class _Run:
    """What ``gaitdyn ARGS`` did, run in-process (``main([...])``) from the folder ``cwd``."""

    def __init__(self, args, cwd, capsys, monkeypatch):
        monkeypatch.chdir(cwd)
        try:
            self.returncode = main(list(args))
        except SystemExit as exc:  # argparse's own usage errors
            self.returncode = exc.code
        out = capsys.readouterr()
        self.stdout, self.stderr = out.out, out.err


@pytest.fixture
def _cli(capsys, monkeypatch):
    return lambda *args, cwd: _Run(args, cwd, capsys, monkeypatch)


@pytest.mark.parametrize(
    "args, word",
    [
        (["--height", "0", "--mass", "70"], "height"),
        (["--height", "-1.7", "--mass", "70"], "height"),
        (["--height", "2.7", "--mass", "70"], "height"),
        (["--height", "1.7", "--mass", "0"], "mass"),
        (["--height", "1.7", "--mass", "350"], "mass"),
        (["--height", "1.7", "--mass", "70", "--sex", "x"], "sex"),
        (["--height", "1.7", "--mass", "70", "--table", "x"], "table"),
        (["--height", "1.7", "--mass", "70", "--model", "body9"], "model"),
    ],
)
def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, args, word, _cli):
    r = _cli("model", *args, "-o", "out.urdf", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert word in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_cli_missing_output_folder(tmp_path, _cli):
    r = _cli("model", "--height", "1.7", "--mass", "70", "-o", "nowhere/out.urdf", cwd=tmp_path)
    assert r.returncode == 2 and "does not exist" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_cli_writes_urdf_and_json(tmp_path, _cli):
    r = _cli("model", "--height", "1.80", "--mass", "72.6", "--sex", "male", "--model", "body7", "-o", "s.urdf",
             cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    model = load(tmp_path / "s.urdf").model
    assert pin.computeTotalMass(model) == pytest.approx(72.6, rel=1e-9)
    r = _cli("model", "--height", "1.80", "--mass", "72.6", "--json", cwd=tmp_path)
    table = json.loads(r.stdout)
    assert table["segments"]["thigh"]["mass"] == pytest.approx(0.1416 * 72.6, rel=1e-9)
