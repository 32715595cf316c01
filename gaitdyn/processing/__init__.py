"""Signal processing below every other layer: filtering, resampling and time derivatives.

Time is on the first axis of every signal; any trailing shape is processed in one call.

- :mod:`~gaitdyn.processing.filters`: zero-lag Butterworth, boxcar analog -> point resampling
  (:func:`resample_to_points`; on samples of other times, :func:`frame_means`), interpolating
  resampling and a rate-based :func:`derivative`;
- :mod:`~gaitdyn.processing.derivatives`: central-difference and spline derivatives on sample
  times (:func:`differentiate`);
- :mod:`~gaitdyn.processing.runs`: the runs of True in a boolean series (:func:`runs`).

Nothing here imports any other gaitdyn package but :mod:`gaitdyn.errors`.

>>> import numpy as np
>>> t = np.linspace(0.0, 1.0, 11)
>>> central_difference(t**2, t)[[0, 10]].round(12)
array([0., 2.])
"""

from gaitdyn.processing.derivatives import central_difference, differentiate, spline_derivative
from gaitdyn.processing.filters import butter, butter_gain, derivative, frame_means, resample, resample_to_points
from gaitdyn.processing.runs import runs

__all__ = [
    "butter",
    "butter_gain",
    "central_difference",
    "derivative",
    "differentiate",
    "frame_means",
    "resample",
    "resample_to_points",
    "runs",
    "spline_derivative",
]
