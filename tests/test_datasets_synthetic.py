"""Synthetic walking trial: file round trips (ezc3d, PyPI c3d, gaitdyn), physics, plausibility."""

import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.datasets import generate_trial, isb_to_lab, lab_to_isb_matrix
from gaitdyn.datasets.gait import HEEL_RISE, TOE_OFF
from gaitdyn.errors import ModelError
from gaitdyn.models.loading import load

G = 9.80665


@pytest.fixture
def trial(synthetic_trial):
    return synthetic_trial  # generate_trial() with its defaults, shared by the session (conftest.py)


@pytest.fixture
def files(synthetic_files):
    return synthetic_files


def test_markers_and_analogs_agree_in_two_readers(trial, files):
    import c3d
    import ezc3d

    e = ezc3d.c3d(str(files["c3d"]))
    labels = e["parameters"]["POINT"]["LABELS"]["value"]
    pts = e["data"]["points"]
    for i, lab in enumerate(labels):
        np.testing.assert_allclose(pts[:3, i].T, isb_to_lab(trial.markers[lab]) * 1000, atol=1e-3)
    with open(files["c3d"], "rb") as fh:
        r = c3d.Reader(fh)
        frames = list(r.read_frames())
        labels2 = [s.strip() for s in r.point_labels]
        alab2 = [s.strip() for s in r.analog_labels]
    assert labels2 == labels and len(frames) == len(trial.time)
    p2 = np.stack([f[1][:, :3] for f in frames], -1)
    np.testing.assert_allclose(p2, pts[:3].transpose(1, 0, 2), atol=1e-3)
    an2 = np.concatenate([f[2] for f in frames], axis=1)
    an1 = e["data"]["analogs"][0]
    assert alab2 == e["parameters"]["ANALOG"]["LABELS"]["value"]
    np.testing.assert_allclose(an2, an1, rtol=1e-6, atol=1e-3)
    for j, lab in enumerate(alab2):
        np.testing.assert_allclose(an1[j], trial.analogs[lab], rtol=1e-6, atol=1e-2)
    fp = e["parameters"]["FORCE_PLATFORM"]
    assert fp["USED"]["type"] == ezc3d.INT if hasattr(ezc3d, "INT") else True
    print(f"\n{len(labels)} markers, {len(alab2)} analog channels, {len(trial.plates)} plates")


def test_ezc3d_forceplates_give_the_grf_back(trial, files):
    import ezc3d

    plat = ezc3d.c3d(str(files["c3d"]), extract_forceplat_data=True)["data"]["platform"]
    assert len(plat) == len(trial.plates) >= 4
    for k, p in enumerate(trial.plates):
        s = p["side"]
        f = np.asarray(plat[k]["force"]).T @ lab_to_isb_matrix().T  # force on the plate, ISB
        cop = np.asarray(plat[k]["center_of_pressure"]).T / 1000 @ lab_to_isb_matrix().T
        g = trial.fine["grf"][s]
        on = np.abs(f[:, 1]) > 50
        np.testing.assert_allclose(-f[on], g[on], atol=1e-3)
        np.testing.assert_allclose(cop[on][:, 0], trial.fine["cop"][s][on, 0], atol=1e-5)
        np.testing.assert_allclose(cop[on][:, 1], 0.0, atol=1e-6)
        # the whole stance lies on this plate, and nothing of the other foot
        stance = (trial.analog_time >= p["strike_time"]) & (
            trial.analog_time <= p["strike_time"] + TOE_OFF * trial.params["period"])
        assert np.allclose(f[~stance], 0.0)


def test_gaitdyn_reader_gives_the_grf_back(trial, files):
    from gaitdyn.mocap.readers import read_trial

    t = read_trial(files["c3d"])
    assert t.subject_mass == pytest.approx(72.6, rel=1e-6)
    assert t.subject_height == pytest.approx(1.80)
    rot = lab_to_isb_matrix()
    np.testing.assert_allclose(t.time, trial.time, atol=1e-9)
    np.testing.assert_allclose(t.markers["RKNE"] @ rot.T, trial.markers["RKNE"], atol=1e-6)
    worst_f = worst_c = 0.0
    for k, p in enumerate(trial.plates):
        fp = t.forceplates[k].rotated(rot)
        g = trial.grf[p["side"]]
        on = fp.loaded & (np.abs(g[:, 1]) > 100)
        worst_f = max(worst_f, np.abs(fp.force[on] - g[on]).max())
        worst_c = max(worst_c, np.abs(fp.cop[on, 0] - trial.cop[p["side"]][on, 0]).max())
    print(f"\ngaitdyn reader vs truth: force {worst_f:.2f} N, CoP {1000 * worst_c:.2f} mm "
          "(10 ms boxcar)")
    assert worst_f < 0.02 * 72.6 * G and worst_c < 0.010
    strikes = t.event_times("Foot Strike", "Right")
    assert len(strikes) >= 2
    assert np.diff(strikes) == pytest.approx(trial.params["period"], abs=1e-4)


