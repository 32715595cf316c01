"""Compare what the moments pipeline recovers from a synthetic trial with the trial's truth."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitdyn.conventions import MOMENT_SIGNS


def read_truth(path) -> dict[str, np.ndarray]:
    """The columns of a truth CSV written by :func:`gaitdyn.datasets.write_trial`.

    Lines starting with ``#`` are comments; empty cells (an unloaded foot's CoP) are NaN.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t.csv"
    >>> _ = p.write_text("# note\\ntime_s,knee_r_tau_Nm\\n0,1.5\\n0.01,\\n")
    >>> read_truth(p)["knee_r_tau_Nm"].tolist()
    [1.5, nan]
    """
    lines = [line for line in Path(path).read_text().splitlines() if not line.startswith("#")]
    names = lines[0].split(",")
    data = np.atleast_2d(np.genfromtxt(lines[1:], delimiter=","))
    return {n: data[:, i] for i, n in enumerate(names)}


def recovery_errors(result, truth: dict) -> dict[str, float]:
    """RMS error of each recovered joint moment, in % of the true peak, worst cycle per joint.

    Over every gait cycle of ``result`` (a :class:`~gaitdyn.moments.pipeline.MomentsResult`)
    whose stance is on a plate, up to its ``kinetics_until``, the recovered
    ``<joint>_<side>_<direction>_moment_Nm`` is compared with the truth's ``<joint>_<side>_tau_Nm``
    (sign-matched, interpolated to the result's time):
    ``100 * rms(recovered - true) / max|true|``.

    Returns
    -------
    dict
        ``{"hip_r": %, "knee_r": %, ...}``.
    """
    out: dict[str, float] = {}
    for cyc in result.cycles:
        if cyc.on_plate:
            k, sel = cyc.side.code, cyc.mask(result.time) & (result.time <= cyc.kinetics_until)
            for joint, (_, sign) in MOMENT_SIGNS.items():
                true = sign * np.interp(result.time[sel], truth["time_s"], truth[f"{joint}_{k}_tau_Nm"])
                est = result.moment(joint, cyc.side)[sel]
                err = 100 * float(np.sqrt(np.mean((est - true) ** 2)) / np.abs(true).max())
                out[f"{joint}_{k}"] = max(out.get(f"{joint}_{k}", 0.0), err)
    return out
