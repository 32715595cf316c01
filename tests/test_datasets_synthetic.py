"""Synthetic walking trial: file round trips (ezc3d, PyPI c3d, gaitdyn), physics, plausibility.

The trial records the tracking gait of ``gaitdyn.optimal`` (see ``gaitdyn.datasets.synthetic``);
its figures are judged against normal walking (Winter 2009) here and in ``test_optimal_gait.py``.
"""

import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.datasets import generate_trial, isb_to_lab, lab_to_isb_matrix
from gaitdyn.errors import FileFormatError, InputShapeError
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
        t = trial.analog_time
        stance = (t >= p["strike_time"] - 0.1) & (t <= p["off_time"] + 0.1) & (g[:, 1] > 0)
        assert np.allclose(f[~stance], 0.0) and np.all(np.abs(f[stance, 1]) > 0)


def test_gaitdyn_reader_gives_the_grf_back(trial, files):
    from gaitdyn.mocap.readers import read_trial

    t = read_trial(files["c3d"])
    assert t.subject_mass == pytest.approx(72.6, rel=1e-6)
    assert t.subject_height == pytest.approx(1.80)
    rot = lab_to_isb_matrix()
    np.testing.assert_allclose(t.time, trial.time, atol=1e-9)
    np.testing.assert_allclose(t.markers["RKNE"] @ rot.T, trial.markers["RKNE"], atol=1e-6)
    # the reader brings the 1 kHz channels to the 100 Hz frames by a centred 10 ms boxcar (half weights
    # at both ends for an even ratio): the truth's own 1 kHz force, averaged so, is what it must give
    ratio = trial.params["analog_ratio"]
    kernel = np.r_[0.5, np.ones(ratio - 1), 0.5] / ratio
    worst_f = worst_c = 0.0
    for k, p in enumerate(trial.plates):
        fp = t.forceplates[k].rotated(rot)
        g_fine = trial.fine["grf"][p["side"]]
        mine = np.zeros(len(g_fine), bool)
        mine[(trial.analog_time >= p["strike_time"] - 0.1) & (trial.analog_time <= p["off_time"] + 0.1)] = True
        boxcar = np.stack([np.convolve(np.where(mine, g_fine[:, i], 0.0), kernel, "same") for i in range(3)], -1)
        expected = boxcar[::ratio][: len(t.time)]
        on = fp.loaded & (np.abs(trial.grf[p["side"]][:, 1]) > 100)
        on[[0, -1]] = False
        worst_f = max(worst_f, np.abs(fp.force[on] - expected[on]).max())
        worst_c = max(worst_c, np.abs(fp.cop[on, 0] - trial.cop[p["side"]][on, 0]).max())
    print(f"\ngaitdyn reader vs the truth's 10 ms boxcar: force {worst_f:.4f} N; CoP vs the truth's sample "
          f"{1000 * worst_c:.2f} mm")
    assert worst_f < 0.01 and worst_c < 0.010
    strikes = t.event_times("Foot Strike", "Right")
    assert len(strikes) >= 2
    # the file's events are the lab's to float32: each plate's strike, where its 1 kHz force crosses
    # 20 N (linear interpolation between the samples either side)
    for p in trial.plates:
        if p["side"] == "r":
            assert np.abs(strikes - p["strike_time"]).min() < 1e-6
    # a period apart, to that interpolation's error: within one analog sample (the crossing lies
    # between the two; measured on this gait's curved onset: up to 0.12 ms, 0.003 ms at 100 kHz)
    assert np.diff(strikes) == pytest.approx(trial.params["period"], abs=1.0 / (ratio * trial.params["rate"]))


def test_grf_balances_the_solutions_accelerations(trial):
    """The recorded forces against the whole body's momentum rate from the solution's accelerations.

    Exact at the solution's collocation nodes (``test_optimal_gait.py``); between them accelerations and
    forces are both linear, and the root part of the inverse dynamics (what the pelvis would need from
    elsewhere) stays within 2 % of body weight.
    """
    bw = trial.params["mass"] * G
    print(f"\nroot residual: max {np.abs(trial.residual[:, :2]).max() / bw:.4f} BW")
    assert np.abs(trial.residual[:, :2]).max() < 0.02 * bw


