"""URDF builders for gaitdyn's models, and their loading into Pinocchio and yourdfpy.

The URDF is the single source of truth of a model's geometry and inertia.

>>> from gaitdyn.anthropometry import segment_parameters
>>> from gaitdyn.models import body7, load
>>> model, data, visual = load(body7(segment_parameters(1.80, 72.6, "male")))
>>> model.nq, model.nv
(10, 9)
"""

from gaitdyn.models.loading import LoadedModel, load, load_yourdfpy, read_urdf
from gaitdyn.models.subject import JOINT_LIMITS, body5, body7, leg3
from gaitdyn.models.walkers import CompassParams, KneedParams, compass, compass_floating, kneed, kneed_floating

#: Subject-model builders by name (what ``gaitdyn model --model`` accepts).
SUBJECT_MODELS = {"leg3": leg3, "body5": body5, "body7": body7}

__all__ = [
    "JOINT_LIMITS",
    "SUBJECT_MODELS",
    "CompassParams",
    "KneedParams",
    "LoadedModel",
    "body5",
    "body7",
    "compass",
    "compass_floating",
    "kneed",
    "kneed_floating",
    "leg3",
    "load",
    "load_yourdfpy",
    "read_urdf",
]
