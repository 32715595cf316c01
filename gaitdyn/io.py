"""Output files written whole or not at all.

Every file gaitdyn writes goes through :func:`atomic_write` (or :func:`output_dir` for a folder of
results): the data land in a temporary file beside the target and are renamed into place only once
complete, so a failure leaves no partial file behind.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from gaitdyn.errors import GaitdynError


class OutputError(GaitdynError, OSError):
    """An output path gaitdyn cannot write (missing folder, not writable)."""


def check_output_file(path: str | os.PathLike) -> Path:
    """Resolve an output file path; its folder must exist."""
    path = Path(path)
    if not path.parent.resolve().is_dir():
        raise OutputError(f"output folder {path.parent} does not exist")
    if path.is_dir():
        raise OutputError(f"output {path} is a folder, not a file")
    return path


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w"):
    """Open a temporary file beside ``path``; rename it onto ``path`` when the block succeeds.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_write(target) as fh:
    ...     _ = fh.write("hello")
    >>> target.read_text()
    'hello'
    """
    path = check_output_file(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    try:
        with os.fdopen(fd, mode) as fh:
            yield fh
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


#: Marks a folder written by :func:`output_dir`, the only kind it may replace.
OUTPUT_MARK = ".gaitdyn-output"


@contextmanager
def output_dir(path: str | os.PathLike):
    """Yield a temporary folder that becomes ``path`` (created or replaced) when the block succeeds.

    The parent of ``path`` must exist. An existing ``path`` is replaced only when it is empty or
    was written by gaitdyn (it holds :data:`OUTPUT_MARK`); any other folder or file is refused, so
    ``-o`` can never wipe a user's data. On any error the temporary folder is removed and ``path``
    is left as it was.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "results"
    >>> with output_dir(target) as tmp:
    ...     _ = (tmp / "a.txt").write_text("1")
    >>> sorted(p.name for p in target.iterdir())
    ['.gaitdyn-output', 'a.txt']
    """
    path = Path(path)
    if not path.resolve().parent.is_dir():
        raise OutputError(f"output folder {path.parent} does not exist")
    if path.exists() and not (path.is_dir() and (not any(path.iterdir()) or (path / OUTPUT_MARK).exists())):
        raise OutputError(f"{path} exists and is not a gaitdyn output folder: choose a new or empty folder")
    tmp = Path(tempfile.mkdtemp(dir=path.resolve().parent, prefix=f".{path.name}.", suffix=".part"))
    try:
        yield tmp
        (tmp / OUTPUT_MARK).write_text("written by gaitdyn; the folder is replaced on the next run\n")
        if path.exists():
            shutil.rmtree(path)
        os.replace(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
