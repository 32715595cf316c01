"""Plots render to PNG and carry the axes, lines, labels and units the callers expect."""

import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.models import load
from gaitdyn.viz.plots import (
    plot_cycles,
    plot_grf,
    plot_joint_angles,
    plot_joint_moments,
    read_normative,
    stance_phases,
    toe_off_percent,
)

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
    fig = plot_grf(walk.time, walk.forces, body_weight=weight, path=tmp_path / "grf.png", over="time",
                   medio_lateral=True)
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


def test_grf_over_stance_planar(walk, tmp_path):
    """Default: percent of each complete stance, no medio-lateral panel for planar data."""
    model, _, _ = load(walk.urdf)
    weight = sum(i.mass for i in model.inertias) * 9.80665
    assert all(np.nanmax(np.abs(f[:, 2])) == 0 for f in walk.forces.values())  # planar sample
    fig = plot_grf(walk.time, walk.forces, body_weight=weight, path=tmp_path / "grf.png")
    assert [ax.get_title() for ax in fig.axes] == ["anterior-posterior (X)", "vertical (Y)"]
    assert all(ax.get_xlabel() == "Stance (%)" and ax.get_xlim() == (0.0, 100.0) for ax in fig.axes)
    from scipy.interpolate import interp1d

    for line in fig.axes[1].get_lines():
        foot = line.get_label()
        fy = walk.forces[foot][:, 1] / weight
        on = np.isfinite(fy).astype(int)
        starts, ends = np.flatnonzero(np.diff(on) == 1) + 1, np.flatnonzero(np.diff(on) == -1)
        spans = [(a, ends[ends >= a].min()) for a in starts if (ends >= a).any()]  # begun and ended inside
        assert line.get_gid() == f"{foot}: mean of {len(spans)} stance{'s' if len(spans) != 1 else ''}"
        assert len(spans) >= 2
        # a second resampling: each stance's samples over the fraction of its duration
        curves = [interp1d((walk.time[a:b + 1] - walk.time[a]) / (walk.time[b] - walk.time[a]), fy[a:b + 1])(
            np.linspace(0, 1, 101)) for a, b in spans]
        np.testing.assert_allclose(line.get_xdata(), np.linspace(0, 100, 101))
        np.testing.assert_allclose(line.get_ydata(), np.mean(curves, axis=0), rtol=1e-12)


def test_grf_without_a_complete_stance_says_so():
    t = np.linspace(0, 1, 101)
    on = np.c_[np.zeros(101), np.full(101, 700.0), np.zeros(101)]  # loaded from the first to the last sample
    fig = plot_grf(t, {"sole_r": on, "sole_l": np.where((t > 0.2) & (t < 0.6), 1, np.nan)[:, None] * on})
    assert [line.get_label() for line in fig.axes[1].get_lines()] == ["sole_r (no complete stance)", "sole_l"]
    assert stance_phases(on) == []


def test_toe_off_lines_on_cycle_plots(walk):
    from types import SimpleNamespace as Event

    events = [Event(label="Foot Off", context="r", time=t) for t in (0.62, 1.60)]
    toe_off = toe_off_percent(events, {"r": [(0.0, 1.0, True), (1.0, 2.0, True), (2.0, 3.0, True)]})
    assert toe_off == {"r": [62.0, 60.0]}
    fig = plot_joint_angles({"knee flexion": _cycles(walk, "knee", -1.0)}, toe_off=toe_off, normative=None)
    (line,) = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "toe-off (right)"]
    assert line.get_xdata()[0] == pytest.approx(61.0)
    assert [ln.get_label() for ln in fig.axes[0].get_lines()] == ["right", "left", "toe-off (right)"]


