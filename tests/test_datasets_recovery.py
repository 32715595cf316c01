"""Issue 9's acceptance: the moments pipeline recovers the synthetic trial's true moments."""

import pytest

import gaitdyn as gd
from gaitdyn.datasets import generate_trial, read_truth, recovery_errors, write_trial


@pytest.fixture
def written(synthetic_files):
    return synthetic_files


def test_unfiltered_pipeline_recovers_the_noise_free_truth(tmp_path):
    """Without marker noise or filter the pipeline is exact up to the sampling: markers at 400 Hz,
    whose second differences resolve the feet's impacts (at the default 100 Hz they straddle them:
    hip 4.6, knee 3.2, ankle 0.5 % RMS of peak, the error in the samples either side of each heel
    strike)."""
    files = write_trial(generate_trial(1.80, 72.6, "male", noise_mm=0.0, rate=400), tmp_path / "trial")
    errors = recovery_errors(gd.compute_moments(files["c3d"], options=gd.MomentsOptions(cutoff=None)),
                             read_truth(files["truth"]))
    print("unfiltered recovery, RMS % of peak:", {k: round(v, 2) for k, v in errors.items()})
    assert len(errors) == 6 and max(errors.values()) < 1.5


def test_default_filtering_recovers_the_truth_to_3_percent(written):
    """Issue 14: ``gaitdyn moments`` at its default 6 Hz on the demo trial (1 mm marker noise) is
    within 3 % RMS of each joint's true peak (measured: hip 2.90 / 2.71, knee 2.29 / 2.73, ankle
    1.89 / 1.84 %, right / left; with the other noise seeds 1-3 the hip reads 2.8-3.1 %). What is
    left is what a 6 Hz low-pass of the true moments misses (hip 1.3, knee 1.8, ankle 1.9 %; the
    pipeline gives that low-pass to 1.1 %) and the marker noise's share at the hip. Before stop 26,
    hip 4.6 and knee 5.1 %: the plates' wrench was filtered instead of each joint's share of the
    load, and the tracking gait's knee torque dipped by 18 N m within 40 ms of toe-off."""
    errors = recovery_errors(gd.compute_moments(written["c3d"]), read_truth(written["truth"]))
    print("6 Hz recovery, RMS % of peak:", {k: round(v, 2) for k, v in errors.items()})
    assert max(errors.values()) <= 3.0


def _against_filtered_truth(result, trial, cutoff):
    """RMS (% of the true peak) of ``result``'s moments minus the truth's low-passed at ``cutoff``,
    worst cycle per joint, over the cycles on a plate up to their ``kinetics_until``."""
    import numpy as np

    from gaitdyn.conventions import MOMENT_SIGNS
    from gaitdyn.processing.filters import butter

    smooth = butter(trial.tau, trial.params["rate"], cutoff=cutoff)
    worst = {}
    for cyc in (c for c in result.cycles if c.on_plate):
        sel = cyc.mask(result.time) & (result.time <= cyc.kinetics_until)
        for joint, (_, sign) in MOMENT_SIGNS.items():
            name = f"{joint}_{cyc.side.code}"
            k = trial.joint_names.index(name)
            err = result.moment(joint, cyc.side)[sel] - sign * smooth[sel, k]
            worst[name] = max(worst.get(name, 0.0),
                              100 * float(np.sqrt(np.mean(err**2)) / np.abs(trial.tau[sel, k]).max()))
    return worst


def test_at_6_hz_the_pipeline_gives_the_true_moments_low_passed_at_6_hz(tmp_path):
    """What the 6 Hz recovery misses is what a 6 Hz low-pass of the true moments misses: on a
    noise-free trial, ``gaitdyn moments`` (markers, joint centres, plates, each leg's share of the
    loads filtered) equals the synthetic truth's joint moments low-pass filtered at 6 Hz to 1.5 %
    of each joint's peak (measured: hip 1.0-1.1, knee 0.6-0.7, ankle 0.13-0.14 %; the hip's is the
    joint centre's, about 1 % against the truth low-passed at any cutoff from 6 to 12 Hz). The
    ankle tells the cutoff: 0.8 % against the truth low-passed at 5 Hz, 0.7 % at 8 Hz. Filtering
    the plates' wrench instead and applying it at the joints (before stop 26) missed the 6 Hz truth
    by 3.3-4.5 % at the hip and knee: the product of a filtered lever arm and a filtered force is
    not the filtered product where the force changes fast (heel strike) under a joint that moves."""
    import numpy as np

    trial = generate_trial(1.80, 72.6, "male", noise_mm=0.0)
    files = write_trial(trial, tmp_path / "trial")
    result = gd.compute_moments(files["c3d"])
    assert np.allclose(result.time, trial.time)
    at = {c: _against_filtered_truth(result, trial, c) for c in (5.0, 6.0, 8.0)}
    for c, worst in at.items():
        print(f"gaitdyn at 6 Hz against the truth low-passed at {c:g} Hz, RMS % of peak:",
              {k: round(v, 2) for k, v in worst.items()})
    assert len(at[6.0]) == 6 and max(at[6.0].values()) < 1.5
    ankle = {c: max(v for k, v in worst.items() if k.startswith("ankle")) for c, worst in at.items()}
    assert ankle[6.0] < 0.3 and ankle[5.0] > 0.6 and ankle[8.0] > 0.6


