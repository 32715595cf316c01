"""Planar (sagittal) dynamics: what only holds for gaitdyn's planar models.

A planar model has a ``JointModelPlanar`` root and revolute joints about +Z
(:mod:`~gaitdyn.dynamics.planar.structure`). On it:

- :mod:`~gaitdyn.dynamics.planar.coordinates`: absolute segment angles and root position <-> q, v, a;
- :mod:`~gaitdyn.dynamics.planar.inverse`: joint moments, residual and joint reactions by the
  reaction model (:class:`InverseDynamics`), and their clinical signs (:func:`clinical_moments`).

A 3-D model gets its own sibling package; the model-agnostic algorithms (batched ABA, CRBA,
energies, CoM, contact loads) live beside it in :mod:`gaitdyn.dynamics`. Everything here is
re-exported by :mod:`gaitdyn.dynamics`.

>>> from gaitdyn.anthropometry import segment_parameters
>>> from gaitdyn.models import leg3, load
>>> segment_names(load(leg3(segment_parameters(1.8, 75.0))).model)
('thigh_r', 'shank_r', 'foot_r')
"""

from gaitdyn.dynamics.planar.coordinates import (
    PlanarState,
    planar_state,
    q_to_segments,
    segment_accelerations_to_a,
    segment_names,
    segment_velocities_to_v,
    segments_to_q,
    v_to_segment_velocities,
)
from gaitdyn.dynamics.planar.inverse import (
    RESIDUAL_NAMES,
    InverseDynamics,
    InverseDynamicsResult,
    clinical_moments,
    inverse_dynamics,
)
from gaitdyn.dynamics.planar.structure import PlanarStructure, planar_structure

__all__ = [
    "RESIDUAL_NAMES",
    "InverseDynamics",
    "InverseDynamicsResult",
    "PlanarState",
    "PlanarStructure",
    "clinical_moments",
    "inverse_dynamics",
    "planar_state",
    "planar_structure",
    "q_to_segments",
    "segment_accelerations_to_a",
    "segment_names",
    "segment_velocities_to_v",
    "segments_to_q",
    "v_to_segment_velocities",
]
