"""Group curves over the gait cycle: one line per condition, the mean and ±1 SD over trials.

Examples
--------
>>> import numpy as np
>>> pct = np.linspace(0, 100, 101)
>>> rng = np.random.default_rng(0)
>>> knee = {"slow": np.sin(np.pi * pct / 100) + rng.normal(0, 0.1, (4, 101)),
...         "fast": 1.3 * np.sin(np.pi * pct / 100) + rng.normal(0, 0.1, (5, 101))}
>>> fig = plot_group_curves({"knee extension moment (right)": knee}, units="N·m/kg")
>>> [l.get_label() for l in fig.axes[0].get_lines()]
['slow (n=4)', 'fast (n=5)']
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from gaitdyn.viz.plots import plot_cycles


def plot_group_curves(curves: Mapping[str, Mapping[str, np.ndarray]], /, *, units="", path=None,
                      title: str | None = None):
    """Per panel (a variable of one side), per condition: the mean and ±1 SD band over the trials.

    Parameters
    ----------
    curves : dict of str to dict of str to array (n_trials, n_points)
        Per panel, per condition, one row per trial: that trial's mean curve over its cycles
        (0-100 % of the gait cycle).
    units : str or dict of str to str, keyword-only
        Unit of the panels (one for all, or per panel).
    path : path-like, optional
        Write the figure there as PNG (atomically).
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        Legend labels carry each condition's number of trials.
    """
    labelled = {panel: {f"{cond} (n={len(np.atleast_2d(a))})": a for cond, a in by_cond.items()}
                for panel, by_cond in curves.items()}
    return plot_cycles(labelled, units=units, path=path, title=title)
