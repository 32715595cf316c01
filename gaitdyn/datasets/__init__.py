"""Synthetic data sets: a walking trial recorded in a virtual gait lab from an optimal-control gait.

Modules, by job: :mod:`~gaitdyn.datasets.synthetic` (:func:`generate_trial`, the
:class:`SyntheticTrial`), :mod:`~gaitdyn.datasets.walking` (the tracking gait of
:mod:`gaitdyn.optimal` it records, shipped solved for the built-in subject, and the feet's
contacts), :mod:`~gaitdyn.datasets.lab` (lab axes, plates, markers), :mod:`~gaitdyn.datasets.files`
(:func:`write_trial`) and :mod:`~gaitdyn.datasets.truth` (recovery against the truth).

>>> from gaitdyn.datasets import generate_trial
>>> trial = generate_trial(n_cycles=1, noise_mm=0.0)
>>> sorted(trial.grf)
['l', 'r']
"""

from gaitdyn.datasets.files import write_trial
from gaitdyn.datasets.lab import isb_to_lab, lab_to_isb_matrix
from gaitdyn.datasets.synthetic import SyntheticTrial, generate_trial
from gaitdyn.datasets.truth import read_truth, recovery_errors

__all__ = ["SyntheticTrial", "generate_trial", "write_trial", "isb_to_lab", "lab_to_isb_matrix", "read_truth",
           "recovery_errors"]
