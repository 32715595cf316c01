"""Stances off the plates (gaitdyn.moments.stances) on hand-made events and contacts."""

import numpy as np

from gaitdyn.conventions import Side
from gaitdyn.mocap.trial import Event
from gaitdyn.moments.contacts import FootLoads
from gaitdyn.moments.stances import mask_unmeasured, stance_spans, trial_ends, unmeasured_stances

TIME = np.arange(301) / 100.0  # 0-3 s at 100 Hz


def _events(side, strikes, offs):
    return ([Event("Foot Strike", side.value, t) for t in strikes]
            + [Event("Foot Off", side.value, t) for t in offs])


def _loads(*contacts):
    n = len(TIME)
    return FootLoads(np.zeros((n, 3)), np.full((n, 3), np.nan), np.zeros((n, 3)), list(contacts))


def test_stances_from_strikes_and_offs_whatever_the_trial_cuts():
    # a stance from before the trial, two strikes with no foot off between them, one to the end
    assert stance_spans([0.5, 1.2, 2.4], [0.2, 0.9], 0.0, 3.0) == [(0.0, 0.2), (0.5, 0.9), (1.2, 2.4), (2.4, 3.0)]
    # a foot off after the trial's end is the stance's end (unmeasured_stances clips it)
    assert stance_spans([2.4], [3.1], 0.0, 3.0) == [(2.4, 3.1)]
    assert stance_spans([], [], 0.0, 3.0) == []


def test_only_the_stances_no_plate_covers_are_unknown_widened_by_the_lead():
    right = Side.RIGHT
    events = _events(right, [0.5, 1.6], [1.1, 2.2])
    # a clean contact 0.49-1.12 s covers the first stance; the second (1.6-2.2 s) is beside the plates
    spans = unmeasured_stances(events, {right: _loads((0, 49, 112, True))}, TIME, [right], lead=1 / 12)
    assert spans[right] == [(1.6 - 1 / 12, 2.2 + 1 / 12)]
    # a contact shared with the other foot (not clean) covers nothing
    spans = unmeasured_stances(events, {right: _loads((0, 49, 112, False))}, TIME, [right], lead=0.0)
    assert spans[right] == [(0.5, 1.1), (1.6, 2.2)]
    # one cut by the trial's end covers the stance it ends, unless the other foot shares its plate
    cut = _loads((0, 249, 300, False))
    assert unmeasured_stances(_events(right, [2.5], []), {right: cut}, TIME, [right], 0.0)[right] == []
    cut.shared.append((0, 249, 300))
    assert unmeasured_stances(_events(right, [2.5], []), {right: cut}, TIME, [right], 0.0)[right] == [(2.5, 3.0)]
    # events outside the kept frames span nothing
    spans = unmeasured_stances(_events(right, [3.4], [3.9]), {right: _loads()}, TIME, [right], lead=1 / 12)
    assert spans[right] == []


def test_masking_touches_only_that_sides_kinetics():
    from types import SimpleNamespace

    n = len(TIME)
    columns = {"knee_r_extension_moment_Nm": np.ones(n), "knee_l_extension_moment_Nm": np.ones(n),
               "knee_r_flexion_deg": np.ones(n), "grf_r_Fy_N": np.ones(n)}
    inverse = {"body7": SimpleNamespace(joint_names=["knee_r", "knee_l"], reaction_joint_names=["root", "knee_r"],
                                        moments=np.ones((n, 2)), reaction_forces=np.ones((n, 2, 2)),
                                        residual=np.ones((n, 3)))}
    out = mask_unmeasured(columns, inverse, TIME, {Side.RIGHT: [(1.0, 1.5)], Side.LEFT: []})
    inside = (TIME >= 1.0) & (TIME <= 1.5)
    for name in ("knee_r_extension_moment_Nm", "grf_r_Fy_N"):
        assert np.isnan(out[name][inside]).all() and np.isfinite(out[name][~inside]).all()
    assert np.isfinite(out["knee_l_extension_moment_Nm"]).all() and np.isfinite(out["knee_r_flexion_deg"]).all()
    assert np.isfinite(columns["knee_r_extension_moment_Nm"]).all()  # the caller's columns are not changed
    res = inverse["body7"]
    assert np.isnan(res.moments[inside, 0]).all() and np.isfinite(res.moments[:, 1]).all()
    assert np.isnan(res.reaction_forces[inside, 1]).all() and np.isfinite(res.reaction_forces[:, 0]).all()
    assert np.isnan(res.residual[inside]).all() and np.isfinite(res.residual[~inside]).all()
    assert trial_ends(TIME, 0.0) == [] and trial_ends(TIME, 0.1) == [(0.0, 0.1), (2.9, 3.0)]


def test_force_contacts_of_per_foot_reactions():
    """A load running from the first frame is a contact cut by the trial (no strike, not clean); one
    shorter than 0.1 s is noise; the others give a strike and a foot off at their first and last frames."""
    from gaitdyn.moments.stances import force_contacts

    t = np.arange(300) / 100.0
    right, left = np.zeros((300, 3)), np.zeros((300, 3))
    right[:50, 1] = 600.0  # cut by the trial's start
    right[120:180, 1] = 700.0
    left[200:205, 1] = 300.0  # 50 ms: noise
    left[210:300, 1] = 650.0  # cut by the end
    loads = {Side.RIGHT: FootLoads(right, np.zeros((300, 3)), np.zeros((300, 3))),
             Side.LEFT: FootLoads(left, np.zeros((300, 3)), np.zeros((300, 3)))}
    events = force_contacts(loads, t)
    assert [(e.label, e.context, round(e.time, 2)) for e in events] == [
        ("Foot Off", "Right", 0.49), ("Foot Strike", "Right", 1.2), ("Foot Off", "Right", 1.79),
        ("Foot Strike", "Left", 2.1)]
    assert loads[Side.RIGHT].contacts == [(0, 0, 49, False), (0, 120, 179, True)]
    assert loads[Side.LEFT].contacts == [(1, 210, 299, False)]
