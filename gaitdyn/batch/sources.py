"""The trials of a batch: from folders, glob patterns or a manifest CSV.

A **folder** gives every ``*.c3d`` below it, a **glob** (``data/*/walk_*.c3d``, ``**`` allowed)
every C3D file it matches, a **manifest** (a ``.csv`` file) one trial per row with the columns

``path``
    the C3D file, absolute or relative to the manifest's folder (required);
``subject``, ``condition``
    labels for the tables (default: the folder holding the file, and ``all``);
``mass``, ``height``
    kg and m (default: the file's PROCESSING values, as ``gaitdyn moments`` does);
``static``
    a static (standing) trial: accepted as a column, but it must be empty, since the moments
    pipeline scales the model from the walking trial's own markers (a non-empty value is an
    error rather than a silently ignored file).

A trial's id is its path relative to the folder, the glob's fixed part or the manifest's folder,
without the suffix (``s01/walk_1``); its results go to ``<output>/<id>/``. For folders and globs,
``--subjects subjects.csv`` (columns ``subject``, ``mass``, ``height``, optional ``condition``)
gives each subject's body mass and height.
"""

from __future__ import annotations

import csv
import glob
import math
from dataclasses import dataclass
from pathlib import Path

from gaitdyn.errors import FileFormatError, GaitdynError


class BatchSourceError(GaitdynError, ValueError):
    """A batch source (folder, glob, manifest, subjects table) that cannot be read as trials."""


@dataclass(frozen=True)
class TrialSource:
    """One trial of a batch.

    Attributes
    ----------
    path : Path
        The C3D file (absolute, so that workers elsewhere find it on a shared file system).
    trial : str
        Its id (a relative path without suffix, ``/``-separated); the result folder's name.
    subject, condition : str
        Labels for the tables.
    mass, height : float or None
        kg and m; None: the file's values.
    """

    path: Path
    trial: str
    subject: str
    condition: str = "all"
    mass: float | None = None
    height: float | None = None


def _number(text: str | None, what: str, where: str) -> float | None:
    if text is None or not text.strip():
        return None
    try:
        value = float(text)
    except ValueError:
        raise BatchSourceError(f"{where}: {what} {text!r} is not a number") from None
    if not math.isfinite(value) or value <= 0:
        raise BatchSourceError(f"{where}: {what} must be a positive number, got {text!r}")
    return value


def _rows(path: Path, required: tuple[str, ...]) -> list[tuple[int, dict]]:
    """A CSV's rows as dicts (column names stripped, lower case), with their line numbers."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            reader = csv.DictReader(fh)
            fields = [f.strip().lower() for f in reader.fieldnames or []]
            missing = [c for c in required if c not in fields]
            if missing:
                raise BatchSourceError(f"{path}: missing column(s) {', '.join(missing)} (has {', '.join(fields)})")
            reader.fieldnames = fields
            return [(reader.line_num, {k: (v or "").strip() for k, v in row.items() if k}) for row in reader]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise BatchSourceError(f"cannot read {path}: {exc}") from exc


def _trial_id(path: Path, root: Path) -> str:
    try:
        rel = path.resolve().relative_to(root.resolve())
    except ValueError:
        rel = Path(path.name)
    return rel.with_suffix("").as_posix()


def _from_manifest(manifest: Path) -> list[TrialSource]:
    out = []
    for line, row in _rows(manifest, ("path",)):
        where = f"{manifest} line {line}"
        if row.get("static"):
            raise BatchSourceError(f"{where}: a static trial is given ({row['static']}), but the moments pipeline "
                                   "scales the model from the walking trial's markers: leave 'static' empty")
        if not row["path"]:
            raise BatchSourceError(f"{where}: empty path")
        path = Path(row["path"])
        path = path if path.is_absolute() else manifest.parent / path
        if not path.is_file():
            raise BatchSourceError(f"{where}: no file {path}")
        out.append(TrialSource(path.resolve(), _trial_id(path, manifest.parent), row.get("subject") or path.parent.name,
                               row.get("condition") or "all", _number(row.get("mass"), "mass", where),
                               _number(row.get("height"), "height", where)))
    return out


def _glob_root(pattern: str) -> Path:
    """The fixed folder part of a glob pattern (``data/*/x.c3d`` -> ``data``)."""
    parts = Path(pattern).parts
    fixed = parts[: next((i for i, p in enumerate(parts) if glob.has_magic(p)), len(parts))]
    return Path(*fixed) if fixed else Path(".")


def collect_trials(sources, subjects: str | Path | None = None) -> list[TrialSource]:
    """The trials named by ``sources`` (folders, globs, manifests), in order, each once.

    Parameters
    ----------
    sources : list of str or Path
    subjects : str or Path, optional
        CSV with ``subject``, ``mass``, ``height`` (optional ``condition``) for folder and glob
        trials, whose subject is the name of the folder holding the file.

    Returns
    -------
    list of TrialSource

    Raises
    ------
    BatchSourceError
        A source matching nothing, a bad manifest row, or two trials with the same id.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> (root / "s01").mkdir(); _ = (root / "s01" / "walk.c3d").write_bytes(b"")
    >>> [(t.trial, t.subject, t.condition) for t in collect_trials([root])]
    [('s01/walk', 's01', 'all')]
    """
    table = {}
    if subjects is not None:
        for line, row in _rows(Path(subjects), ("subject", "mass", "height")):
            where = f"{subjects} line {line}"
            table[row["subject"]] = (_number(row["mass"], "mass", where), _number(row["height"], "height", where),
                                     row.get("condition") or "all")
    out: list[TrialSource] = []
    for source in map(str, sources):
        path = Path(source)
        if path.suffix.lower() == ".csv" and path.is_file():
            out += _from_manifest(path)
            continue
        if path.is_dir():
            root, files = path, sorted(p for p in path.rglob("*") if p.suffix.lower() == ".c3d" and p.is_file())
        elif path.is_file():
            root, files = path.parent, [path]
        else:
            root, files = _glob_root(source), sorted(Path(p) for p in glob.glob(source, recursive=True))
        if not files:
            raise BatchSourceError(f"{source}: no C3D file (not a folder, file, manifest .csv or matching glob)")
        for f in files:
            subject = f.parent.name
            mass, height, condition = table.get(subject, (None, None, "all"))
            out.append(TrialSource(f.resolve(), _trial_id(f, root), subject, condition, mass, height))
    seen: dict[str, Path] = {}
    for t in out:
        if t.trial in seen:
            raise BatchSourceError(f"two trials would share the result folder {t.trial!r}: {seen[t.trial]} and "
                                   f"{t.path} (give them distinct relative paths, e.g. through a manifest)")
        seen[t.trial] = t.path
    if not out:
        raise FileFormatError("no trials given")
    return out
