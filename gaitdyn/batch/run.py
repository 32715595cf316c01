"""The batch engine: trials on Dask distributed, skipped when done, failures isolated, tables at the end.

By default an embedded :class:`distributed.LocalCluster` runs the trials: worker processes (one
per core, one thread each, a memory limit each), every server bound to 127.0.0.1; the dashboard's
address is printed when bokeh (which serves its pages) is installed. ``scheduler="tcp://host:8786"``
sends the same work to a running Dask cluster instead; its workers must import this gaitdyn and
see the same files.

A trial whose folder holds a complete result of the same settings for an input of the same
SHA-256 is skipped; a trial that raises becomes a row of ``failures.csv``. The trials go to the
workers in chunks of up to :data:`CHUNK` (one Dask task each, :func:`chunk_size`): Dask's own work
per task, about 6 ms of this process's CPU, is then shared by them. A worker that dies takes
only the unfinished trials of its chunk with it: Dask reruns the chunk elsewhere, where the
trials it had finished are kept, not redone (:func:`~gaitdyn.batch.trial.process_trials`), and the
chunk's unfinished trials count as failed if workers keep dying on it. After the run the output
folder holds

``<trial>/``
    each trial's result (:mod:`gaitdyn.batch.trial`);
``failures.csv``
    ``trial, error`` (one line each; only the header when none failed);
``cycles.parquet``, ``summary.csv``, ``group.csv``, ``group_moments.png``, ``group_angles.png``
    over every completed trial (:mod:`gaitdyn.batch.tables`).
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from gaitdyn.batch import adapter, tables
from gaitdyn.batch.sources import TrialSource
from gaitdyn.batch.trial import CHECKSUM, CYCLES, STAGING, SUMMARY, TrialOutcome, finished, process_trials
from gaitdyn.io import OutputError


@dataclass
class BatchReport:
    """What a batch did.

    Attributes
    ----------
    processed : list of TrialOutcome
        Trials run this time (successes and failures).
    skipped : list of str
        Trials whose result was there already.
    failed : dict of str to str
        Trial -> one-line error.
    seconds : float
        Wall time of the run, s.
    dashboard : str or None
        The Dask dashboard's address, when one ran.
    outputs : dict of str to Path
        The batch-level files written.
    phases : dict of str to float
        Wall time of each part, s: ``start`` (the cluster or the connection to it), ``trials``,
        ``tables`` (the batch tables and group figures), ``close``; the cluster's only when trials ran.
    """

    processed: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    failed: dict = field(default_factory=dict)
    seconds: float = 0.0
    dashboard: str | None = None
    outputs: dict = field(default_factory=dict)
    phases: dict = field(default_factory=dict)


#: Dask settings of the embedded cluster. Its workers' statistical profiler (a stack sample every
#: 10 ms, for the dashboard) costs a trial about a sixth of its time: off. This process runs the
#: scheduler and nannies beside the client, on the cores the workers need: their periodic checks
#: run at a few hertz instead of 10-50 (each worker's memory is still checked against its limit
#: twice a second), and with equal workers that each take the next queued trial, work stealing
#: has nothing to balance. Dask starts its workers with ``MALLOC_TRIM_THRESHOLD_=65536``, which
#: also fixes glibc's mmap threshold at 128 kB (the threshold no longer adapts), so that every larger
#: numpy array is mapped and unmapped afresh: in a plain process a trial then takes 1,000-1,100
#: minor page faults instead of 400-500, and 2-3 ms more system time of its 80-120 ms (30 trials,
#: each way twice). The workers keep Dask's one-thread BLAS settings only.
QUIET = {"distributed.admin.tick.interval": "1s", "distributed.admin.system-monitor.interval": "5s",
         "distributed.worker.memory.monitor-interval": "500ms", "distributed.scheduler.work-stealing": False,
         "distributed.worker.profile.enabled": False,
         "distributed.nanny.pre-spawn-environ": {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1}}


def _freeze_on_close():
    """A Dask worker plugin whose teardown (the worker's close) freezes Python's garbage collector.

    An embedded cluster closes its workers when the batch ends, and each spawned worker process
    then shuts its interpreter down. With the moments pipeline's modules loaded (Pinocchio,
    SciPy, matplotlib, Dask), the final collections of that shutdown took 0.3 s per process;
    frozen (:func:`gc.freeze`), they are skipped, and the cluster closed in 0.05 s instead of
    0.33 s (two workers, four closes alternated). Every result is on disk by then.
    """
    from distributed import WorkerPlugin

    class FreezeOnClose(WorkerPlugin):
        def teardown(self, worker):
            import gc

            gc.freeze()

    return FreezeOnClose()


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None, memory_limit="auto"):
    """A Dask client: on the cluster at ``scheduler``, else on an embedded LocalCluster.

    Parameters
    ----------
    scheduler : str, optional
        ``tcp://host:port`` of a running scheduler.
    workers : int, optional
        Embedded cluster only: worker processes (default: the usable cores).
    memory_limit : str or int
        Embedded cluster only: per worker (``"auto"``: the machine's memory shared among them, or e.g. ``"2GiB"``).

    Yields
    ------
    distributed.Client
    """
    import logging

    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="20s")
        except OSError as exc:
            raise OutputError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc
        try:
            yield client
        finally:
            client.close()
        return
    import dask

    n = workers or len(os.sched_getaffinity(0))
    # the scheduler's HTTP server runs with or without bokeh (which adds the dashboard pages): on 127.0.0.1
    with dask.config.set(QUIET), \
            LocalCluster(n_workers=n, threads_per_worker=1, processes=True, memory_limit=memory_limit,
                         host="127.0.0.1", dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        client.register_plugin(_freeze_on_close(), name="gaitdyn-freeze-on-close")
        yield client


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit="trial", file=sys.stderr, disable=not enabled, dynamic_ncols=True, smoothing=0.1,
                mininterval=0.5)


#: The group figures' title.
GROUP_TITLE = "mean ± SD over trials"


def plot_group(curves, units: str, path: str | Path) -> str:
    """Draw one group figure (:func:`gaitdyn.viz.group_plots.plot_group_curves`) as the PNG ``path``.

    A task for a Dask worker: it returns the path written, not the figure.

    Parameters
    ----------
    curves : dict
        :func:`gaitdyn.batch.tables.group_curves`.
    units : str
        The panels' unit (``"N·m/kg"``, ``"deg"``).
    path : path
        The PNG file.

    Returns
    -------
    str

    Examples
    --------
    >>> plot_group(tables.group_curves(means, "_deg"), "deg", "group_angles.png")  # doctest: +SKIP
    'group_angles.png'
    """
    from gaitdyn.viz.group_plots import plot_group_curves

    plot_group_curves(curves, units=units, path=path, title=GROUP_TITLE)
    return str(path)


def load_plotting() -> None:
    """A worker's first task: import the group figures' modules (matplotlib, about 0.6 s).

    Done while the trials run, not after the last one, when the figures (:func:`plot_group`) would
    wait for it, the import then competing with this process's tables for the cores.
    """
    import gaitdyn.viz.group_plots  # noqa: F401


#: Trials per Dask task at most (:func:`chunk_size`).
CHUNK = 4


def chunk_size(n_trials: int, n_workers: int) -> int:
    """Trials per Dask task: up to :data:`CHUNK`, while each worker still gets at least 10 tasks.

    Measured on two workers over 400 trials of 75 ms: one trial per task cost this process 6.5 ms
    of CPU per trial and the batch's trials 18.4 s; chunks of four, 2.8 ms and 16.2 s. At least 10
    tasks per worker keep the workers finishing within a few trials of each other.

    Examples
    --------
    >>> chunk_size(200, 2), chunk_size(50, 2), chunk_size(5, 2)
    (4, 2, 1)
    """
    return max(1, min(CHUNK, n_trials // (10 * max(n_workers, 1))))


def _to_do(trials: list[TrialSource], out: Path, options, plots: bool) -> list[TrialSource]:
    """The trials without a complete result of these options in ``out`` (no result folder: nothing to hash)."""
    return [t for t in trials if not finished(t, out, options, plots)]


def _read_result(t: TrialSource, out: Path, outcome: TrialOutcome | None = None):
    """``((trial, subject, condition, long table), summary row)`` of a trial's complete result, else None.

    From what ``outcome`` brought back when it did (the tables its worker wrote), else read from
    the trial's folder: decoding its Parquet file took this process 1.6 ms a trial, while the trials
    ran, against 0.3 ms for a table a worker sends.
    """
    import pyarrow.parquet as pq

    if outcome is not None and outcome.cycles is not None:
        cycles, summary = outcome.cycles, outcome.summary
    else:
        folder = out / t.trial
        if not ((folder / CYCLES).is_file() and (folder / SUMMARY).is_file()):
            return None
        cycles, summary = pq.read_table(folder / CYCLES), (folder / SUMMARY).read_text()
    return ((t.trial, t.subject, t.condition, cycles),
            {"trial": t.trial, "subject": t.subject, "condition": t.condition, **json.loads(summary)})


def _collect_tables(trials: list[TrialSource], out: Path, client=None, read: dict | None = None) -> dict[str, Path]:
    """Write the batch tables and group plots over every trial with a complete result.

    ``read``: trial -> :func:`_read_result`, for the trials read already (as they completed). With a
    Dask ``client`` the group figures (the slowest part) are drawn on its workers, in parallel,
    while this process writes the tables.
    """
    import pyarrow.parquet as pq

    from gaitdyn.io import atomic_write

    read = read or {}
    results = [r for r in (read[t.trial] if t.trial in read else _read_result(t, out) for t in trials) if r]
    parts, summary = [r[0] for r in results], [r[1] for r in results]
    if not parts:
        return {}
    written = {"cycles": out / "cycles.parquet", "summary": out / "summary.csv", "group": out / "group.csv"}
    long = tables.long_table(parts)
    means = tables.trial_means(long)
    figures = []
    for key, suffix, unit in (("group_moments_png", "_moment_Nm_per_kg", "N·m/kg"),
                              ("group_angles_png", "_deg", "deg")):
        curves = tables.group_curves(means, suffix)
        if curves:
            written[key] = out / f"{key.removesuffix('_png')}.png"
            figures.append((curves, unit, written[key].resolve()))
    drawing = [client.submit(plot_group, *figure, pure=False) for figure in figures] if client is not None else []
    with atomic_write(written["cycles"], "wb") as fh:
        pq.write_table(long, fh)
    tables.write_csv(written["summary"], summary)
    tables.write_csv(written["group"], tables.group_table(means).to_pylist())
    _ = client.gather(drawing) if client is not None else [plot_group(*figure) for figure in figures]
    return written


def run_batch(trials: list[TrialSource], out: str | Path, *, options=None, plots: bool = True,
              scheduler: str | None = None, workers: int | None = None, memory_limit="auto",
              progress: bool = True, say=print) -> BatchReport:
    """Run the moments pipeline on every trial not done yet, then write the batch tables.

    Parameters
    ----------
    trials : list of TrialSource
        :func:`gaitdyn.batch.sources.collect_trials`.
    out : path
        Output folder (created if missing; its parent must exist).
    options : MomentsOptions, optional
        For every trial (:func:`gaitdyn.batch.adapter.options_from`); default gaitdyn moments' defaults.
    plots : bool
        Each trial's PNG plots, as ``gaitdyn moments`` writes them.
    scheduler, workers, memory_limit
        See :func:`dask_client`.
    progress : bool
        A progress bar on stderr: done, failed, remaining, time left.
    say : callable
        Where the one-line messages go (the dashboard's address, what was skipped).

    Returns
    -------
    BatchReport

    Examples
    --------
    >>> from gaitdyn.batch.sources import collect_trials
    >>> report = run_batch(collect_trials(["trials/"]), "results/")  # doctest: +SKIP
    >>> len(report.failed)  # doctest: +SKIP
    0
    """
    t_start = time.perf_counter()
    options = adapter.options_from() if options is None else options
    out = Path(out)
    if not out.resolve().parent.is_dir():
        raise OutputError(f"output folder {out.parent} does not exist")
    if out.exists() and not out.is_dir():
        raise OutputError(f"output {out} is a file, not a folder")
    staging = out / STAGING
    shutil.rmtree(staging, ignore_errors=True)  # what an interrupted run left: incomplete by construction
    staging.mkdir(parents=True)
    report = BatchReport()
    todo = _to_do(trials, out, options, plots)
    report.skipped = [t.trial for t in trials if t not in todo]
    if report.skipped:
        say(f"{len(report.skipped)} trial(s) done already (same settings.json and input {CHECKSUM}): skipped")
    phases, t = report.phases, time.perf_counter()
    with ExitStack() as stack:
        client = stack.enter_context(dask_client(scheduler, workers, memory_limit)) if todo else None
        read = {}  # the completed trials' tables, read while the others run
        if client is not None:
            phases["start"], t = time.perf_counter() - t, time.perf_counter()
            _run(client, todo, out, options, plots, progress, say, report, read)
            phases["trials"], t = time.perf_counter() - t, time.perf_counter()
        failed = [{"trial": o.trial, "error": o.error} for o in report.processed if o.error]
        report.failed = {r["trial"]: r["error"] for r in failed}
        tables.write_csv(out / "failures.csv", failed, fields=["trial", "error"])
        report.outputs = {"failures": out / "failures.csv", **_collect_tables(trials, out, client, read)}
        phases["tables"], t = time.perf_counter() - t, time.perf_counter()
    if todo:
        phases["close"] = time.perf_counter() - t
    shutil.rmtree(staging, ignore_errors=True)
    report.seconds = time.perf_counter() - t_start
    return report


def _run(client, todo, out, options, plots, progress, say, report, read: dict) -> None:
    """The trials on the cluster; each completed one's tables into ``read`` (:func:`_read_result`)."""
    import importlib.util

    from distributed import as_completed

    if importlib.util.find_spec("bokeh") and "dashboard" in client.scheduler_info().get("services", {}):
        say(f"Dask dashboard: {client.dashboard_link}")
    # held until the end, or Dask would forget them; what becomes of them does not matter
    workers = list(client.scheduler_info()["workers"])
    warm = [client.submit(load_plotting, workers=[w], pure=False, priority=1) for w in workers]
    size = chunk_size(len(todo), len(workers))
    chunks = [todo[i:i + size] for i in range(0, len(todo), size)]
    futures = client.map(process_trials, chunks, out=out.resolve(), options=options, plots=plots, pure=False)
    sources = {f.key: chunk for f, chunk in zip(futures, chunks, strict=True)}
    bar = _progress(len(todo), progress)
    done = failed = 0
    returned = set()
    try:
        for fut in as_completed(futures):
            chunk = sources[fut.key]
            returned.add(fut.key)
            try:
                outcomes = fut.result()
            except Exception as exc:  # the worker died on it (KilledWorker) or the cluster lost it
                lost = f"{type(exc).__name__}: worker lost while running it (killed, or over its memory limit): {exc}"
                outcomes = [TrialOutcome(t.trial) if finished(t, out, options, plots)
                            else TrialOutcome(t.trial, lost.splitlines()[0]) for t in chunk]
            for t, outcome in zip(chunk, outcomes, strict=True):
                report.processed.append(outcome)
                if outcome.error is None:
                    read[outcome.trial] = _read_result(t, out, outcome)
                done, failed = done + (outcome.error is None), failed + (outcome.error is not None)
            bar.set_postfix_str(f"done {done}, failed {failed}, remaining {len(todo) - done - failed}")
            bar.update(len(outcomes))
            fut.release()
    except KeyboardInterrupt:
        client.cancel(futures + warm)
        bar.close()
        # a chunk in flight may have installed some of its trials: they are done, and a rerun skips them
        late = sum(finished(t, out, options, plots) for f in futures if f.key not in returned for t in sources[f.key])
        say(f"interrupted: {done + late} trial(s) done, {len(todo) - done - failed - late} not finished "
            "(rerun to resume)")
        raise
    bar.close()
