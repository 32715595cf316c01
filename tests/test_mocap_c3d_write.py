"""The C3D writer against two independent readers: gaitdyn's (ezc3d) and the PyPI ``c3d`` package."""

import numpy as np
import pytest

from gaitdyn.errors import InputShapeError
from gaitdyn.mocap.c3d import read_c3d
from gaitdyn.mocap.c3d_write import write_c3d

RATE, RATIO = 100.0, 4


def _c3d_package(path):
    """Rates, labels, points (N, M, 3) mm, analogs (n_ch, N * ratio), events and subject per ``c3d``."""
    import c3d

    with open(path, "rb") as fh:
        r = c3d.Reader(fh)
        frames = list(r.read_frames(copy=True))
        out = dict(
            point_rate=r.point_rate, analog_rate=r.analog_rate, frame_count=r.frame_count,
            labels=[s.strip() for s in r.point_labels], analog_labels=[s.strip() for s in r.analog_labels],
            points=np.stack([p[:, :3] for _, p, _ in frames]), residual=np.stack([p[:, 3] for _, p, _ in frames]),
            analogs=np.concatenate([a for _, _, a in frames], axis=1) if r.analog_used else None,
        )
        if r.get("EVENT") is not None:
            out["events"] = list(zip([s.strip() for s in r.get("EVENT:LABELS").string_array],
                                     [s.strip() for s in r.get("EVENT:CONTEXTS").string_array],
                                     r.get("EVENT:TIMES").float_array[:, 1], strict=True))
        if r.get("PROCESSING") is not None:
            out["mass"] = r.get("PROCESSING:Bodymass").float_value
            out["height"] = r.get("PROCESSING:Height").float_value
    return out


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    n = 120
    t = np.arange(n) / RATE
    markers = {"LHEE": np.c_[0.5 + 1.2 * t, 0.1 + 0 * t, 0.05 + 0.02 * np.sin(2 * np.pi * t)],
               "RTOE": np.c_[0.7 + 1.2 * t, -0.1 + 0 * t, 0.03 + 0 * t]}
    markers["RTOE"][30:35] = np.nan  # a gap
    ta = np.arange(n * RATIO) / (RATE * RATIO)
    analogs = {"Fz1": -700.0 + 50 * np.sin(2 * np.pi * 3 * ta), "EMG": 0.001 * np.cos(2 * np.pi * 40 * ta)}
    events = [("Foot Strike", "Right", 0.12), ("Foot Off", "Left", 0.57)]
    path = write_c3d(tmp_path_factory.mktemp("w") / "trial.c3d", markers, RATE, analogs=analogs,
                     analog_rate=RATE * RATIO, analog_units={"Fz1": "N", "EMG": "V"}, events=events,
                     subject_mass=68.5, subject_height=1.74)
    return path, markers, analogs, events


def test_round_trip_gaitdyn_reader(written):
    path, markers, analogs, events = written
    tr = read_c3d(path)
    assert tr.point_rate == RATE and tr.analog_rate == RATE * RATIO
    assert sorted(tr.markers) == sorted(markers)
    for lab, xyz in markers.items():
        np.testing.assert_array_equal(np.isnan(tr.markers[lab]), np.isnan(xyz))
        np.testing.assert_allclose(tr.markers[lab], xyz, atol=1e-6)  # float32 mm
    for lab, x in analogs.items():
        np.testing.assert_allclose(tr.analogs[lab], x, rtol=1e-6, atol=1e-9)
    assert tr.analog_units == {"Fz1": "N", "EMG": "V"}
    assert [(e.label, e.context) for e in tr.events] == [(e[0], e[1]) for e in events]
    np.testing.assert_allclose([e.time for e in tr.events], [e[2] for e in events], atol=1e-6)
    assert tr.subject_mass == pytest.approx(68.5) and tr.subject_height == pytest.approx(1.74)


def test_round_trip_c3d_package(written):
    path, markers, analogs, events = written
    r = _c3d_package(path)
    assert r["point_rate"] == RATE and r["analog_rate"] == RATE * RATIO and r["frame_count"] == 120
    assert r["labels"] == list(markers) and r["analog_labels"] == list(analogs)
    for i, xyz in enumerate(markers.values()):
        missing = np.isnan(xyz).any(axis=1)
        np.testing.assert_array_equal(r["residual"][:, i] < 0, missing)
        np.testing.assert_allclose(r["points"][~missing, i], xyz[~missing] * 1000.0, atol=1e-3)
    np.testing.assert_allclose(r["analogs"], np.stack(list(analogs.values())), rtol=1e-6, atol=1e-9)
    assert [e[:2] for e in r["events"]] == [e[:2] for e in events]
    np.testing.assert_allclose([e[2] for e in r["events"]], [e[2] for e in events], atol=1e-6)
    assert r["mass"] == pytest.approx(68.5) and r["height"] == pytest.approx(1740.0)


def test_long_trial_past_the_16_bit_header(tmp_path):
    """70,000 frames: more than the header's 16-bit frame field; TRIAL:ACTUAL_*_FIELD carry the count."""
    n = 70_000
    k = np.arange(n, dtype=float)
    markers = {"M": np.c_[k * 1e-3, -k * 1e-3, np.full(n, 0.5)]}  # frame index encoded in mm
    analogs = {"A": np.repeat(k, 2), "B": -np.repeat(k, 2)}  # two: ezc3d stores a 1-element OFFSET as a scalar,
    # which the c3d package refuses
    path = write_c3d(tmp_path / "long.c3d", markers, 200.0, analogs=analogs, analog_rate=400.0)
    r = _c3d_package(path)
    assert r["frame_count"] == n and r["points"].shape == (n, 1, 3)
    np.testing.assert_array_equal(r["points"][:, 0, 0], k)  # every frame, in order, none repeated
    np.testing.assert_array_equal(r["points"][:, 0, 1], -k)
    np.testing.assert_array_equal(r["analogs"], np.stack(list(analogs.values())))


@pytest.mark.xfail(strict=True, reason="ezc3d 1.7.2 reads at most 65,535 frames (it ignores TRIAL:ACTUAL_END_FIELD); "
                                       "read_c3d must read the frames past it")
def test_long_trial_gaitdyn_reader(tmp_path):
    n = 70_000
    k = np.arange(n, dtype=float)
    path = write_c3d(tmp_path / "long.c3d", {"M": np.c_[k * 1e-3, -k * 1e-3, np.full(n, 0.5)]}, 200.0)
    tr = read_c3d(path)
    assert tr.markers["M"].shape == (n, 3)
    np.testing.assert_allclose(tr.markers["M"][:, 0], k * 1e-3, atol=1e-6)


def test_refusals(tmp_path):
    with pytest.raises(InputShapeError, match="same N"):
        write_c3d(tmp_path / "a.c3d", {"A": np.zeros((5, 3)), "B": np.zeros((6, 3))}, 100.0)
    with pytest.raises(InputShapeError, match="integer ratio"):
        write_c3d(tmp_path / "a.c3d", {"A": np.zeros((5, 3))}, 100.0, analogs={"x": np.zeros(12)}, analog_rate=250.0)
    with pytest.raises(InputShapeError, match="6 analog channels"):
        write_c3d(tmp_path / "a.c3d", {"A": np.zeros((5, 3))}, 100.0, analogs={"Fx1": np.zeros(5)},
                  plates=[dict(corners=np.zeros((4, 3)), origin=np.zeros(3), channels=["Fx1"])])
    assert not list(tmp_path.iterdir())  # nothing partial left behind
