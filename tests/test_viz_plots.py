"""Plots render to PNG and carry the axes, lines, labels and units the callers expect."""

import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.models import load
from gaitdyn.viz.plots import plot_cycles, plot_grf, plot_joint_angles, plot_joint_moments, read_normative

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def walk(synthetic_trial):
    return synthetic_trial.trajectory()


def _cycles(walk, joint, sign=1.0, scale=np.degrees):
    """Cut a joint's angle into three 1-s windows normalised to 101 points, as a pipeline cuts strides."""
    model, _, _ = load(walk.urdf)
    out = {}
    for side in ("r", "l"):
        col = model.joints[model.getJointId(f"{joint}_{side}")].idx_q
        rows = [np.interp(np.linspace(k, k + 1, 101), walk.time, walk.q[:, col]) for k in range(3)]
        out[side] = sign * scale(np.array(rows))
    return out


def test_joint_angles_with_normative_band(walk, tmp_path):
    csv = tmp_path / "knee.csv"
    pct = np.linspace(0, 100, 51)
    csv.write_text("# synthetic normative band\npercent,mean,sd\n"
                   + "".join(f"{p},{30 * np.sin(np.pi * p / 100)},{5}\n" for p in pct))
    cycles = {"hip flexion": _cycles(walk, "hip"), "knee flexion": _cycles(walk, "knee", -1.0),
              "ankle dorsiflexion": _cycles(walk, "ankle")}
    out = tmp_path / "angles.png"
    fig = plot_joint_angles(cycles, path=out, normative={"knee flexion": csv})
    assert out.read_bytes()[:8] == PNG
    assert len(fig.axes) == 3
    for ax, name in zip(fig.axes, cycles, strict=True):
        assert ax.get_title() == name
        assert ax.get_ylabel() == f"{name} (deg)"
        assert ax.get_xlabel() == "Gait cycle (%)"
        assert ax.get_xlim() == (0.0, 100.0)
    labels = [[line.get_label() for line in ax.get_lines()] for ax in fig.axes]
    assert labels == [["right", "left"], ["normative", "right", "left"], ["right", "left"]]
    # mean line of the right knee is the mean of the three cycles
    right = fig.axes[1].get_lines()[1]
    np.testing.assert_allclose(right.get_ydata(), cycles["knee flexion"]["r"].mean(axis=0))
    # one SD band per side plus the normative band
    assert len(fig.axes[1].collections) == 3
    assert len(fig.axes[0].collections) == 2


def test_joint_moments_units(walk, tmp_path):
    cycles = {"knee extension moment": {"r": np.random.default_rng(1).normal(0, 0.3, (4, 101))}}
    fig = plot_joint_moments(cycles, path=tmp_path / "m.png")
    assert fig.axes[0].get_ylabel() == "knee extension moment (N·m/kg)"
    assert (tmp_path / "m.png").stat().st_size > 5000
    assert plot_joint_moments(cycles, normalised=False).axes[0].get_ylabel() == "knee extension moment (N·m)"


def test_grf_over_time(walk, tmp_path):
    model, _, _ = load(walk.urdf)
    weight = sum(i.mass for i in model.inertias) * 9.80665
    fig = plot_grf(walk.time, walk.forces, body_weight=weight, path=tmp_path / "grf.png")
    assert (tmp_path / "grf.png").read_bytes()[:8] == PNG
    assert [ax.get_ylabel() for ax in fig.axes] == [
        "anterior-posterior (X) (BW)", "vertical (Y) (BW)", "medio-lateral (Z) (BW)"]
    assert all(ax.get_xlabel() == "Time (s)" for ax in fig.axes)
    for ax in fig.axes:
        assert [line.get_label() for line in ax.get_lines()] == ["sole_r", "sole_l"]
    vertical = fig.axes[1].get_lines()[0].get_ydata()
    assert 0.5 < np.nanmax(vertical) < 1.5  # body weights, not newtons
    assert pin is not None


def test_grf_over_cycle_via_plot_cycles(walk):
    f = walk.forces["sole_r"][:, 1]
    cycles = {"vertical GRF": {"r": np.array([np.interp(np.linspace(k, k + 1, 101), walk.time, f)
                                              for k in range(3)])}}
    fig = plot_cycles(cycles, units="N")
    assert fig.axes[0].get_ylabel() == "vertical GRF (N)"


def test_normative_csv_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("pct,avg\n0,1\n")
    with pytest.raises(ValueError, match="lacks column"):
        read_normative(bad)
