"""The batch's tables: every cycle in one long Parquet table, one summary row per trial, group curves.

``cycles.parquet`` (long format, one row per value)
    ``trial, subject, condition, side`` (``r``/``l``), ``cycle`` (1, 2, ... per side, in time
    order), ``percent`` (0-100 of the gait cycle), ``variable`` (the ``moments.csv`` column without
    its side: ``knee_extension_moment_Nm_per_kg``), ``value`` (in the variable's unit). Kinematic
    variables come over every cycle, kinetic ones over the cycles whose stance lies on a plate
    (null after a cycle's ``kinetics_until``: its next strike off the plates).
``summary.csv``
    per trial: ``speed_m_s`` (the mid-hip's mean forward speed: least-squares slope of its X),
    ``cadence_steps_min`` (120 / the mean stride time), ``stance_pct_<side>`` (foot strike to
    foot off over the cycle, mean over the cycles), cycle counts, and ``peak_<column>``: the
    largest value of the trial's mean curve of each moment per kg (positive = the direction the
    column names, e.g. extension), N m/kg.
``group.csv``
    per condition, side, variable and percent: the mean and SD (ddof 1) over trials of each
    trial's mean curve, and the number of trials.
"""

from __future__ import annotations

import csv
import math

import numpy as np

from gaitdyn.batch import adapter
from gaitdyn.mocap.events import nan_mean_sd

PERCENT = np.arange(101, dtype=np.int16)