def _sd_ratios(result, suffix):
    """max/min over the sides of the mean (over the percents where it is defined) SD band of each
    variable ending in ``suffix`` (kinetic curves are NaN after a cycle's ``kinetics_until``)."""
    import numpy as np

    from gaitdyn.mocap.events import nan_mean_sd
    from gaitdyn.moments.outputs import cycle_curves

    sd = {}
    for name, sides in cycle_curves(result).items():
        if name.endswith(suffix):
            for side, rows in sides.items():
                sd.setdefault(name.replace(f"_{side.code}_", "_"), {})[side.code] = np.nanmean(nan_mean_sd(rows)[1])
    return {k: max(v.values()) / min(v.values()) for k, v in sd.items()}


def test_left_and_right_angle_sd_bands_agree_and_on_plate_cycles_are_on_plates(synthetic_trial, written):
    """Issue 15: the demo trial's left and right SD bands of the angles within a factor of 2, and every
    cycle called "on a plate" has its stance (strike to foot off) on one of the trial's plates, by the
    gait lab's truth."""
    result = gd.compute_moments(written["c3d"])
    ratios = _sd_ratios(result, "_deg")
    print("left/right SD ratios of the angles:", {k: round(v, 2) for k, v in ratios.items()})
    assert len(ratios) == 3 and max(ratios.values()) <= 2.0
    plates = [(p["side"], p["strike_time"], p["off_time"]) for p in synthetic_trial.plates]
    called = [c for c in result.cycles if c.on_plate]
    assert len(called) >= 4
    for c in called:
        assert any(s == c.side.code and abs(c.start - t0) < 0.03 and abs(c.foot_off - t1) < 0.03
                   for s, t0, t1 in plates), c


def test_left_and_right_moment_sd_bands_agree(written):
    """Issue 15: the demo trial's left and right SD bands of the joint moments within a factor of 2."""
    ratios = _sd_ratios(gd.compute_moments(written["c3d"]), "_moment_Nm_per_kg")
    print("left/right SD ratios of the moments:", {k: round(v, 2) for k, v in ratios.items()})
    assert len(ratios) == 3 and max(ratios.values()) <= 2.0


def test_kinetics_end_before_a_strike_off_the_plates(synthetic_trial, written):
    """A kinetic cycle whose next strike lands off the plates (by the gait lab's plate list) ends its
    kinetics 1 / (2 x 6 Hz) before it, says so, and its curves are NaN there; the others run to the end.
    Without this the left SD bands of the demo were 1.8-2.3x the right, from their last 5 % alone: a
    strike off the plates has the filtered markers' deceleration without the filtered load."""
    import numpy as np

    from gaitdyn.moments.outputs import cycle_curves

    result = gd.compute_moments(written["c3d"])
    strikes = [(p["side"], p["strike_time"]) for p in synthetic_trial.plates]
    kinetic = [c for c in result.cycles if c.on_plate]
    off_next = [c for c in kinetic if not any(s == c.side.code and abs(c.end - t) < 0.03 for s, t in strikes)]
    assert len(off_next) >= 1 and len(kinetic) - len(off_next) >= 3
    for c in kinetic:
        expected = c.end - 1 / 12 if c in off_next else None
        assert c.kinetic_end == (pytest.approx(expected, abs=1e-12) if expected else None), c
    for c in off_next:
        assert any(f"cycle {c.start:.2f}-{c.end:.2f} s: its next strike is off the plates" in n for n in result.notes)
        (rows,) = cycle_curves(result)[f"hip_{c.side.code}_extension_moment_Nm_per_kg"].values()
        last = rows[[k for k in kinetic if k.side is c.side].index(c)]
        pct = np.linspace(0, 100, 101)
        assert np.isnan(last[pct > 100 * (1 - 1 / 12 / c.duration) + 1e-9]).all()
        assert np.isfinite(last[pct < 100 * (1 - 1 / 12 / c.duration) - 1]).all()


def test_plate_events_are_the_gait_labs_to_a_millisecond(synthetic_trial, written):
    """Strikes and offs timed on the plates' 1 kHz force, against the gait lab's own (its contact force
    crossing 20 N). On the 100 Hz force the strikes came out 3-6 ms early (a steep, convex rise
    interpolated between samples 10 ms apart)."""
    from gaitdyn.mocap.events import plate_events

    found = plate_events(gd.read_trial(written["c3d"]))
    truth = [(lab, p[key]) for p in synthetic_trial.plates
             for lab, key in (("Foot Strike", "strike_time"), ("Foot Off", "off_time"))]
    assert len(truth) >= 8 and len(found) == len(truth)
    for lab, t in truth:
        near = [e for e in found if e.label == lab and abs(e.time - t) < 0.05]
        assert len(near) == 1 and abs(near[0].time - t) < 1e-3, (lab, t, near)


