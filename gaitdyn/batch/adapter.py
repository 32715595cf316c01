"""The batch's one seam to the moments pipeline: options, running a trial, reading its result.

Everything :mod:`gaitdyn.batch` knows about :func:`gaitdyn.moments.pipeline.compute_moments` and
its :class:`MomentsResult` is here, so the engine and the tables do not depend on their details.
"""

from __future__ import annotations

import inspect
import json

from gaitdyn import __version__
from gaitdyn.errors import SubjectParameterError

#: compute_moments keywords a batch may not set in its settings (they are each trial's own).
PER_TRIAL = ("trial", "mass", "height")


def check_options(options: dict | None) -> dict:
    """The moments options of a batch (``--settings`` JSON): keywords of ``compute_moments``.

    Raises
    ------
    SubjectParameterError
        An unknown keyword, or one that belongs to each trial (``mass``, ``height``: manifest or ``--subjects``).

    Examples
    --------
    >>> check_options({"cutoff": 6.0})
    {'cutoff': 6.0}
    """
    from gaitdyn.moments.pipeline import compute_moments

    options = dict(options or {})
    known = set(inspect.signature(compute_moments).parameters) - set(PER_TRIAL)
    bad = sorted(set(options) - known)
    if bad:
        raise SubjectParameterError(f"settings: unknown or per-trial option(s) {', '.join(bad)} "
                                    f"(known: {', '.join(sorted(known))})")
    return options


def settings_text(options: dict, source, plots: bool) -> str:
    """The ``settings.json`` of one trial: the options, its mass and height (kg, m), plots, gaitdyn's version."""
    moments = {**options, "mass": source.mass, "height": source.height}
    return json.dumps({"gaitdyn": __version__, "moments": moments, "plots": plots}, indent=2, sort_keys=True) + "\n"


def compute(source, options: dict):
    """One trial's :class:`~gaitdyn.moments.pipeline.MomentsResult`, as ``gaitdyn moments`` computes it."""
    from gaitdyn.moments.pipeline import compute_moments

    return compute_moments(source.path, mass=source.mass, height=source.height, **options)


def write_result(result, folder, plots: bool) -> None:
    """Write the files of ``gaitdyn moments`` into ``folder`` (whole or not at all)."""
    from gaitdyn.moments.outputs import write_outputs

    write_outputs(result, folder, plots=plots)


def cycles(result) -> dict[str, list[tuple[float, float, bool]]]:
    """``{side: [(start s, end s, stance on a plate), ...]}`` of a result."""
    return {side: [(float(t0), float(t1), bool(ok)) for t0, t1, ok in result.cycles.get(side, [])]
            for side in result.sides}


def curves(result) -> dict[str, dict[str, object]]:
    """Each column over the gait cycles it is reported for: ``{column: {side: (n_cycles, 101)}}``.

    Kinematic columns come over every cycle of their side, kinetic ones over the cycles whose
    stance lies on a plate (those of ``cycles.csv``).
    """
    from gaitdyn.moments.outputs import cycle_curves

    return cycle_curves(result)


def split_column(name: str) -> tuple[str, str]:
    """``knee_r_extension_moment_Nm`` -> ``("r", "knee_extension_moment_Nm")``: side letter and variable."""
    joint, side, *rest = name.split("_")
    return side, "_".join([joint, *rest])
