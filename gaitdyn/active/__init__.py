"""The seed's active walking models: the pinned 5-DOF body (eq. 11) and body7 driven by torques.

- :mod:`~gaitdyn.active.body5`: body5 re-rooted at the stance ankle, ``D(phi) phi'' + H + G = T``
  in absolute angles from Pinocchio (:class:`PinnedBody5`);
- :mod:`~gaitdyn.active.recorded`: a recorded gait cycle as smooth kinematics and loads;
- :mod:`~gaitdyn.active.simulate`: torque-driven forward simulations of body5 and body7 with the
  inverse-dynamics torques, open and closed loop (:func:`simulate_body5`, :func:`simulate_body7`);
- :mod:`~gaitdyn.active.figures`: the seed's Fig. 7, 9, 12 and 13 from a real trial.
"""

from gaitdyn.active.body5 import (
    PHI_NAMES,
    PinnedBody5,
    absolute_matrix,
    projected_dynamics,
    segment_columns,
    switch_support,
)
from gaitdyn.active.recorded import RecordedCycle, recorded_cycle
from gaitdyn.active.simulate import Tracking, body7_torques, simulate_body5, simulate_body7

__all__ = [
    "PHI_NAMES",
    "PinnedBody5",
    "RecordedCycle",
    "Tracking",
    "absolute_matrix",
    "body7_torques",
    "projected_dynamics",
    "recorded_cycle",
    "segment_columns",
    "simulate_body5",
    "simulate_body7",
    "switch_support",
]
