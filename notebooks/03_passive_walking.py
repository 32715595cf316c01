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
# # Passive dynamic walking
#
# A passive walker goes down a shallow slope with no motors: gravity pays for the energy each
# heel strike loses. gaitdyn builds the walkers' equations of motion in CasADi from the same
# parameters as their URDFs, and finds periodic gaits as fixed points of the step-to-step map.

# %%
import numpy as np

from gaitdyn.passive import compass_walker, find_gait, simplest_walker
from gaitdyn.passive.continuation import continue_in_slope

# %% [markdown]
# Garcia's simplest walking model at a slope of 0.009 rad: its long-period gait and the step
# map's eigenvalues (Garcia et al. 1998 print -0.191 +/- 0.556i).

# %%
gait = find_gait(simplest_walker(), 0.009)
print("post-impact state", gait.state.round(6))
print("step period", round(gait.period, 5), "eigenvalues", np.round(gait.eigenvalues, 3))

# %% [markdown]
# Goswami's compass gait on 3 degrees, then followed up the slope: the gait stays stable until
# an eigenvalue of the step map crosses -1 (period doubling).

# %%
walker = compass_walker()
compass = find_gait(walker, np.deg2rad(3.0))
print("compass gait:", compass.published())
branch = continue_in_slope(walker, np.deg2rad(np.linspace(1.0, 5.0, 21)))
for slope, g in zip(branch.slopes[::5], branch.gaits[::5], strict=False):
    print(f"slope {np.rad2deg(slope):4.1f} deg: period {g.period:.3f} s, |lambda|max {g.spectral_radius:.3f}")
print("period doubling at", branch.period_doubling, "rad")
