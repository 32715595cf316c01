"""One trial of a batch, as a worker runs it: moments, result folder, per-trial tables.

A trial's folder ``<output>/<trial>/`` holds what ``gaitdyn moments`` writes (``settings.json``,
the options it was computed with, included), plus

``input.sha256``
    the SHA-256 of the input file (``sha256sum`` format);
``cycles.parquet``, ``summary.json``
    its rows of the batch's long table and summary table (:mod:`gaitdyn.batch.tables`).

The folder is assembled in ``<output>/.gaitdyn-batch/`` (through :func:`gaitdyn.io.output_dir`)
and moved into place whole, so it is either absent, the previous complete result, or the new
complete one; an interrupted worker leaves only staging folders, removed by the next run.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

from gaitdyn.batch import adapter
from gaitdyn.batch.sources import TrialSource
from gaitdyn.io import OUTPUT_MARK, OutputError, json_text, output_dir

CHECKSUM = "input.sha256"
CYCLES = "cycles.parquet"
SUMMARY = "summary.json"
#: The batch's private folder inside the output: staging folders and replaced results.
STAGING = ".gaitdyn-batch"


@dataclass
class TrialOutcome:
    """What became of one trial: ``error`` is None on success, else its one-line message.

    A trial run this time also brings back what it wrote as :data:`CYCLES` (``cycles``, a
    pyarrow.Table) and :data:`SUMMARY` (``summary``, the JSON text), so that the batch's tables need
    not read them back from disk; None for a trial found done already.
    """

    trial: str
    error: str | None = None
    seconds: float = 0.0
    worker: str = field(default_factory=lambda: f"{os.uname().nodename}:{os.getpid()}")
    cycles: object = None
    summary: str | None = None


def sha256(path: str | Path) -> str:
    """Hex SHA-256 of a file, read in 1 MiB blocks.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x"; _ = p.write_bytes(b"abc")
    >>> sha256(p)[:16]
    'ba7816bf8f01cfea'
    """
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def finished(source: TrialSource, out: str | Path, options, plots: bool) -> bool:
    """Whether ``out`` holds a complete result of ``source`` for these options and this input.

    The cheap checks first (the folder's files, its ``settings.json``), the input's checksum last:
    a trial with no result, or one computed with other settings, is not hashed here.
    """
    folder = Path(out) / source.trial
    try:
        return ((folder / OUTPUT_MARK).is_file() and (folder / CYCLES).is_file() and (folder / SUMMARY).is_file()
                and adapter.same_settings(folder, options, source, plots)
                and (folder / CHECKSUM).read_text().split()[0] == sha256(source.path))
    except (OSError, IndexError):
        return False


def _install(staging: Path, final: Path) -> None:
    """Move a complete staging folder to ``final``, replacing a previous gaitdyn result there."""
    final.parent.mkdir(parents=True, exist_ok=True)
    old = None
    if final.exists():
        if not (final.is_dir() and (not any(final.iterdir()) or (final / OUTPUT_MARK).exists())):
            raise OutputError(f"{final} exists and is not a gaitdyn output folder")
        old = staging.with_name(staging.name + ".old")
        os.replace(final, old)
    os.replace(staging, final)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def process_trial(source: TrialSource, out: str | Path, options, plots: bool = True) -> TrialOutcome:
    """Run one trial and install its result folder; never raises for a bad trial.

    Parameters
    ----------
    source : TrialSource
    out : path
        The batch's output folder (it holds :data:`STAGING`).
    options : MomentsOptions
        The batch's (:func:`gaitdyn.batch.adapter.options_from`); the trial's mass and height go over them.
    plots : bool
        Write the PNG plots, as ``gaitdyn moments`` does by default.

    Returns
    -------
    TrialOutcome
        ``error`` is the exception's type and first line when the trial failed.

    Examples
    --------
    >>> process_trial(TrialSource(Path("missing.c3d"), "m", "s"), ".", options_from()).error[:17]  # doctest: +SKIP
    'FileNotFoundError'
    """
    import pyarrow.parquet as pq

    from gaitdyn.batch.tables import trial_summary, trial_table

    t0 = time.perf_counter()
    out = Path(out)
    staging = out / STAGING / uuid.uuid4().hex
    try:
        checksum = sha256(source.path)
        result = adapter.compute(source, options)
        with output_dir(staging) as tmp:
            adapter.write_result(result, tmp, plots)
            curves = adapter.curves(result)  # once for both tables
            cycles = trial_table(result, curves)
            pq.write_table(cycles, tmp / CYCLES)
            summary = json_text(trial_summary(result, curves), indent=2) + "\n"
            (tmp / SUMMARY).write_text(summary)
            (tmp / CHECKSUM).write_text(f"{checksum}  {source.path.name}\n")
        _install(staging, out / source.trial)
    except Exception as exc:  # a bad trial is a row of failures.csv, not the end of the batch
        shutil.rmtree(staging, ignore_errors=True)
        first = (str(exc).strip().splitlines() or [""])[0]
        return TrialOutcome(source.trial, f"{type(exc).__name__}: {first}", time.perf_counter() - t0)
    return TrialOutcome(source.trial, None, time.perf_counter() - t0, cycles=cycles, summary=summary)


def process_trials(sources: list[TrialSource], out: str | Path, options, plots: bool = True) -> list[TrialOutcome]:
    """:func:`process_trial` on each of a chunk of trials (one Dask task); never raises for a bad trial.

    A trial whose complete result is there already (:func:`finished`) is not run again: when a
    worker dies, Dask reruns its task elsewhere, and the trials of the chunk that it had finished
    (their folders installed whole) are kept, not processed twice. Their outcome is a success.

    Examples
    --------
    >>> from gaitdyn.batch.sources import collect_trials
    >>> outcomes = process_trials(collect_trials(["trials/"])[:4], "results/", options_from())  # doctest: +SKIP
    >>> [o.error for o in outcomes]  # doctest: +SKIP
    [None, None, None, None]
    """
    return [TrialOutcome(s.trial) if finished(s, out, options, plots) else process_trial(s, out, options, plots)
            for s in sources]
