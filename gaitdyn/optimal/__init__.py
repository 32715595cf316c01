"""Optimal control of planar walking with CasADi: tracking and predictive gaits of ``body7``.

- :mod:`~gaitdyn.optimal.casadi_dynamics`: inverse dynamics as CasADi expressions, read from the
  Pinocchio model (equal to Pinocchio's RNEA);
- :mod:`~gaitdyn.optimal.contact`: smooth compliant heel and forefoot contact;
- :mod:`~gaitdyn.optimal.collocation`: the symmetric half stride, trapezoidal, implicit dynamics;
- :mod:`~gaitdyn.optimal.tracking` / :mod:`~gaitdyn.optimal.predictive`: the two problems;
- :mod:`~gaitdyn.optimal.solution`: :class:`WalkingSolution` and its resampling to any number of strides;
- :mod:`~gaitdyn.optimal.verify`, :mod:`~gaitdyn.optimal.figures`, :mod:`~gaitdyn.optimal.outputs`:
  Pinocchio checks, biomechanical figures, files.

>>> from gaitdyn.anthropometry import segment_parameters
>>> sol = solve_tracking(segment_parameters(1.80, 72.6, "male"), 1.3)   # doctest: +SKIP
>>> walk = sol.resample(n_strides=5, rate=100.0)                         # doctest: +SKIP
>>> q, v, a = walk.pinocchio()                                           # doctest: +SKIP
"""

from gaitdyn.optimal.predictive import solve_predictive
from gaitdyn.optimal.solution import Samples, WalkingSolution
from gaitdyn.optimal.tracking import GaitReference, solve_tracking, winter_reference

__all__ = ["GaitReference", "Samples", "WalkingSolution", "solve_predictive", "solve_tracking", "winter_reference"]
