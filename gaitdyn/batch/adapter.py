"""The batch's one seam to the moments job: options, running a trial, writing and reading its result.

Everything :mod:`gaitdyn.batch` knows about :func:`gaitdyn.moments.pipeline.compute_moments`,
:class:`~gaitdyn.moments.options.MomentsOptions` and the result is here, so the engine and the
tables do not depend on their details.
"""

from __future__ import annotations

import json
from pathlib import Path

from gaitdyn.errors import SettingsError, SubjectParameterError

#: MomentsOptions fields that belong to each trial (the manifest or ``--subjects``), not to the batch.
PER_TRIAL = ("mass", "height")


def options_from(settings: str | Path | None = None):
    """The batch's :class:`MomentsOptions`: defaults, a result's ``settings.json``, or a JSON object of options.

    Raises
    ------
    SettingsError
        A file that is not JSON or holds options gaitdyn refuses.
    SubjectParameterError
        A mass or height in the settings (they are each trial's: manifest or ``--subjects``).

    Examples
    --------
    >>> options_from().cutoff
    6.0
    """
    from gaitdyn.moments.options import MomentsOptions, read_settings

    if settings is None:
        options = MomentsOptions()
    else:
        try:
            doc = json.loads(Path(settings).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise SettingsError(f"cannot read settings {settings}: {exc}") from exc
        if isinstance(doc, dict) and "job" in doc:
            options = read_settings(settings).options
        elif isinstance(doc, dict):
            options = MomentsOptions.from_dict(doc)
        else:
            raise SettingsError(f"settings {settings}: expected a JSON object of moments options")
    given = [f for f in PER_TRIAL if getattr(options, f) is not None]
    if given:
        raise SubjectParameterError(f"settings set {' and '.join(given)} for every trial: give them per trial "
                                    "(manifest columns or --subjects), or leave them to each file")
    return options


def trial_options(options, source):
    """The options of one trial: the batch's with the trial's mass and height (kg, m; None: the file's)."""
    return options.replace(mass=source.mass, height=source.height)


def compute(source, options):
    """One trial's result, as ``gaitdyn moments`` computes it."""
    from gaitdyn.moments.pipeline import compute_moments

    return compute_moments(source.path, options=trial_options(options, source))


def write_result(result, folder, plots: bool) -> None:
    """Write what ``gaitdyn moments`` writes (data files, ``settings.json``, plots) into the existing ``folder``."""
    from gaitdyn.moments.outputs import write_files

    write_files(result, folder)
    if plots:
        from gaitdyn.viz.moments_plots import plot_result

        plot_result(result, folder)


def same_settings(folder: Path, options, source, plots: bool) -> bool:
    """Whether ``folder`` holds the result of this trial's options, this gaitdyn, and the plots if asked."""
    from gaitdyn import __version__
    from gaitdyn.moments.options import SETTINGS_FILE, read_settings

    try:
        settings = read_settings(folder / SETTINGS_FILE)
    except SettingsError:
        return False
    return (settings.options == trial_options(options, source) and settings.version == __version__
            and settings.input == str(Path(source.path).resolve())
            and (not plots or (folder / "moments.png").is_file()))


def cycles(result) -> dict[str, list[tuple[float, float, float | None, bool]]]:
    """``{side: [(start s, end s, foot off s or None, stance on a plate), ...]}`` of a result."""
    return {side: [(c.start, c.end, c.foot_off, c.on_plate) for c in result.cycles_of(side)] for side in result.sides}


def curves(result) -> dict[str, dict[str, object]]:
    """Each column over the gait cycles it is reported for: ``{column: {side: (n_cycles, 101)}}``.

    Kinematic columns come over every cycle of their side, kinetic ones over the cycles whose
    stance lies on a plate (those of ``cycles.csv``).
    """
    from gaitdyn.moments.outputs import cycle_curves

    return cycle_curves(result)


def split_column(name: str) -> tuple[str, str]:
    """``knee_r_extension_moment_Nm`` -> ``("r", "knee_extension_moment_Nm")``: side code and variable."""
    from gaitdyn.conventions import parse_column

    col = parse_column(name)
    return col.side.code, "_".join(p for p in (col.subject, col.quantity, col.unit) if p)
