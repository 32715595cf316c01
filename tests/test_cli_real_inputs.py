"""`gaitdyn moments` on OpenSim marker/force files, static trials, and the inputs it must refuse."""

import numpy as np
from conftest import shared_path

from gaitdyn.cli import main
from gaitdyn.mocap.opensim import Table, write_sto

OSIM = ("data", "opensim_rajagopal")


def _cli(capsys, *argv):
    status = main(["moments", *argv])
    out = capsys.readouterr()
    return status, out.out, out.err


def test_trc_with_its_force_file_and_external_loads(tmp_path, capsys):
    status, out, err = _cli(capsys, str(shared_path(*OSIM, "motion_capture_walk.trc")),
                            "--grf", str(shared_path(*OSIM, "grf_walk.mot")),
                            "--loads", str(shared_path(*OSIM, "grf_walk.xml")),
                            "--static", str(shared_path(*OSIM, "static_walk_1.trc")),
                            "--height", "1.8", "--no-plots", "-o", str(tmp_path / "out"))
    assert status == 0, err
    assert "static calibration (opensim)" in out and "R.MKnee" in out
    assert "Right: 1 gait cycle(s), 1 with the stance on a plate" in out
    rows = (tmp_path / "out" / "cycle_list.csv").read_text().splitlines()
    assert rows[0] == "side,start_s,end_s,foot_off_s,stance_on_plate,in_means,kinetics_until_s" and len(rows) == 3


def test_options_that_do_not_apply_are_refused(tmp_path, capsys):
    c3d = str(shared_path("data", "c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"))
    status, _, err = _cli(capsys, c3d, "--grf", str(shared_path(*OSIM, "grf_walk.mot")), "-o", str(tmp_path / "a"))
    assert status == 2 and "TRC" in err and not (tmp_path / "a").exists()
    status, _, err = _cli(capsys, str(shared_path(*OSIM, "motion_capture_walk.trc")),
                          "--loads", str(shared_path(*OSIM, "grf_walk.xml")), "-o", str(tmp_path / "b"))
    assert status == 2 and "grf" in err and not (tmp_path / "b").exists()


def test_an_opensim_model_ik_file_is_refused(tmp_path, capsys):
    """Its pelvis_tx/ty are the pelvis origin, not a hip centre: refused, pointing to the TRC path."""
    t = np.arange(5) / 100.0
    cols = ["pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz", "hip_flexion_r",
            "hip_adduction_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l"]
    ik = tmp_path / "ik.mot"
    write_sto(ik, Table(cols, t, np.zeros((5, len(cols))), {"inDegrees": "yes"}, "ik"))
    assert main(["model", "--height", "1.8", "--mass", "75", "-o", str(tmp_path / "m.urdf")]) == 0
    capsys.readouterr()
    status, _, err = _cli(capsys, "--ik", str(ik), "--grf", str(shared_path(*OSIM, "grf_walk.mot")),
                          "--urdf", str(tmp_path / "m.urdf"), "--mass", "75", "-o", str(tmp_path / "out"))
    assert status == 2 and "pelvis_list" in err and "trc" in err.lower()
    assert not (tmp_path / "out").exists()
