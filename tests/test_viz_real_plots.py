"""Each plot type rendered from real outputs: the moments pipeline on a gait-lab trial, and the passive walkers."""

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.moments.outputs import write_outputs
from gaitdyn.moments.pipeline import compute_moments
from gaitdyn.passive import compass_walker, find_gait, simulate
from gaitdyn.passive.continuation import bifurcation_diagram
from gaitdyn.viz.passive_plots import plot_bifurcation, plot_limit_cycle
from gaitdyn.viz.plots import plot_grf

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def vicon_outputs(tmp_path_factory):
    result = compute_moments(shared_path("data", "c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"))
    return result, write_outputs(result, tmp_path_factory.mktemp("vicon") / "out")


def test_pipeline_plots_are_written(vicon_outputs):
    from gaitdyn.viz.moments_plots import plot_result

    result, paths = vicon_outputs
    folder = paths["moments"].parent
    written = plot_result(result, folder)
    for kind in ("angles_png", "moments_png", "grf_png"):
        assert (folder / written[kind]).read_bytes()[:8] == PNG


def test_grf_plot_from_pipeline_output(vicon_outputs):
    result, _ = vicon_outputs
    forces = {s: np.where(result.loads[s].loaded[:, None], result.loads[s].force, np.nan) for s in result.loads}
    fig = plot_grf(result.time, forces, body_weight=result.mass * 9.80665)
    assert len(fig.axes) == 3  # X, Y, Z components
    vertical = fig.axes[1]
    assert "BW" in vertical.get_ylabel()
    assert len(vertical.get_lines()) == len(forces)  # one line per foot
    peak = np.nanmax(np.concatenate([line.get_ydata() for line in vertical.get_lines()]))
    assert 1.0 <= peak <= 1.4  # the trial's stance: peak vertical force in body weights


def test_moment_and_angle_curves_over_the_cycle(vicon_outputs):
    from gaitdyn.moments.outputs import cycle_curves
    from gaitdyn.viz.plots import plot_joint_angles, plot_joint_moments

    result, _ = vicon_outputs
    curves = cycle_curves(result)
    moments = {k: v for k, v in curves.items() if k.endswith("_Nm_per_kg")}
    fig = plot_joint_moments(moments)
    assert len(fig.axes) == len(moments) == 3  # hip, knee, ankle of the foot on the plate
    for ax in fig.axes:
        assert ax.get_xlabel() == "Gait cycle (%)" and "N·m/kg" in ax.get_ylabel()
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert labels[0] == "normative" and len(labels) == 2  # the shipped band's mean, then the subject's side
        assert len(ax.get_lines()[1].get_xdata()) == 101
    angles = {k: v for k, v in curves.items() if k.endswith("_deg")}
    fig = plot_joint_angles(angles)
    assert all("deg" in ax.get_ylabel() for ax in fig.axes)


def test_bifurcation_and_limit_cycle_plots(tmp_path):
    walker = compass_walker()
    slopes = np.deg2rad(np.linspace(3.0, 5.0, 9))
    d = bifurcation_diagram(walker, slopes, transient=60, record=8)
    fig = plot_bifurcation(d, tmp_path / "bif.png")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "slope (rad)" and ax.get_ylabel() == "step period (s)"
    x = ax.get_lines()[0].get_xdata()
    assert np.isclose(x.min(), slopes[0]) and (tmp_path / "bif.png").read_bytes()[:8] == PNG
    gait = find_gait(walker, np.deg2rad(3.0))
    fig = plot_limit_cycle(simulate(walker, gait.state, np.deg2rad(3.0), 2), tmp_path / "cycle.png")
    ax = fig.axes[0]
    assert ax.get_ylabel() == "angular rate (rad/s)"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["stance leg angle", "hip angle"]
