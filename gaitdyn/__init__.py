"""gaitdyn: dynamics of human walking.

Subject-specific segment models from anthropometric tables (:mod:`gaitdyn.anthropometry`,
:mod:`gaitdyn.models`), inverse and forward dynamics on Pinocchio (:mod:`gaitdyn.dynamics`),
motion capture in, joint moments out (:mod:`gaitdyn.mocap`), passive walkers in CasADi
(:mod:`gaitdyn.passive`), bond graphs (:mod:`gaitdyn.bondgraph`) and a meshcat replay
(:mod:`gaitdyn.viz`).

Axes follow ISB/OpenSim: X forward, Y up, Z to the subject's right; SI units throughout.
"""

from gaitdyn.errors import GaitdynError

__version__ = "0.1.0"
__all__ = ["GaitdynError", "__version__"]