def trial_table(result, curves=None):
    """One trial's long table: ``side, cycle, percent, variable, value`` (pyarrow.Table).

    ``curves``: the result's :func:`gaitdyn.batch.adapter.curves`, when computed already.

    Examples
    --------
    >>> t = trial_table(compute_moments("walk.c3d"))  # doctest: +SKIP
    >>> t.column_names  # doctest: +SKIP
    ['side', 'cycle', 'percent', 'variable', 'value']
    """
    import pyarrow as pa

    cycles = adapter.cycles(result)
    parts = {"side": [], "cycle": [], "variable": [], "value": []}
    variables: list[str] = []
    for column, sides in (adapter.curves(result) if curves is None else curves).items():
        k, variable = adapter.split_column(column)
        for side_name, arr in sides.items():
            all_cycles = cycles[side_name]
            on_plate = [i for i, c in enumerate(all_cycles) if c[3]]
            numbers = np.arange(1, len(all_cycles) + 1) if len(arr) == len(all_cycles) else np.add(on_plate, 1)
            if variable not in variables:
                variables.append(variable)
            parts["side"].append(np.full(arr.size, k))
            parts["cycle"].append(np.repeat(numbers.astype(np.int32), arr.shape[1]))
            parts["variable"].append(np.full(arr.size, variables.index(variable), np.int32))
            parts["value"].append(arr.ravel())
    if not parts["value"]:
        return pa.table({"side": pa.array([], pa.string()), "cycle": pa.array([], pa.int32()),
                         "percent": pa.array([], pa.int16()), "variable": pa.array([], pa.string()),
                         "value": pa.array([], pa.float64())})
    n = sum(len(v) for v in parts["value"])
    return pa.table({
        "side": pa.array(np.concatenate(parts["side"])).dictionary_encode(),
        "cycle": np.concatenate(parts["cycle"]),
        "percent": np.tile(PERCENT, n // len(PERCENT)),
        "variable": pa.DictionaryArray.from_arrays(np.concatenate(parts["variable"]), variables),
        "value": pa.array(np.concatenate(parts["value"]), from_pandas=True),  # NaN (no kinetics there): null
    })


def trial_summary(result, curves=None) -> dict:
    """One trial's summary row (see the module docstring): speed, cadence, stance %, peak moments.

    ``curves``: the result's :func:`gaitdyn.batch.adapter.curves`, when computed already.
    """
    cycles = adapter.cycles(result)
    time = np.asarray(result.time, float)
    hips = [result.landmarks[s]["hip"][:, 0] for s in ("Right", "Left") if s in result.landmarks]
    row = {"mass_kg": float(result.mass), "height_m": float(result.height), "duration_s": float(time[-1] - time[0]),
           "speed_m_s": float(np.polyfit(time, np.mean(hips, axis=0), 1)[0]) if hips else math.nan}
    strides = [c[1] - c[0] for side in cycles.values() for c in side]
    row["cadence_steps_min"] = 120.0 / float(np.mean(strides)) if strides else math.nan
    for side, rows in cycles.items():
        k = side.code
        stance = [100.0 * (off - t0) / (t1 - t0) for t0, t1, off, _ in rows if off is not None]
        row[f"cycles_{k}"] = len(rows)
        row[f"cycles_on_plate_{k}"] = sum(bool(c[3]) for c in rows)  # numpy bools would sum to an int64
        row[f"stance_pct_{k}"] = float(np.mean(stance)) if stance else math.nan
    for column, sides in (adapter.curves(result) if curves is None else curves).items():
        if column.endswith("_moment_Nm_per_kg"):
            (arr,) = sides.values()
            row[f"peak_{column}"] = float(np.nanmax(nan_mean_sd(arr)[0]))
    return row


def long_table(parts):
    """The batch's long table from ``(trial, subject, condition, table)`` of each trial (pyarrow.Table)."""
    import pyarrow as pa

    tables = []
    for trial, subject, condition, table in parts:
        n = table.num_rows
        labels = {"trial": trial, "subject": subject, "condition": condition}
        cols = {k: pa.DictionaryArray.from_arrays(np.zeros(n, np.int32), [v]) for k, v in labels.items()}
        tables.append(pa.table({**cols, **{c: table[c].combine_chunks() for c in table.column_names}}))
    if not tables:
        return None
    return pa.concat_tables([t.unify_dictionaries() for t in tables], promote_options="permissive").unify_dictionaries()


def trial_means(long):
    """Each trial's mean curve over its cycles: ``trial, condition, side, variable, percent, value``.

    The long table comes in blocks of 101 rows (one cycle of one variable, percent 0-100:
    :func:`trial_table`); the blocks of each (trial, side, variable) are averaged per percent,
    nulls (no kinetics) left out, null where every cycle is null. The result is in the same
    blocks, one per (trial, side, variable), its label columns dictionary-encoded.
    """
    import pyarrow as pa

    n_pct = len(PERCENT)
    _check_blocks(long)
    keys = ["trial", "condition", "side", "variable"]
    columns = {k: long[k].unify_dictionaries().combine_chunks() for k in keys}
    codes = {k: columns[k].indices.to_numpy()[::n_pct].astype(np.int64) for k in keys}  # per block
    key = np.zeros_like(codes["trial"])
    for k in keys:
        key = key * len(columns[k].dictionary) + codes[k]
    _, first, which = np.unique(key, return_index=True, return_inverse=True)
    values = long["value"].to_numpy(zero_copy_only=False).reshape(-1, n_pct)  # nulls: NaN
    known = np.isfinite(values)
    cell = (which.reshape(-1, 1) * n_pct + np.arange(n_pct)).ravel()  # (group, percent) of each value
    size = len(first) * n_pct
    sums = np.bincount(cell, np.where(known, values, 0.0).ravel(), size)
    counts = np.bincount(cell, known.ravel(), size)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = sums / counts
    out = {k: pa.DictionaryArray.from_arrays(np.repeat(codes[k][first], n_pct).astype(np.int32), columns[k].dictionary)
           for k in keys}
    out["percent"] = np.tile(PERCENT, len(first))
    out["value"] = pa.array(mean, mask=counts == 0)
    return pa.table(out).select(["trial", "condition", "side", "variable", "percent", "value"])


def _check_blocks(table) -> None:
    """Refuse a table that is not in blocks of 101 rows, percent 0-100 each (:func:`trial_table`)."""
    n_pct = len(PERCENT)
    pct = table["percent"].to_numpy()
    if len(pct) % n_pct or not (pct.reshape(-1, n_pct) == PERCENT).all():
        raise ValueError("the table is not in blocks of one cycle (percent 0-100)")


def group_table(means):
    """Per condition, side, variable and percent: mean, SD (ddof 1) and count over the trials' mean curves."""
    import pyarrow as pa
    import pyarrow.compute as pc

    keys = ["condition", "side", "variable", "percent"]
    g = means.group_by(keys, use_threads=False).aggregate(
        [("value", "mean"), ("value", "stddev", pc.VarianceOptions(ddof=1)), ("value", "count")])
    g = g.rename_columns([*keys, "mean", "sd", "n_trials"]).select([*keys, "mean", "sd", "n_trials"])
    g = pa.table({k: g[k].cast(pa.string()) if pa.types.is_dictionary(g[k].type) else g[k] for k in g.column_names})
    return g.sort_by([(k, "ascending") for k in keys])


def group_curves(means, suffix: str) -> dict[str, dict[str, np.ndarray]]:
    """``{"<variable> (<side>)": {condition: (n_trials, 101)}}`` of the variables ending in ``suffix``.

    ``means``: :func:`trial_means`. Panels come by variable, then right before left; conditions
    and trials in sorted order.
    """
    import pyarrow as pa
    import pyarrow.compute as pc

    from gaitdyn.conventions import Side

    n_pct = len(PERCENT)
    _check_blocks(means)
    codes, labels, rank = {}, {}, {}
    for k in ("variable", "side", "condition", "trial"):
        col = means[k].combine_chunks()
        col = col if pa.types.is_dictionary(col.type) else pc.dictionary_encode(col)
        codes[k], labels[k] = col.indices.to_numpy()[::n_pct], col.dictionary.to_pylist()
        rank[k] = np.argsort(np.argsort(labels[k], kind="stable"))  # label code -> its place in sorted order
    values = means["value"].to_numpy(zero_copy_only=False).reshape(-1, n_pct)
    wanted = np.array([v.endswith(suffix) for v in labels["variable"]], bool)
    blocks = np.flatnonzero(wanted[codes["variable"]])
    out: dict[str, dict[str, np.ndarray]] = {}
    if not len(blocks):
        return out
    r = {k: rank[k][codes[k][blocks]] for k in codes}
    blocks = blocks[np.lexsort((r["trial"], r["condition"], -r["side"], r["variable"]))]
    key = np.stack([codes[k][blocks] for k in ("variable", "side", "condition")])
    starts = np.flatnonzero(np.r_[True, np.any(key[:, 1:] != key[:, :-1], axis=0)])
    for a, b in zip(starts, np.r_[starts[1:], len(blocks)], strict=True):
        variable, side, condition = (labels[k][codes[k][blocks[a]]] for k in ("variable", "side", "condition"))
        panel = f"{variable.removesuffix(suffix).replace('_', ' ')} ({Side.parse(side).value.lower()})"
        out.setdefault(panel, {})[condition] = values[blocks[a:b]]
    return out


def write_csv(path, rows: list[dict], fields: list[str] | None = None) -> None:
    """Rows of dicts as CSV (columns ``fields``, default in first-seen order), written atomically."""
    from gaitdyn.io import atomic_write

    fields = list(fields or [])
    for r in rows:
        fields += [k for k in r if k not in fields]
    with atomic_write(path, "w") as fh:
        w = csv.DictWriter(fh, fieldnames=fields, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
