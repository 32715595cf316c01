"""The moments pipeline on real gait-lab recordings (../shared/data)."""

import numpy as np
import pytest
from conftest import shared_path

import gaitdyn as gd
from gaitdyn.cli import main
from gaitdyn.commands.moments import write_result
from gaitdyn.errors import FileFormatError, MissingMarkerError, NoGaitCycleError, SubjectParameterError
from gaitdyn.mocap.winter import read_winter_table

VICON = "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"
MOTION = "c3dorg_sample00_MotionAnalysis_Walk1.c3d"
G = 9.80665


@pytest.fixture(scope="module")
def vicon():
    return gd.compute_moments(shared_path("data", "c3d", VICON))


def _stances(r):
    """(side, cycle start, foot off, cycle end) of each cycle whose stance is on a plate."""
    return [(c.side, c.start, c.foot_off, c.end) for c in r.cycles if c.on_plate and c.foot_off is not None]


@pytest.mark.parametrize("name, height", [(VICON, None), (MOTION, 1.75)])
def test_stance_on_a_plate_looks_like_walking(name, height):
    r = gd.compute_moments(shared_path("data", "c3d", name), options=gd.MomentsOptions(height=height))
    stances = _stances(r)
    assert stances, r.notes
    for side, t0, off, t1 in stances:
        sel = (r.time >= t0) & (r.time <= off)
        pf = r.moment("ankle", side, per_kg=True)[sel].max()
        vgrf = r.column("grf", side, "Fy", "N")[sel].max() / (r.mass * G)
        stance = (off - t0) / (t1 - t0)
        print(f"{name} {side}: peak plantarflexor {pf:.2f} N m/kg, peak vGRF {vgrf:.2f} BW, "
              f"stance {100 * stance:.1f} % (mass {r.mass:.1f} kg from {r.mass_source})")
        assert 1.0 <= pf <= 2.0
        assert 1.0 <= vgrf <= 1.4
        assert 0.55 <= stance <= 0.68


def test_vicon_moments_correlate_with_cgm24(vicon):
    """Sagittal ankle and knee moments vs the CGM2.4 model's own (POINT:MOMENTS, N mm/kg).

    Plug-in-Gait/CGM report internal moments with plantarflexor and knee extensor positive about
    the joint's X (flexion) axis: the same signs as gaitdyn's named columns.
    """
    trial = gd.read_trial(shared_path("data", "c3d", VICON))
    (side, t0, off, _), = _stances(vicon)
    s = side.value[0]
    sel = (vicon.time >= t0) & (vicon.time <= off)
    frames = np.searchsorted(trial.time, vicon.time[sel])
    for joint, r_min in (("Ankle", 0.9), ("Knee", 0.8)):
        ref = trial.model_outputs[f"{s}{joint}Moment"][frames, 0] / 1000.0  # N mm/kg -> N m/kg
        ours = vicon.moment(joint.lower(), side, per_kg=True)[sel]
        ok = np.isfinite(ref)
        r = np.corrcoef(ours[ok], ref[ok])[0, 1]
        peak = ours[ok].max() - ref[ok].max()
        print(f"{joint}: r = {r:.3f}, peak gaitdyn {ours[ok].max():.3f} vs CGM2.4 {ref[ok].max():.3f} N m/kg "
              f"(difference {peak:+.3f})")
        assert r >= r_min


def test_opensim_round_trip_gives_the_same_moments(tmp_path):
    """The written ik.mot and grf.mot (filtered coordinates and ground reaction) give back the
    moments of a run that filters the plates' wrench: they are its inverse dynamics. The default
    run, which filters each joint's share of the unfiltered loads, differs from them at the strikes
    (here by up to 10.9 N m at the left knee, 20 ms after its strike: 9 % of its range)."""
    wrench = gd.compute_moments(shared_path("data", "c3d", VICON), load_filter="wrench")
    paths = wrench.save(tmp_path / "out")
    again = gd.compute_moments_opensim(paths["ik"], paths["grf"], paths["urdf"], mass=wrench.mass)
    worst = 0.0
    for name, series in again.columns.items():
        if name.endswith("_moment_Nm"):
            worst = max(worst, float(np.nanmax(np.abs(series - wrench.columns[name]))))
    print(f"C3D vs OpenSim files: largest moment difference {worst:.2e} N m")
    assert worst <= 1e-4


def test_opensim_round_trip_needs_the_model_feet_to_find_stances(vicon, tmp_path):
    """The --ik path times a stance no force covers from the model's heel and toe frames: a URDF
    without them is refused, naming the frame, rather than leaving such a stance as swing."""
    import re

    from gaitdyn.errors import ModelError

    paths = vicon.save(tmp_path / "out")
    text = paths["urdf"].read_text()
    text = re.sub(r'\s*<link name="toe_l" />', "", text)
    text = re.sub(r'\s*<joint name="toe_l_fixed" type="fixed">.*?</joint>', "", text, flags=re.S)
    assert "toe_l" not in text
    paths["urdf"].write_text(text)
    with pytest.raises(ModelError, match="no frame toe_l"):
        gd.compute_moments_opensim(paths["ik"], paths["grf"], paths["urdf"], mass=vicon.mass)


