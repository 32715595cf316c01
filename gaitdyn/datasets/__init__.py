"""Synthetic data sets: a physically consistent walking trial generated from a ``body7`` model.

>>> from gaitdyn.datasets import generate_trial
>>> trial = generate_trial(n_cycles=1, noise_mm=0.0)
>>> sorted(trial.grf)
['l', 'r']
"""

from gaitdyn.datasets.synthetic import (
    SyntheticTrial,
    generate_trial,
    isb_to_lab,
    lab_to_isb_matrix,
    write_trial,
)
from gaitdyn.datasets.truth import read_truth, recovery_errors

__all__ = ["SyntheticTrial", "generate_trial", "write_trial", "isb_to_lab", "lab_to_isb_matrix", "read_truth",
           "recovery_errors"]
