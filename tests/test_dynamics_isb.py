"""ISB inverse-dynamics benchmark (van den Bogert & de Koning 1996): leg3 against the exact moments.

Gravity: the README states 9.81 m/s^2, but the swing phase (where the true moments are exactly 0,
a passive swing) says 9.80665: a one-parameter least-squares fit of g over swing rows 100-2900
gives 9.8066, and the swing RMS error at the hip falls from 0.0089 to 0.0046 N m. The test asserts
with the data's 9.80665 and prints the 9.81 figures beside them (with 9.81 the stance median at
the hip is 0.00505 N m, just over the 0.005 limit; everything else passes).
"""

import numpy as np
import pytest

from gaitdyn.anthropometry.scaling import Segment
from gaitdyn.dynamics import ContactLoad, inverse_dynamics, planar_state
from gaitdyn.models import leg3, load

SWING = slice(100, 2901)
STANCE = slice(3100, 5191)
JUMPS = (3146, 3194)


@pytest.fixture
def isb(shared_file):
    kin, frc, mom, fmg = (np.loadtxt(shared_file("data", "isb_invdyn", f"all.{e}"))
                          for e in ("kin", "frc", "mom", "fmg"))
    hip, knee, ankle, toe = kin[:, 0:2], kin[:, 2:4], kin[:, 4:6], kin[:, 6:8]
    lengths = [np.linalg.norm(d - p, axis=1) for p, d in ((hip, knee), (knee, ankle), (ankle, toe))]
    for L in lengths:  # rigid segments in the data: lengths constant to 1e-6 m
        assert np.ptp(L) < 1e-6
    Lt, Ls, Lf = (float(L.mean()) for L in lengths)
    segs = {
        "thigh": Segment("thigh", 6.85, Lt, 0.4323725 * Lt, (0.145361267,) * 3),
        "shank": Segment("shank", 2.86, Ls, 0.4334975 * Ls, (0.042996389,) * 3),
        # foot: ankle -> toe along the link's +X, CoM at the ankle
        "foot": Segment("foot", 1.00, Lf, 0.0, (0.0200,) * 3, ankle_from_heel=0.0, ankle_height=0.0),
    }

    def down(p, d):  # angle of p -> d from the downward vertical, CCW +
        return np.arctan2(d[:, 0] - p[:, 0], -(d[:, 1] - p[:, 1]))

    angles = np.unwrap(np.column_stack([down(hip, knee), down(knee, ankle),
                                        np.arctan2(toe[:, 1] - ankle[:, 1], toe[:, 0] - ankle[:, 0])]), axis=0)
    grf = ContactLoad("foot_r", force=frc[:, :2], cop=np.column_stack([frc[:, 2], np.zeros(len(frc))]))
    out = {}
    for g in (9.80665, 9.81):
        model = load(leg3(segs), gravity=(0.0, -g, 0.0)).model
        state = planar_state(model, 1e-4, hip, angles, method="central")
        r = inverse_dynamics(model, state.q, state.v, state.a, [grf])
        est = np.column_stack([r.residual[:, 2], r.moment("knee_r"), r.moment("ankle_r")])
        force_mag = np.linalg.norm(r.reaction_forces[:, :, :2], axis=2)  # hip (root), knee, ankle
        out[g] = (est - mom, force_mag - fmg)
    return out, mom, fmg


def _rms(x):
    return np.sqrt(np.mean(x**2, axis=0))


def _fmt(x):
    return " / ".join(f"{v:.5f}" for v in x)


def test_isb_moments_and_forces(isb):
    out, mom, fmg = isb
    assert mom[:3000].any() == False  # noqa: E712  (the swing is passive: true moments exactly 0)
    for g, (err, ferr) in sorted(out.items()):
        print(f"\nISB benchmark, g = {g} (hip / knee / ankle, N m)")
        print("  swing  RMS   ", _fmt(_rms(err[SWING])))
        print("  stance RMS   ", _fmt(_rms(err[STANCE])))
        print("  stance median", _fmt(np.median(np.abs(err[STANCE]), axis=0)))
        for row in JUMPS:
            w = slice(row - 5, row + 6)
            print(f"  rows {row}+-5: max |err| ", _fmt(np.abs(err[w]).max(axis=0)))
        keep = np.zeros(len(err), bool)
        keep[STANCE] = True
        for row in JUMPS:
            keep[row - 5: row + 6] = False
        print("  stance RMS without those 22 rows", _fmt(_rms(err[keep])))
        print("  |F| stance RMS / peak (%)", _fmt(100 * _rms(ferr[STANCE]) / fmg[STANCE].max(axis=0)))
    err, ferr = out[9.80665]
    assert (_rms(err[SWING]) <= [0.02, 0.005, 0.001]).all()
    assert (np.median(np.abs(err[STANCE]), axis=0) <= [0.005, 0.002, 0.001]).all()
    assert (_rms(err[STANCE]) <= [0.45, 0.25, 0.04]).all()
    assert (_rms(ferr[STANCE]) <= 1e-3 * fmg[STANCE].max(axis=0)).all()
    # the README's 9.81 also meets every limit but the hip's stance median (0.00505 N m)
    err81 = out[9.81][0]
    assert (_rms(err81[SWING]) <= [0.02, 0.005, 0.001]).all()
    assert (_rms(err81[STANCE]) <= [0.45, 0.25, 0.04]).all()
