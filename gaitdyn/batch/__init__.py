"""Many trials at once: ``gaitdyn batch`` on Dask distributed (:mod:`gaitdyn.batch.run`).

:mod:`~gaitdyn.batch.sources` finds the trials (folders, globs, manifest CSV),
:mod:`~gaitdyn.batch.trial` runs one on a worker, :mod:`~gaitdyn.batch.run` schedules them,
skips the finished ones and isolates failures, :mod:`~gaitdyn.batch.tables` writes the long
Parquet table, the per-trial summary and the group curves. Dask is imported only when a batch runs.
"""
