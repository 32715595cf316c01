"""``gaitdyn passive`` end to end."""

import numpy as np

from gaitdyn.cli import main
from gaitdyn.models import load
from gaitdyn.trajectory import Trajectory


def test_cli_compass_prints_gait(capsys):
    assert main(["passive", "compass", "--slope", "3deg"]) == 0
    out = capsys.readouterr().out
    assert "theta_sw=-0.3234" in out and "stable" in out and "step length" in out


def test_cli_bad_parameters_exit_2(capsys):
    assert main(["passive", "compass", "--slope", "3deg", "--params", "m=-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "positive" in err[0]
    assert main(["passive", "simplest", "--slope", "0.05rad"]) == 2
    assert "no periodic gait found" in capsys.readouterr().err


def test_cli_sweep_and_steps(tmp_path, capsys):
    stem = tmp_path / "walk"
    assert main(["passive", "simplest", "--slope", "0.009rad", "--sweep", "0.012:0.017:0.0025rad",
                 "--transient", "40", "--record", "4", "--steps", "3", "-o", str(stem)]) == 0
    assert (tmp_path / "walk.png").stat().st_size > 1000
    assert (tmp_path / "walk.csv").read_text().startswith("slope_rad,step,theta_post_rad,period")
    traj = Trajectory.load(tmp_path / "walk.npz")
    model = load(traj.urdf).model
    assert traj.q.shape[1] == model.nq and np.all(np.diff(traj.time) > 0)
    assert traj.slope == 0.009
