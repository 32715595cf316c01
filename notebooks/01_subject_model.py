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
# # A subject-specific model
#
# gaitdyn scales a published anthropometric table to a subject's height and mass, and writes the
# segments as a URDF that Pinocchio, yourdfpy and the viewer all read.

# %%
import numpy as np
import pinocchio as pin

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.models import body7, load

params = segment_parameters(1.80, 72.6, "male", "de_leva")
for name, seg in params.segments.items():
    print(f"{name:6s} {seg.mass:7.3f} kg  {seg.length:6.3f} m  CoM {seg.com_fraction:.3f} of length  "
          f"Izz {seg.izz:.4f} kg m^2")

# %% [markdown]
# The URDF is the single source of the model's numbers. Load it into Pinocchio:

# %%
model, data, visual_model = load(body7(params))
print(model.nq, model.nv, [model.names[j] for j in range(1, model.njoints)])
print("total mass", pin.computeTotalMass(model), "kg")

# %% [markdown]
# Standing upright (the neutral configuration), where is the whole-body centre of mass?

# %%
q = pin.neutral(model)
com = pin.centerOfMass(model, data, q)
pin.framesForwardKinematics(model, data, q)
sole = data.oMf[model.getFrameId("sole_r")].translation
print(f"CoM height {com[1] - sole[1]:.3f} m = {(com[1] - sole[1]) / params.height:.3f} of stature")

# %% [markdown]
# Dempster's data (via Winter 2009) give a slightly different body:

# %%
dempster = segment_parameters(1.80, 72.6, "male", "dempster")
for name in ("hat", "thigh", "shank", "foot"):
    a, b = params[name], dempster[name]
    print(f"{name:6s} de Leva {a.mass:6.2f} kg / Dempster {b.mass:6.2f} kg")
assert np.isclose(pin.computeTotalMass(load(body7(dempster)).model), 72.6)
