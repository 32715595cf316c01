"""pipelines/seed_figures.py writes the seed's four figures from a real trial; their data are checked."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from conftest import shared_path

from gaitdyn.active.figures import FIGURES, normalised_error, seed_figure_data

TRIAL = ("data", "c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d")
SCRIPT = Path(__file__).resolve().parents[1] / "pipelines" / "seed_figures.py"


@pytest.fixture(scope="module")
def data():
    return seed_figure_data(shared_path(*TRIAL))


def test_script_writes_four_pngs(tmp_path):
    spec = importlib.util.spec_from_file_location("seed_figures", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.main([str(shared_path(*TRIAL)), str(tmp_path)]) == 0
    for name in FIGURES:
        png = tmp_path / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fig07_ankle_relative_angle(data):
    ankle = data["fig07"]["ankle_deg"]
    print(f"Fig. 7: ankle {ankle.min():.1f} .. {ankle.max():.1f} deg")
    assert ankle.shape == (101,) and -45 < ankle.min() and ankle.max() < 35 and np.ptp(ankle) > 15


def test_fig09_thighs_alternate(data):
    f9 = data["fig09"]
    print(f"Fig. 9: r(right, left thigh) = {f9['r']:.3f}, 5-DOF sim RMS {f9['rms_deg']:.2e} deg")
    assert f9["r"] < -0.8
    assert np.corrcoef(f9["sim_thigh_r_deg"], f9["sim_thigh_l_deg"])[0, 1] < -0.8
    assert 20 < np.ptp(f9["thigh_r_deg"]) < 70


def test_fig12_reactions(data):
    f12, weight = data["fig12"], 9.80665 * 77.625
    print("Fig. 12: min Fy (N)", {j: round(float(np.nanmin(f12[f"{j}_Fy_N"])), 1) for j in ("hip", "knee", "ankle")})
    # the cycle's next strike is off the plates: its last 83 ms (the filter's response) have no kinetics
    known = np.isfinite(f12["ankle_Fy_N"])
    assert known[:90].all() and not known[-3:].any()
    # in stance the shank presses down on the foot, about body weight at the peaks
    assert 0.7 * weight < -np.nanmin(f12["ankle_Fy_N"]) < 1.6 * weight
    assert -np.nanmin(f12["hip_Fy_N"]) > 0.5 * weight
    assert np.nanmax(f12["ankle_Fx_N"]) - np.nanmin(f12["ankle_Fx_N"]) > 0.1 * weight


def test_fig13_ankle_moment_against_cgm(data):
    f13 = data["fig13"]
    print(f"Fig. 13: ankle-moment error {f13['error']:.3f} of the CGM2.4 range; peaks "
          f"{f13['model_Nm_per_kg'].max():.2f} vs {f13['reference_Nm_per_kg'].max():.2f} N m/kg")
    assert f13["reference_Nm_per_kg"] is not None
    assert f13["error"] < 0.1
    known = np.isfinite(f13["model_Nm_per_kg"])  # up to the last 83 ms: the next strike is off the plates
    assert known[:90].all()
    assert np.corrcoef(f13["model_Nm_per_kg"][known], f13["reference_Nm_per_kg"][known])[0, 1] > 0.95


def test_normalised_error_definition():
    ref = np.sin(np.linspace(0, 2 * np.pi, 201))
    assert normalised_error(ref + 0.1, ref) == pytest.approx(0.1 / np.ptp(ref))
