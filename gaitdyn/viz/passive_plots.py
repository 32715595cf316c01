"""Plots of passive walking: the bifurcation diagram and the limit cycle's phase portrait (PNG)."""

from __future__ import annotations

import os

import numpy as np
from matplotlib.figure import Figure

from gaitdyn.viz.plots import save_png

__all__ = ["plot_bifurcation", "plot_limit_cycle"]


def plot_bifurcation(diagram, path: str | os.PathLike | None = None, *, title: str = "",
                     time_unit: str | None = None) -> Figure:
    """Step period of the recorded steps against slope (the period-doubling cascade), as PNG.

    Parameters
    ----------
    diagram : BifurcationDiagram
        From :func:`gaitdyn.passive.continuation.bifurcation_diagram` (``slope`` rad, ``period``);
        the period-doubling slope of its ``branch``, when there is one, is marked.
    path : path-like, optional
        PNG file.
    time_unit : str, keyword-only, optional
        Unit of the step period; the diagram's own (``s``; the simplest walker's ``sqrt(l/g)``) by default.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from gaitdyn.passive.continuation import BifurcationDiagram
    >>> per = np.array([[3.9, 3.8], [3.9, 3.7]])
    >>> d = BifurcationDiagram(np.array([0.01, 0.02]), 0.2 + 0 * per, per)
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "b.png"
    >>> plot_bifurcation(d, p).axes[0].get_ylabel()
    'step period (s)'
    """
    fig = Figure(figsize=(7, 4.5))
    ax = fig.add_subplot()
    s = np.asarray(diagram.slope)
    per = np.asarray(diagram.period)
    ax.plot(np.broadcast_to(s, per.shape).ravel(), per.ravel(), "k.", markersize=1.5)
    branch = diagram.branch
    if branch is not None and branch.period_doubling is not None:
        ax.axvline(branch.period_doubling, color="C3", lw=0.8, ls="--",
                   label=f"period doubling, slope {branch.period_doubling:.5f} rad")
        ax.legend(loc="best", fontsize=8)
    ax.set_xlabel("slope (rad)")
    ax.set_ylabel(f"step period ({time_unit or diagram.time_unit})")
    ax.set_title(title or "Bifurcation diagram")
    fig.tight_layout()
    if path is not None:
        save_png(fig, path)
    return fig


def plot_limit_cycle(steps: list, path: str | os.PathLike | None = None, *,
                     labels=("stance leg angle", "hip angle"), title: str = "", time_unit: str = "s") -> Figure:
    """Phase portrait (angle, rate) of the first two coordinates over simulated steps, as PNG.

    Parameters
    ----------
    steps : list of StepSimulation
        From :func:`gaitdyn.passive.simulate`: the stance angle ``x[:, 0]`` and the walker's second
        coordinate (hip angle; Garcia's ``phi`` for the simplest walker), rad, against their rates.
    path : path-like, optional
        PNG file.
    time_unit : str, keyword-only
        Time unit of the rates (``s``; the simplest walker's is ``sqrt(l/g)``, its ``time_unit``).

    Returns
    -------
    matplotlib.figure.Figure
        One axes: a line per coordinate and phase, two legend entries.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from gaitdyn.passive import simplest_walker, find_gait, simulate
    >>> w = simplest_walker(); g = find_gait(w, 0.009)
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "c.png"
    >>> plot_limit_cycle(simulate(w, g.state, 0.009, 1), p, time_unit="sqrt(l/g)").axes[0].get_xlabel()
    'angle (rad)'
    """
    fig = Figure(figsize=(5.5, 4.5))
    ax = fig.add_subplot()
    for step in steps:
        for ph in step.phases:
            x = ph.x
            nq = x.shape[1] // 2
            ax.plot(x[:, 0], x[:, nq], color="C0", lw=1)
            ax.plot(x[:, 1], x[:, nq + 1], color="C1", lw=1)
    ax.plot([], [], color="C0", label=labels[0])
    ax.plot([], [], color="C1", label=labels[1])
    ax.set_xlabel("angle (rad)")
    ax.set_ylabel(f"angular rate (rad/{time_unit})")
    ax.legend(fontsize=8)
    ax.set_title(title or "Limit cycle")
    fig.tight_layout()
    if path is not None:
        save_png(fig, path)
    return fig
