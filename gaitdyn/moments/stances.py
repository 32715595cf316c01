"""Stances off the force plates: where a leg's kinetics are not known, made NaN rather than left wrong.

A foot standing on the floor beside the plates carries up to a body weight that no plate measures.
Inverse dynamics with a zero load there gives that leg's moments and reactions as if it were in
swing: numbers of the right size that are wrong (a stance knee extensor moment of 0.5 N·m/kg comes
out near zero). So, per side, every stance (a foot strike to the next foot off, from the trial's
events) that no plate contact of that foot covers (:func:`gaitdyn.moments.contacts.plate_cover`:
a clean contact, or one the trial's start or end cuts and no other foot shares, from the strike
to the foot off within 30 ms) makes that side's kinetic columns (joint moments, joint reactions, ground reaction and
centre of pressure) NaN over the stance, widened on both sides by the low-pass filter's response
(:func:`gaitdyn.mocap.plate_filter.response_time`: the filtered kinematics feel the unmeasured
impact that long before the strike and the push-off that long after the foot off). The moments of
the other leg are untouched: a leg's joint moments depend only on the loads distal to it.

The first and last ``lead`` of the trial are NaN for both legs too: there the filtered and
differentiated coordinates have the filter's end effect (in the demo trial the swinging right leg's
hip moment 0.28 and 0.36 N·m/kg off its truth at the first and last frames, against at most 0.21
anywhere else).

Examples
--------
>>> stance_spans([1.0, 2.1], [1.6], 0.0, 3.0)
[(1.0, 1.6), (2.1, 3.0)]
>>> stance_spans([1.0], [0.4, 1.6], 0.0, 3.0)
[(0.0, 0.4), (1.0, 1.6)]
"""

from __future__ import annotations

import numpy as np

from gaitdyn.conventions import CONTACT_N, parse_column, parse_joint
from gaitdyn.mocap.events import MIN_CONTACT_S
from gaitdyn.mocap.plate_filter import response_time
from gaitdyn.mocap.trial import Event
from gaitdyn.moments.contacts import plate_cover
from gaitdyn.processing.runs import runs

__all__ = ["force_contacts", "is_kinetic", "mask_off_plate", "mask_unmeasured", "stance_spans", "trial_ends",
           "unmeasured_stances"]


def is_kinetic(name: str) -> bool:
    """Whether a result column depends on the ground loads: moments, reactions, ground reaction, CoP."""
    col = parse_column(name)
    return col.subject in ("grf", "cop") or "moment" in col.quantity or col.quantity.startswith("reaction")


def stance_spans(strikes, offs, t_first: float, t_last: float) -> list[tuple[float, float]]:
    """``(start, end)`` of each stance, s: a strike to the first foot off after it.

    A foot off before the first strike ends a stance that began before the trial (``t_first``); a
    strike with no foot off after it (before the next strike) stands to the trial's end (``t_last``)
    or the next strike.
    """
    strikes, offs = np.sort(np.asarray(strikes, float)), np.sort(np.asarray(offs, float))
    spans = []
    if offs.size and (not strikes.size or offs[0] < strikes[0]):
        spans.append((float(t_first), float(offs[0])))
    for k, strike in enumerate(strikes):
        nxt = strikes[k + 1] if k + 1 < strikes.size else np.inf
        later = offs[(offs > strike) & (offs < nxt)]
        spans.append((float(strike), float(later[0]) if later.size else float(min(nxt, t_last))))
    return spans


def unmeasured_stances(events, loads, time, sides, lead: float) -> dict:
    """Per side, the ``(from, to)`` spans (s) where its kinetics are unknown: stances off the plates ± ``lead``.

    Parameters
    ----------
    events : list of Event
        The trial's gait events (``Foot Strike`` / ``Foot Off``, context the side's name).
    loads : dict of Side to FootLoads
    time : ndarray, shape (N,)
        s.
    sides : iterable of Side
    lead : float
        s, the filter's response (0 unfiltered).

    Returns
    -------
    dict of Side to list of (float, float)
    """
    out = {}
    for side in sides:
        strikes = [e.time for e in events if e.label == "Foot Strike" and e.context == side]
        offs = [e.time for e in events if e.label == "Foot Off" and e.context == side]
        covered = plate_cover(loads[side], time, cut=True)
        spans = [(a, b) for a, b in stance_spans(strikes, offs, time[0], time[-1]) if not covered(a, b)]
        clipped = [(max(a - lead, float(time[0])), min(b + lead, float(time[-1]))) for a, b in spans]
        out[side] = [(a, b) for a, b in clipped if b > a]  # an event outside the kept frames spans none
    return out