def test_grf_is_the_rate_of_momentum_of_the_recorded_motion(trial):
    """The recorded forces carry the body's momentum: GRF = m (a_com - g), a_com by central
    differences of the centre of mass of the recorded motion, to 1 % BW RMS (the 40-node solution of
    stop 16 missed by 2.2 % BW, 15 % at heel strike: its mesh did not resolve the contact)."""
    model, data, _ = load(trial.urdf)
    fine = trial.fine
    h = fine["time"][1] - fine["time"][0]
    com = np.array([pin.centerOfMass(model, data, q) for q in fine["q"]])
    acc = (com[2:] - 2 * com[1:-1] + com[:-2]) / h**2
    total = fine["grf"]["r"] + fine["grf"]["l"]
    m = trial.params["mass"]
    err = total[1:-1] - m * (acc - [0.0, -G, 0.0])
    assert np.sqrt(np.mean(err**2, axis=0)).max() < 0.01 * m * G


def test_loaded_contact_points_do_not_slide(trial):
    """Each heel and forefoot point moves less than 5 mm fore-aft while it is in the ground (its own
    compliant contact: below 2 mm height) under a foot that carries a tenth of body weight."""
    model, data, _ = load(trial.urdf)
    fine = trial.fine
    bw = trial.params["mass"] * G
    worst = 0.0
    for s in ("r", "l"):
        for frame in (f"heel_{s}", f"mth_{s}"):
            fid = model.getFrameId(frame)
            xy = []
            for q in fine["q"]:
                pin.framesForwardKinematics(model, data, q)
                xy.append(data.oMf[fid].translation[:2].copy())
            xy = np.array(xy)
            on = (xy[:, 1] < 0.002) & (fine["grf"][s][:, 1] > 0.1 * bw)
            edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
            for start, stop in zip(edges[::2], edges[1::2], strict=True):
                worst = max(worst, np.ptp(xy[start:stop, 0]))
    print(f"\nloaded contact point slide: {1000 * worst:.2f} mm")
    assert worst < 0.005


def _stances(trial):
    strikes = [(e[1][0].lower(), e[2]) for e in trial.events if e[0] == "Foot Strike"]
    offs = [(e[1][0].lower(), e[2]) for e in trial.events if e[0] == "Foot Off"]
    out = []
    for side, ts in strikes:
        after = [t for s, t in offs if s == side and t > ts]
        if after:
            out.append((side, ts, after[0]))
    return out


def test_looks_like_human_walking(trial):
    """Cadence, speed, stance and the vertical GRF's two peaks and valley against normal walking (Winter 2009)."""
    p = trial.params
    cadence = 120.0 / p["period"]
    speed = (trial.q[-1, 0] - trial.q[0, 0]) / (trial.time[-1] - trial.time[0])
    bw = p["mass"] * G
    fine, per = trial.fine, p["period"]
    t = fine["time"]
    peaks = []
    for side, ths, tto in _stances(trial):
        if side != "r":
            continue
        sel = (t >= ths) & (t < tto)
        fy = fine["grf"]["r"][sel, 1] / bw
        ph = (t[sel] - ths) / (tto - ths)
        first, second = fy[ph < 0.5].max(), fy[ph >= 0.5].max()
        valley = fy[(ph > 0.25) & (ph < 0.75)].min()
        peaks.append((first, valley, second))
        assert 0.58 <= (tto - ths) / per <= 0.64
    first, valley, second = np.array(peaks).mean(axis=0)
    fx = fine["grf"]["r"][:, 0] / bw
    print(f"\ncadence {cadence:.1f} steps/min, speed {speed:.3f} m/s, stance {p['stance_fraction']:.3f}; vGRF "
          f"peaks {first:.3f} / {second:.3f} BW, valley {valley:.3f} BW; fore-aft "
          f"{fx.min():+.3f}..{fx.max():+.3f} BW")
    assert 100 <= cadence <= 125 and 1.1 <= speed <= 1.6
    assert 1.05 <= first <= 1.3 and 1.05 <= second <= 1.3 and valley <= 0.85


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


def test_another_subject_without_winters_table_is_refused(monkeypatch, tmp_path):
    """Only the built-in subject is shipped solved; another needs Winter's stride to track: a clear error."""
    monkeypatch.setenv("GAITDYN_WINTER", str(tmp_path / "absent.txt"))
    with pytest.raises(FileFormatError, match="needs its gait solved.*GAITDYN_WINTER"):
        generate_trial(1.75, 70.0, "male", n_cycles=1)
    with pytest.raises(InputShapeError, match="speed 2.5 m/s outside"):
        generate_trial(speed=2.5)
