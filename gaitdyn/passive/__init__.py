"""Passive dynamic walking: hybrid walkers in CasADi, periodic gaits, stability, slope continuation.

Examples
--------
>>> from gaitdyn.passive import find_gait, simplest_walker
>>> find_gait(simplest_walker(), 0.009).stable
True
"""

from gaitdyn.passive.gait import (
    PeriodicGait,
    PhaseTrajectory,
    StepSimulation,
    find_gait,
    map_jacobian_fd,
    simulate,
    simulate_step,
    step_map,
)
from gaitdyn.passive.lagrange import EquationsOfMotion, PointMass, angular_momentum, lagrangian_eom
from gaitdyn.passive.step_functions import StepFunctions, step_functions
from gaitdyn.passive.walkers import (
    WALKERS,
    HybridWalker,
    Phase,
    compass_walker,
    garcia_general_eom,
    kneed_walker,
    seed_compass_residuals,
    simplest_walker,
)

__all__ = ["PeriodicGait", "PhaseTrajectory", "StepSimulation", "find_gait", "map_jacobian_fd", "simulate",
           "simulate_step", "step_map", "EquationsOfMotion", "PointMass", "angular_momentum", "lagrangian_eom",
           "StepFunctions", "step_functions", "WALKERS", "HybridWalker", "Phase", "compass_walker",
           "garcia_general_eom", "kneed_walker", "seed_compass_residuals", "simplest_walker"]