def _unmeasured(result, truth, side):
    """Frames where the truth's foot carries more than 5 % of body weight and the plates under 1 %."""
    import numpy as np

    weight = result.mass * 9.80665
    true_fy = np.interp(result.time, truth["time_s"], truth[f"grf_{side.code}_y_N"])
    return (true_fy > 0.05 * weight) & (result.loads[side].force[:, 1] < 0.01 * weight)


def test_a_leg_standing_off_the_plates_has_no_kinetics_in_moments_csv(written, tmp_path):
    """Wherever the gait lab's truth has a foot carrying load that no plate measures, that leg's
    moments, reactions and ground reaction in ``moments.csv`` are NaN, and the console says so;
    wherever they are numbers, they are within 0.3 N m/kg of the truth (measured: at most 0.21, at
    heel strikes); the trial's first and last 83 ms are NaN too (the filter's end effect: up to 0.36
    there). Before, the leg came out as if in swing there, without a word:
    the demo's left hip, knee and ankle moments 1.25, 0.62 and 1.41 N m/kg off the truth."""
    import numpy as np

    from gaitdyn.conventions import MOMENT_SIGNS

    result = gd.compute_moments(written["c3d"])
    truth = read_truth(written["truth"])
    masked = 0
    for side in result.sides:
        k = side.code
        unmeasured = _unmeasured(result, truth, side)
        for name in (f"knee_{k}_extension_moment_Nm", f"hip_{k}_reaction_Fy_N", f"grf_{k}_Fy_N"):
            assert np.isnan(result.columns[name][unmeasured]).all(), name
        masked += unmeasured.sum()
        known = np.isfinite(result.columns[f"knee_{k}_extension_moment_Nm"])
        assert known.mean() > 0.6
        ends = (result.time < result.time[0] + 1 / 12 - 1e-9) | (result.time > result.time[-1] - 1 / 12 + 1e-9)
        assert not known[ends].any()
        for joint, (_, sign) in MOMENT_SIGNS.items():
            true = sign * np.interp(result.time, truth["time_s"], truth[f"{joint}_{k}_tau_Nm"])
            error = np.abs(result.moment(joint, side) - true)[known] / result.mass
            print(f"{joint}_{k}: largest error where known {error.max():.3f} N m/kg")
            assert error.max() < 0.3, (joint, k, error.max())
    assert masked > 20  # the demo's left foot stands off the plates at its first and last stances
    assert any("Left: 2 stance(s) off the plates" in n for n in result.notes)
    out = tmp_path / "res"
    result.save(out)
    table = np.genfromtxt(out / "moments.csv", delimiter=",", names=True)
    assert np.array_equal(np.isnan(table["knee_l_extension_moment_Nm"]),
                          np.isnan(result.columns["knee_l_extension_moment_Nm"]))


def test_the_opensim_round_trip_keeps_a_stance_off_the_plates_unknown(written, tmp_path):
    """``gaitdyn moments --ik ik.mot --grf grf.mot --urdf model.urdf`` on a run's own outputs: grf.mot
    has zeros where no plate measured a foot, which read as swing. The stances come from the model's
    heel and toe (Zeni) where no force says, so that every frame where the truth's foot carries load
    that no plate measures is NaN here too, and every frame the C3D run left NaN; elsewhere the
    numbers are those of the C3D run that filters the plates' wrench (``load_filter="wrench"``:
    its moments are the inverse dynamics of the written, filtered, ground reaction)."""
    import numpy as np

    from gaitdyn.errors import FileFormatError
    from gaitdyn.moments.pipeline import compute_moments_opensim

    result = gd.compute_moments(written["c3d"], load_filter="wrench")
    out = tmp_path / "res"
    result.save(out)
    again = compute_moments_opensim(out / "ik.mot", out / "grf.mot", out / "model.urdf", mass=result.mass)
    truth = read_truth(written["truth"])
    for side in result.sides:
        k = side.code
        unmeasured = _unmeasured(again, truth, side)
        for name in (f"knee_{k}_extension_moment_Nm", f"hip_{k}_reaction_Fy_N", f"ankle_{k}_plantarflexion_moment_Nm"):
            assert np.isnan(again.columns[name][unmeasured]).all(), name
            both = np.isfinite(again.columns[name]) & np.isfinite(result.columns[name])
            assert both.mean() > 0.6
            assert np.abs(again.columns[name][both] - result.columns[name][both]).max() < 1e-5, name
            # ik.mot says it was filtered at 6 Hz: the filter's margins and the trial's ends are NaN too
            # (the model's heel and toe time the unmeasured stances up to 50 ms from the markers')
            assert np.isnan(again.columns[name][np.isnan(result.columns[name])]).all(), name
    assert any("Left: 2 stance(s) off the plates" in n for n in again.notes)
    assert any("first and last 83 ms" in n for n in again.notes)
    ik = out / "ik.mot"
    ik.write_text(ik.read_text().replace("gaitdyn_lowpass_hz=6", "gaitdyn_lowpass_hz=fast"))
    with pytest.raises(FileFormatError, match="gaitdyn_lowpass_hz='fast'"):
        compute_moments_opensim(ik, out / "grf.mot", out / "model.urdf", mass=result.mass)
