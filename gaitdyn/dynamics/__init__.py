"""Dynamics on Pinocchio, batched over the frames of a trial.

Model-agnostic (any Pinocchio model):

- :mod:`~gaitdyn.dynamics.batch`: ABA, CRBA, nonlinear effects, energies, whole-body CoM;
- :mod:`~gaitdyn.dynamics.contacts`: ground reactions as :class:`ContactLoad`;
- :mod:`~gaitdyn.dynamics.frames`: checks of per-frame arrays.

Planar models only (:mod:`gaitdyn.dynamics.planar`, re-exported here):

- :mod:`~gaitdyn.dynamics.planar.inverse`: joint moments, residual, joint reactions and segment
  accelerations (:func:`inverse_dynamics`, :func:`clinical_moments`);
- :mod:`~gaitdyn.dynamics.planar.coordinates`: absolute segment angles and root position <-> q, v, a.

>>> from gaitdyn.anthropometry import segment_parameters
>>> from gaitdyn.models import leg3, load
>>> model = load(leg3(segment_parameters(1.8, 75.0))).model
>>> inverse_dynamics(model, [[0, 1, 1, 0, 0, 0]], np.zeros((1, 5)), np.zeros((1, 5))).joint_names
('knee_r', 'ankle_r')
"""

import numpy as np  # noqa: F401  (used by the docstring example)

from gaitdyn.dynamics import planar
from gaitdyn.dynamics.batch import (
    CenterOfMass,
    center_of_mass,
    forward_dynamics,
    frame_positions,
    kinetic_energy,
    mass_matrix,
    nonlinear_effects,
    potential_energy,
)
from gaitdyn.dynamics.contacts import ContactLoad, contact_generalized_forces
from gaitdyn.dynamics.planar import *  # noqa: F403  (the planar names, re-exported)

__all__ = [
    "CenterOfMass",
    "ContactLoad",
    "center_of_mass",
    "contact_generalized_forces",
    "forward_dynamics",
    "frame_positions",
    "kinetic_energy",
    "mass_matrix",
    "nonlinear_effects",
    "potential_energy",
    *planar.__all__,
]