def force_contacts(loads: dict, time) -> list[Event]:
    """Contacts and gait events from ground reactions given per foot (an OpenSim force file), not per plate.

    Each foot's intervals with a vertical force above :data:`~gaitdyn.conventions.CONTACT_N` and at
    least :data:`~gaitdyn.mocap.events.MIN_CONTACT_S` long (as :func:`~gaitdyn.mocap.events.plate_events`)
    become its :attr:`~gaitdyn.moments.contacts.FootLoads.contacts` (clean unless the trial's first
    or last frame cuts them; set in place), and their first and last frames its ``Foot Strike`` and
    ``Foot Off`` events (none where the trial cuts them).

    Parameters
    ----------
    loads : dict of Side to FootLoads
    time : ndarray, shape (N,)
        s.

    Returns
    -------
    list of Event

    Examples
    --------
    >>> from gaitdyn.conventions import Side
    >>> from gaitdyn.moments.contacts import FootLoads
    >>> t = np.arange(100) / 50.0
    >>> f = np.zeros((100, 3)); f[20:60, 1] = 700.0
    >>> loads = {Side.RIGHT: FootLoads(f, np.zeros((100, 3)), np.zeros((100, 3)))}
    >>> [(e.label, e.time) for e in force_contacts(loads, t)], loads[Side.RIGHT].contacts
    ([('Foot Strike', 0.4), ('Foot Off', 1.18)], [(0, 20, 59, True)])
    """
    time = np.asarray(time, float)
    last = len(time) - 1
    events = []
    for index, (side, foot) in enumerate(loads.items()):
        kept = [(a, b) for a, b in runs(foot.force[:, 1] > CONTACT_N) if time[b] - time[a] >= MIN_CONTACT_S]
        foot.contacts = [(index, a, b, a > 0 and b < last) for a, b in kept]
        for a, b in kept:
            if a > 0:
                events.append(Event("Foot Strike", side.value, float(time[a])))
            if b < last:
                events.append(Event("Foot Off", side.value, float(time[b])))
    return sorted(events, key=lambda e: e.time)


def mask_off_plate(columns: dict, inverse: dict, time, events, loads, sides, cutoff,
                   notes: list) -> tuple[dict, dict]:
    """``columns`` with the kinetics NaN over each stance off the plates and the trial's ends; a note for each.

    The spans are :func:`unmeasured_stances` of every side in ``loads`` and :func:`trial_ends`,
    both widened by the filter's :func:`~gaitdyn.mocap.plate_filter.response_time` at ``cutoff``
    (Hz, None: unfiltered); ``inverse`` is masked in place (:func:`mask_unmeasured`). Notes name
    the spans of the ``sides`` reported. Returns the masked columns and the unmeasured stances
    (side -> spans, s), from which a cycle's kinetics end (:func:`kinetic_end`).
    """
    lead = response_time(cutoff)
    unmeasured = unmeasured_stances(events, loads, time, tuple(loads), lead)
    ends = trial_ends(time, lead)
    columns = mask_unmeasured(columns, inverse, time, {s: unmeasured[s] + ends for s in loads})
    for s in sides:
        if unmeasured[s]:
            spans = ", ".join(f"{a:.2f}-{b:.2f}" for a, b in unmeasured[s])
            notes.append(f"{s.value}: {len(unmeasured[s])} stance(s) off the plates: this leg's kinetics are NaN over "
                         f"{spans} s (no plate measured its load)")
    if ends:
        notes.append(f"kinetics NaN over the trial's first and last {1000 * lead:.0f} ms (the filter's end effect)")
    return columns, unmeasured


def kinetic_end(spans: list[tuple[float, float]], start: float, end: float) -> float | None:
    """When a cycle's kinetics end (s), if before its ``end``: where the unmeasured stance (``spans``, of
    :func:`unmeasured_stances`) that its next strike begins, widened by the filter's response, starts.

    None when that stance is on a plate, or when no filter widens it (the cycle ends at the strike).

    Examples
    --------
    >>> kinetic_end([(0.0, 0.4), (1.9, 2.7)], 1.0, 2.0)
    1.9
    >>> kinetic_end([(0.0, 0.4)], 1.0, 2.0) is None
    True
    """
    return min((a for a, b in spans if start < a < end <= b), default=None)


def trial_ends(time, lead: float) -> list[tuple[float, float]]:
    """The trial's first and last ``lead`` (s), where the filter's end effect is; none when ``lead`` is 0."""
    if lead <= 0:
        return []
    return [(float(time[0]), float(time[0]) + lead), (float(time[-1]) - lead, float(time[-1]))]


def mask_unmeasured(columns: dict, inverse: dict, time, spans: dict) -> dict:
    """``columns`` with each side's kinetic columns NaN over its ``spans``; ``inverse`` results likewise, in place.

    In each model's inverse result the joints of that side (moments and reactions) and the root's
    residual (it balances every load) are NaN there.
    """
    masks = {side: np.zeros(len(time), bool) for side in spans}
    for side, side_spans in spans.items():
        for a, b in side_spans:
            masks[side] |= (time >= a) & (time <= b)
    out = dict(columns)
    for name, series in columns.items():
        side = parse_column(name).side
        if side in masks and masks[side].any() and is_kinetic(name):
            out[name] = np.where(masks[side], np.nan, series)
    for res in inverse.values():
        any_side = np.zeros(len(time), bool)
        for j, jn in enumerate(res.joint_names):
            side = parse_joint(jn)[1]
            if side in masks:
                res.moments[masks[side], j] = np.nan
                any_side |= masks[side]
        for j, jn in enumerate(res.reaction_joint_names):
            if jn != "root" and parse_joint(jn)[1] in masks:
                res.reaction_forces[masks[parse_joint(jn)[1]], j] = np.nan
        res.residual[any_side] = np.nan
    return out