def test_normative_bands_by_default():
    """The shipped Schwartz (2008) bands behind angles and moments; the figure cites them; none for others."""
    flat = {"r": np.zeros(101)}
    fig = plot_joint_angles({"knee flexion": flat, "hip flexion": flat, "ankle dorsiflexion": flat})
    for ax in fig.axes:
        assert [ln.get_label() for ln in ax.get_lines()] == ["normative", "right"]
        assert len(ax.collections) == 1  # the normative SD band (one cycle of the subject: no band of its own)
    assert "Schwartz, Rozumalski & Trost (2008)" in fig._supxlabel.get_text()
    moments = plot_joint_moments({"knee extension": flat, "ankle plantarflexion": flat})
    assert all(len(ax.collections) == 1 for ax in moments.axes)
    assert "Schwartz" in moments._supxlabel.get_text()
    assert "no normative band" in plot_joint_moments({"hip power": flat})._supxlabel.get_text()
    assert [ln.get_label() for ln in plot_joint_angles({"knee flexion": flat}, normative=None).axes[0].get_lines()] \
        == ["right"]


def test_shipped_moment_bands_are_normal_walking():
    """The shipped moment means meet normal walking's peaks (Winter 2009, as issue 14's ranges) where expected."""
    from gaitdyn.viz.normative import shipped

    def peak(name, lo, hi):
        pct, mean, sd = read_normative(shipped()[name][0])
        window = (pct >= lo) & (pct <= hi)
        return mean[window].max(), np.all(sd >= 0)

    ankle, ok_a = peak("ankle plantarflexion", 40, 60)  # push-off
    knee, ok_k = peak("knee extension", 5, 25)  # loading response
    hip, ok_h = peak("hip extension", 0, 20)
    assert ok_a and ok_k and ok_h
    assert 1.2 <= ankle <= 1.8 and 0.3 <= knee <= 1.0 and 0.3 <= hip <= 1.2


def test_shipped_angle_bands_agree_with_winters_stride():
    """Two independent sources of normal walking: Winter's Table A.1 stride (computed by gaitdyn) against the
    shipped Schwartz (2008) bands. Knee: same shape, inside 2 SD; hip: same shape, lower by the pelvic tilt
    the Plug-in-Gait hip angle includes (about 10°, as gaitdyn.viz.normative says)."""
    from conftest import shared_path

    from gaitdyn.mocap.events import normalise_cycle
    from gaitdyn.mocap.winter import read_winter_table
    from gaitdyn.moments.pipeline import compute_moments
    from gaitdyn.viz.normative import shipped

    r = compute_moments(read_winter_table(shared_path("data", "winter", "WinterTableA1.txt")), height=1.56,
                        mass=55.7, sex="female", model="leg3", side="right", allow_no_plates=True)
    first = r.cycles_of("r")[0]
    out = {}
    for joint, name in (("hip", "hip flexion"), ("knee", "knee flexion")):
        pct, mean, sd = read_normative(shipped()[name][0])
        cycle = normalise_cycle(r.time, r.angle(joint, "r"), first.start, first.end)
        winter = np.interp(pct, np.linspace(0, 100, 101), cycle)
        out[joint] = (np.corrcoef(winter, mean)[0, 1], np.mean(winter - mean), np.abs(winter - mean) <= 2 * sd)
    assert out["knee"][0] >= 0.9 and out["knee"][2].all()
    assert out["hip"][0] >= 0.9 and -15.0 <= out["hip"][1] <= -5.0


def test_panels_with_wide_tick_labels_do_not_overlap_their_neighbours():
    """The room left of each panel is measured from its y tick labels and y label: drawn, no panel's
    labels reach into the panel on its left, and the first stays inside the figure."""
    rng = np.random.default_rng(0)
    cycles = {f"force {i}": {"r": 1000 * rng.normal(size=(3, 101))} for i in range(5)}
    fig = plot_cycles(cycles, units="N")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [ax.get_tightbbox(renderer) for ax in fig.axes]
    assert boxes[0].x0 >= 0 and boxes[3].x0 >= 0
    for left, right in ((0, 1), (1, 2), (3, 4)):  # neighbours in a row (3 columns)
        assert boxes[left].x1 <= boxes[right].x0, (left, right)