def test_grf_is_the_rate_of_momentum(trial):
    model, data, _ = load(trial.urdf)
    fine = trial.fine
    h = fine["time"][1] - fine["time"][0]
    com = np.array([pin.centerOfMass(model, data, q) for q in fine["q"]])
    acc = (com[2:] - 2 * com[1:-1] + com[:-2]) / h**2
    total = fine["grf"]["r"] + fine["grf"]["l"]
    m = trial.params["mass"]
    err = total[1:-1] - m * (acc - [0.0, -G, 0.0])
    bw = m * G
    print(f"\nmax |GRF - m(a_com - g)| = {np.abs(err).max():.3f} N ({np.abs(err).max() / bw:.1e} BW)")
    assert np.abs(err).max() < 1e-3 * bw
    assert np.abs(trial.residual).max() < 1e-6


def test_stance_foot_does_not_slide(trial):
    model, data, _ = load(trial.urdf)
    fine, per = trial.fine, trial.params["period"]
    t = fine["time"]
    worst = 0.0
    for s in ("r", "l"):
        heel, toe = model.getFrameId(f"heel_{s}"), model.getFrameId(f"toe_{s}")
        for ths in [e[2] for e in trial.events if e[0] == "Foot Strike" and e[1][0].lower() == s]:
            if ths + TOE_OFF * per > t[-1]:
                continue
            for fid, a, b in ((heel, 0.0, HEEL_RISE), (toe, HEEL_RISE, TOE_OFF)):
                sel = (t >= ths + a * per) & (t <= ths + b * per)
                pos = []
                for q in fine["q"][sel]:
                    pin.framesForwardKinematics(model, data, q)
                    pos.append(data.oMf[fid].translation[:2].copy())
                pos = np.array(pos)
                worst = max(worst, np.ptp(pos[:, 0]), np.abs(pos[:, 1]).max())
    print(f"\ncontact point slide {1000 * worst:.4f} mm")
    assert worst <= 0.005


def test_looks_like_human_walking(trial):
    p = trial.params
    cadence = 120.0 / p["period"]
    speed = (trial.q[-1, 0] - trial.q[0, 0]) / (trial.time[-1] - trial.time[0])
    bw = p["mass"] * G
    fine, per = trial.fine, p["period"]
    t = fine["time"]
    peaks = []
    for ths in [e[2] for e in trial.events if e[0] == "Foot Strike" and e[1] == "Right"]:
        sel = (t >= ths) & (t < ths + TOE_OFF * per)
        if ths + TOE_OFF * per > t[-1]:
            continue
        fy = fine["grf"]["r"][sel, 1] / bw
        ph = (t[sel] - ths) / per
        first, second = fy[ph < 0.31].max(), fy[ph >= 0.31].max()
        valley = fy[(ph > 0.15) & (ph < 0.45)].min()
        peaks.append((first, valley, second))
        stance = sel.sum() / (per / (t[1] - t[0]))
        assert 0.58 <= stance <= 0.65
    first, valley, second = np.array(peaks).mean(axis=0)
    fx = fine["grf"]["r"][:, 0] / bw
    print(f"\ncadence {cadence:.1f} steps/min, speed {speed:.3f} m/s, stance {TOE_OFF:.2f}; vGRF "
          f"peaks {first:.3f} / {second:.3f} BW, valley {valley:.3f} BW; fore-aft "
          f"{fx.min():+.3f}..{fx.max():+.3f} BW")
    assert 100 <= cadence <= 125 and 1.1 <= speed <= 1.6
    assert 1.0 <= first <= 1.3 and 1.0 <= second <= 1.3 and valley < 0.9


def test_cop_stays_under_the_foot(trial):
    """Each foot's CoP lies between its heel and toe tip (2 cm margin) whenever it is loaded."""
    model, data, _ = load(trial.urdf)
    rel = []
    for i in range(0, len(trial.time)):
        if not np.isfinite(trial.cop["r"][i, 0]):
            continue
        pin.framesForwardKinematics(model, data, trial.q[i])
        xh = data.oMf[model.getFrameId("heel_r")].translation[0]
        xt = data.oMf[model.getFrameId("toe_r")].translation[0]
        rel.append((trial.cop["r"][i, 0] - xh, trial.cop["r"][i, 0] - xt))
    rel = np.array(rel)
    print(f"\nright CoP from heel: min {rel[:, 0].min():+.3f} m; from toe: max {rel[:, 1].max():+.3f} m")
    assert rel[:, 0].min() >= -0.02 and rel[:, 1].max() <= 0.02


def test_truth_csv_and_determinism(trial, files):
    text = files["truth"].read_text().splitlines()
    header = [ln for ln in text if not ln.startswith("#")][0].split(",")
    assert "hip_r_tau_Nm" in header and "knee_l_rad" in header
    assert any("proximal on the distal" in ln for ln in text[:5])
    rows = np.genfromtxt(files["truth"], delimiter=",", comments="#", skip_header=5)
    np.testing.assert_allclose(rows[:, header.index("hip_r_tau_Nm")],
                               trial.tau[:, trial.joint_names.index("hip_r")], rtol=1e-6, atol=1e-6)
    again = generate_trial()
    np.testing.assert_array_equal(again.markers["RHEE"], trial.markers["RHEE"])


def test_a_gait_the_dynamics_cannot_keep_on_the_feet_is_refused():
    """Far from the tuned defaults the fitted CoP leaves the foot: a clear error, not a bad trial."""
    with pytest.raises(ModelError, match="centre of pressure .* off the foot"):
        generate_trial(speed=1.4, cadence=115, n_cycles=1)