def test_outputs_are_complete_and_consistent(vicon, tmp_path):
    paths = write_result(vicon, tmp_path / "out")
    header = paths["moments"].read_text().splitlines()[0].split(",")
    assert "knee_l_extension_moment_Nm" in header and "ankle_l_plantarflexion_moment_Nm_per_kg" in header
    table = np.loadtxt(paths["moments"], delimiter=",", skiprows=1)
    col = header.index("knee_l_extension_moment_Nm")
    np.testing.assert_allclose(table[:, col], vicon.columns["knee_l_extension_moment_Nm"])
    per_kg = table[:, header.index("knee_l_extension_moment_Nm_per_kg")]
    np.testing.assert_allclose(per_kg * vicon.mass, table[:, col], rtol=1e-12, atol=1e-12)
    cycles = paths["cycles"].read_text().splitlines()
    assert len(cycles) == 102 and cycles[0].startswith("percent,")
    for kind in ("angles_png", "moments_png", "grf_png"):
        assert paths[kind].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_winter_swing_knee_flexor_moment():
    """Winter's Table A.1, swing (no ground force): the late-swing knee flexor moment.

    The table's coordinates are filtered already (Winter, 6 Hz): not again here. Filtered again, the
    impact would spread into the last 83 ms of swing, which then (the stance after it is on no
    plate) are NaN, the peak with them.
    """
    trial = read_winter_table(shared_path("data", "winter", "WinterTableA1.txt"))
    r = gd.compute_moments(trial, gd.Subject(1.56, 55.7, "female"),
                           gd.MomentsOptions(model="leg3", side="right", allow_no_plates=True, cutoff=None))
    strike = min(e.time for e in r.events if e.label == "Foot Strike" and e.context == "Right")
    late = (r.time > strike - 0.15) & (r.time <= strike)
    flexor = np.max(-r.moment("knee", "r", per_kg=True)[late])
    print(f"Winter: peak knee flexor moment in late swing {flexor:.3f} N m/kg (heel strike at {strike:.3f} s)")
    assert 0.1 <= flexor <= 0.5
    knee = r.angle("knee", "r")
    assert 55 <= knee.max() <= 75  # peak swing knee flexion of normal walking


def _cli(capsys, *args):
    """``gaitdyn moments ARGS`` in-process: (exit status, stdout, stderr)."""
    status = main(["moments", *args])
    out = capsys.readouterr()
    return status, out.out, out.err


def test_long_gaps_refused_then_processed_with_a_larger_max_gap(tmp_path, capsys):
    path = shared_path("data", "c3d", "demotuBMC_Gait.c3d")
    status, _, err = _cli(capsys, str(path), "--height", "1.7", "-o", str(tmp_path / "out"))
    assert status == 2
    assert "RHEE" in err and "1.330 s" in err
    assert not (tmp_path / "out").exists()
    status, out, err = _cli(capsys, str(path), "--height", "1.7", "--max-gap", "2", "-o", str(tmp_path / "out"),
                            "--no-plots")
    assert status == 0, err
    assert "skipped" in out and (tmp_path / "out" / "moments.csv").exists()


def test_bad_inputs_give_one_clear_error(tmp_path, capsys):
    not_c3d = tmp_path / "x.c3d"
    not_c3d.write_text("hello")
    subject = gd.Subject(1.7, 70)
    with pytest.raises(FileFormatError):
        gd.compute_moments(not_c3d, subject)
    good = shared_path("data", "c3d", VICON).read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(good[: len(good) // 3])
    with pytest.raises(FileFormatError):
        gd.compute_moments(cut, subject)
    trial = gd.read_trial(shared_path("data", "c3d", VICON))
    no_plates = type(trial)(**{**trial.__dict__, "forceplates": []})
    with pytest.raises(NoGaitCycleError, match="no force plate"):
        gd.compute_moments(no_plates)
    with pytest.raises(MissingMarkerError, match="absent"):
        gd.compute_moments(trial, options=gd.MomentsOptions(
            markers={"sides": {"Right": {"hip": "RGT", "knee": "RKNE", "ankle": "RANK", "heel": "RHEE",
                                         "toe": "RTOE"}}}, model="leg3"))
    unloaded = type(trial)(**{**trial.__dict__, "subject_mass": None, "forceplates": []})
    with pytest.raises(SubjectParameterError, match="mass"):
        gd.compute_moments(unloaded, options=gd.MomentsOptions(allow_no_plates=True))
    status, _, err = _cli(capsys, str(not_c3d), "--height", "1.7", "--mass", "70", "-o", str(tmp_path / "out"))
    assert status == 2 and len(err.strip().splitlines()) == 1 and not (tmp_path / "out").exists()
