# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Joint moments from motion capture
#
# gaitdyn reads a C3D file (markers and force plates), cleans the markers, finds the gait
# events, scales a body7 model to the subject and runs inverse dynamics on Pinocchio. Here the
# trial is one gaitdyn generates itself, so the true moments are known.

# %%
import tempfile
from pathlib import Path

import numpy as np

import gaitdyn as gd
from gaitdyn.datasets import generate_trial, write_trial

folder = Path(tempfile.mkdtemp())
files = write_trial(generate_trial(1.80, 72.6, "male", n_cycles=3), folder / "trial")
print(files["c3d"])

# %% [markdown]
# One call does the whole job; its notes say what it chose (marker set, lab axes, body mass).
# Every choice is one `gd.MomentsOptions` (here the defaults: body7, both sides, 6 Hz low-pass).

# %%
trial = gd.read_trial(files["c3d"])
result = gd.compute_moments(trial, options=gd.MomentsOptions(cutoff=6.0))
print("\n".join(result.notes))

# %% [markdown]
# Results are asked for by what they are, not by splitting column names: `result.moment(joint, side)`
# is the net internal moment named after its positive direction (hip and knee extension, ankle
# plantarflexion), and `result.cycles` are typed records (side, start, end, foot off, on a plate).
# The column names (`knee_r_extension_moment_Nm`) carry the same units and signs, built and read by
# `gd.column_name` / `gd.parse_column`.

# %% [markdown]
# Where no plate measured a foot's load (a stance beside the plates), and over the trial's first
# and last 83 ms (the 6 Hz filter's end effect), that leg's kinetics are NaN, not numbers that look
# right: the notes above say where.

# %%
print(f"right knee moment known at {np.isfinite(result.moment('knee', 'r')).mean():.0%} of the frames")
for cycle in result.cycles:
    if cycle.on_plate:
        sel = cycle.mask(result.time)
        pf = result.moment("ankle", cycle.side, per_kg=True)[sel].max()
        print(f"{cycle.side.value} cycle {cycle.start:.2f}-{cycle.end:.2f} s: peak plantarflexor moment "
              f"{pf:.2f} N m/kg")

# %% [markdown]
# Write the data a gait lab expects: CSV, OpenSim `.sto`/`.mot`, the replay input and `settings.json`,
# from which `gaitdyn moments --settings settings.json` reruns the job exactly. (`gaitdyn moments` also
# draws the plots, with `gaitdyn.viz`.)

# %%
paths = result.save(folder / "moments")
for kind, path in paths.items():
    print(f"{kind:12s} {path.name}")
assert all(np.isfinite(result.moment("knee", c.side)[c.mask(result.time) & (result.time <= c.kinetics_until)]).all()
           for c in result.cycles if c.on_plate)
