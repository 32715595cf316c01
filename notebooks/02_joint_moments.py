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

from gaitdyn.datasets import generate_trial, write_trial
from gaitdyn.moments.outputs import write_outputs
from gaitdyn.moments.pipeline import compute_moments

folder = Path(tempfile.mkdtemp())
files = write_trial(generate_trial(1.80, 72.6, "male", n_cycles=3), folder / "trial")
print(files["c3d"])

# %% [markdown]
# One call does the whole job; its notes say what it chose (marker set, lab axes, body mass).

# %%
result = compute_moments(files["c3d"])
print("\n".join(result.notes))

# %% [markdown]
# The columns carry their units and sign conventions in their names: a positive
# `knee_r_extension_moment_Nm` is an internal knee extensor moment.

# %%
for side in result.sides:
    k = side[0].lower()
    for t0, t1, on_plate in result.cycles[side]:
        sel = (result.time >= t0) & (result.time <= t1)
        if on_plate:
            pf = result.columns[f"ankle_{k}_plantarflexion_moment_Nm_per_kg"][sel].max()
            print(f"{side} cycle {t0:.2f}-{t1:.2f} s: peak plantarflexor moment {pf:.2f} N m/kg")

# %% [markdown]
# Write everything a gait lab expects: CSV, OpenSim `.sto`/`.mot`, plots and the replay input.

# %%
paths = write_outputs(result, folder / "moments")
for kind, path in paths.items():
    print(f"{kind:12s} {path.name}")
assert np.isfinite(result.columns["knee_r_extension_moment_Nm"]).all()
