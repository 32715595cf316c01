"""Output files and folders written whole or not at all, never over a user's own files.

Every file gaitdyn writes goes through :func:`atomic_write`, every folder of results through
:func:`output_dir`. The data land under a hidden name beside the target and take the target's name
only once complete, so a failure, an interrupt or a kill leaves the previous output (or nothing).
Any ``OSError`` on the way (read-only place, permission denied, disk full) becomes an
:class:`~gaitdyn.errors.OutputError`: one line, exit status 2 on the command line.

How a folder is replaced
------------------------
The new folder is built as ``.NAME.PID.XXXX.part`` beside ``NAME``; it holds :data:`OUTPUT_MARK` from
its first moment. Once it is complete:

* on Linux, ``renameat2(RENAME_EXCHANGE)`` swaps it with the old ``NAME`` in one step, so ``NAME`` is
  at every instant the old result or the new one, whole; the old one, now under the hidden name, is
  then removed (its mark last, so a half-removed folder is still recognised as gaitdyn's);
* where the C library, the kernel or the file system lacks the exchange, the old folder is renamed
  to ``.NAME.PID.XXXX.old``, the new one to ``NAME``, and the old one removed. A kill between the two
  renames leaves ``NAME`` missing until the next run into the same place, which renames the old
  folder back first.

A run holds an exclusive ``fcntl.flock`` on ``.NAME.lock`` (which names its pid) while it writes, so
two runs into one folder never interleave: the second stops with an :class:`OutputError` naming the
first. Holding that lock, a run removes the leftovers of killed runs into the same place: hidden
``.part``/``.old`` folders that carry the mark (or are empty) and whose pid is no longer alive.
:func:`atomic_write` cleans its own dead ``.NAME.PID.XXXX.part`` files in the same way.

Files are created ``0666`` and folders ``0777`` less the umask (``0644``/``0755`` under umask 022), as
``open`` and ``mkdir`` would make them.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import functools
import json
import math
import numbers
import os
import shutil
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from gaitdyn.errors import GaitdynError, OutputError

__all__ = ["OUTPUT_MARK", "OutputError", "atomic_write", "check_output_dir", "check_output_file", "json_text",
           "output_dir"]

#: Marks a folder written by :func:`output_dir`, the only kind it may replace.
OUTPUT_MARK = ".gaitdyn-output"


def json_text(value, **dumps) -> str:
    """Strict JSON of ``value``: every non-finite number (NaN, ±inf) as ``null``.

    Python's :func:`json.dumps` writes a bare ``NaN``, which other JSON readers refuse; in a result
    a NaN is a figure that does not exist (a cadence without strides, a second vGRF peak of a
    single-peaked curve), which JSON spells ``null``. Other numbers (numpy's too) are written as
    numbers; ``dumps`` goes to :func:`json.dumps` (``indent=2``, ...).

    Examples
    --------
    >>> json_text({"peaks_bw": (1.16, float("nan")), "n": 3})
    '{"peaks_bw": [1.16, null], "n": 3}'
    """
    def finite(v):
        if isinstance(v, dict):
            return {k: finite(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [finite(x) for x in v]
        if isinstance(v, numbers.Real) and not isinstance(v, numbers.Integral) and not math.isfinite(v):
            return None
        return v

    return json.dumps(finite(value), default=float, allow_nan=False, **dumps)


def _umask() -> int:
    """The process umask, read without changing it where Linux allows (thread-safe)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _absolute(path: str | os.PathLike, what: str) -> Path:
    """``path`` made absolute without following a link in its last component."""
    if not os.fspath(path):
        raise OutputError(f"the {what} name is empty: give a path")
    path = Path(os.path.abspath(path))
    if not path.name:
        raise OutputError(f"cannot write the {what} {path}: give a path below it")
    return path


def _check_place(path: Path, shown, what: str) -> None:
    """The folder holding ``path`` exists and is writable, and ``path`` is not a symbolic link."""
    if not path.parent.is_dir():
        raise OutputError(f"output folder {Path(shown).parent} does not exist")
    if path.is_symlink():
        raise OutputError(f"output {shown} is a symbolic link: give the {what} itself, not a link")
    if not os.access(path.parent, os.W_OK):
        raise OutputError(f"cannot write in {Path(shown).parent}: read-only or permission denied")


def check_output_file(path: str | os.PathLike) -> Path:
    """Check that ``path`` can be written as a file, before any work is done.

    Parameters
    ----------
    path : str or path-like
        The file to write; its folder must exist and be writable.

    Returns
    -------
    Path
        ``path`` as given.

    Raises
    ------
    OutputError
        An empty name, a missing or unwritable folder, a folder or symbolic link at ``path``.

    Examples
    --------
    >>> check_output_file("/no/such/folder/x.csv")
    Traceback (most recent call last):
    ...
    gaitdyn.errors.OutputError: output folder /no/such/folder does not exist
    """
    full = _absolute(path, "output file")
    _check_place(full, path, "file")
    if full.is_dir():
        raise OutputError(f"output {path} is a folder, not a file")
    return Path(path)


def check_output_dir(path: str | os.PathLike, inputs=()) -> Path:
    """Check that ``path`` can be created or replaced as an output folder, before any work is done.

    An existing ``path`` may be replaced only when it is an empty folder or one gaitdyn wrote (it
    holds :data:`OUTPUT_MARK`), and holds none of the files named in ``inputs`` (paths a command
    reads: replacing the folder would delete them). Returns ``path`` as given; raises
    :class:`OutputError` for an empty name, a missing or unwritable parent, a symbolic link, a file,
    a folder gaitdyn did not write, or one holding an input.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> mine = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (mine / "notes.txt").write_text("mine")
    >>> check_output_dir(mine)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    gaitdyn.errors.OutputError: ... exists and is not a gaitdyn output folder: choose a new or empty folder
    """
    full = _absolute(path, "output folder")
    _check_place(full, path, "folder")
    if full.exists() and not (full.is_dir() and (not any(full.iterdir()) or (full / OUTPUT_MARK).exists())):
        raise OutputError(f"{path} exists and is not a gaitdyn output folder: choose a new or empty folder")
    real = full.resolve()
    for name in filter(None, inputs):
        if Path(name).resolve().is_relative_to(real):
            raise OutputError(f"output folder {path} holds the input {name}, which replacing it would delete: "
                              "choose another output folder")
    return Path(path)


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists (this one included)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def _gone(pid: int) -> bool:
    return not _alive(pid)


def _mine(pid: int) -> bool:
    return pid == os.getpid()


def _leftovers(path: Path, suffixes: tuple[str, ...], whose=_gone):
    """Hidden ``.NAME.PID.XXXX<suffix>`` entries beside ``path`` of the writers ``whose(PID)`` selects
    (by default those whose process is gone)."""
    prefix = f".{path.name}."
    with os.scandir(path.parent) as it:
        entries = list(it)
    for entry in entries:
        rest = entry.name[len(prefix):] if entry.name.startswith(prefix) else ""
        suffix = next((s for s in suffixes if rest.endswith(s)), None)
        if suffix is None:
            continue
        fields = rest[: -len(suffix)].split(".")
        if len(fields) == 2 and fields[0].isdigit() and fields[1] and whose(int(fields[0])):
            yield Path(entry.path), suffix


def _tmp_name(path: Path, suffix: str) -> dict:
    return {"dir": path.parent, "prefix": f".{path.name}.{os.getpid()}.", "suffix": suffix}


def _as_output_error(exc: OSError, path) -> OutputError:
    reason = exc.strerror or str(exc)
    return OutputError(f"cannot write {path}: {reason}")


def _clean_files(path: Path, whose) -> None:
    """Remove the temporary files of :func:`atomic_write` beside ``path`` of the writers ``whose`` selects."""
    for old, _ in _leftovers(path, (".part",), whose):
        if old.is_file() and not old.is_symlink():
            old.unlink(missing_ok=True)


@contextmanager
def atomic_write(path: str | os.PathLike, mode: str = "w"):
    """Open a temporary file beside ``path``; rename it onto ``path`` when the block succeeds.

    The file is created with mode ``0666`` less the umask. A failure inside the block removes the
    temporary file and leaves ``path`` as it was; an ``OSError`` (disk full, read-only) is raised
    as :class:`OutputError`.

    Parameters
    ----------
    path : str or path-like
        The file to write (see :func:`check_output_file`).
    mode : str
        ``"w"`` (text) or ``"wb"`` (bytes).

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
    full = _absolute(path, "output file")
    tmp = None
    try:
        _clean_files(full, _gone)
        fd, tmp = tempfile.mkstemp(**_tmp_name(full, ".part"))
        with os.fdopen(fd, mode) as fh:
            os.fchmod(fd, 0o666 & ~_umask())
            yield fh
        os.replace(tmp, full)
    except BaseException as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        else:  # stopped between creating the file and learning its name
            _clean_files(full, _mine)
        if isinstance(exc, OSError) and not isinstance(exc, GaitdynError):
            raise _as_output_error(exc, path) from exc
        raise


def _holder(fd: int, wait: float = 0.5) -> str:
    """The pid a held lock file names; its holder writes it just after locking, so wait up to ``wait`` s."""
    deadline = time.monotonic() + wait
    while True:
        holder = os.pread(fd, 32, 0).decode(errors="replace").strip()
        if holder.isdigit() or time.monotonic() > deadline:
            return holder
        time.sleep(0.005)


@contextmanager
def _lock(path: Path, shown):
    """Hold an exclusive lock on ``.NAME.lock`` beside ``path``; refuse when another run holds it."""
    lock = path.with_name(f".{path.name}.lock")
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            who = f" (pid {holder})" if holder.isdigit() else ""
            raise OutputError(f"another gaitdyn run{who} is writing {shown}: wait for it or choose "
                              "another output") from None
        try:
            same = os.stat(lock).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:  # not a lock file its last holder removed while we waited to open it
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        lock.unlink(missing_ok=True)
        os.close(fd)


def _remove(folder: Path) -> None:
    """Remove a gaitdyn folder, its mark last (a kill half-way leaves it recognisable)."""
    for entry in folder.iterdir():
        if entry.name == OUTPUT_MARK:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
    (folder / OUTPUT_MARK).unlink(missing_ok=True)
    folder.rmdir()


def _clean(path: Path, whose=_gone) -> None:
    """Remove what runs into ``path`` left (by default killed ones); put back a folder one left aside."""
    found = sorted(_leftovers(path, (".old", ".part"), whose), key=lambda e: e[1] != ".old")
    for folder, suffix in found:
        if folder.is_symlink() or not folder.is_dir():
            continue
        if not (folder / OUTPUT_MARK).exists() and any(folder.iterdir()):
            continue  # not ours
        if suffix == ".old" and not os.path.lexists(path):
            os.rename(folder, path)
        else:
            _remove(folder)


@functools.cache
def _renameat2():
    """The C library's ``renameat2``, or None where there is none."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    return fn


_AT_FDCWD, _RENAME_EXCHANGE = -100, 2


def _exchange(a: Path, b: Path) -> bool:
    """Swap the paths ``a`` and ``b`` in one step; False where the system cannot."""
    fn = _renameat2()
    if fn is None:
        return False
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _swap_in(new: Path, path: Path) -> None:
    """Make the complete folder ``new`` into ``path``, replacing what is there (see the module notes)."""
    if not os.path.lexists(path):
        os.rename(new, path)
    elif _exchange(new, path):
        _remove(new)  # now the old folder
    else:
        old = new.with_name(new.name[: -len(".part")] + ".old")
        os.rename(path, old)
        try:
            os.rename(new, path)
        except BaseException:
            os.rename(old, path)
            raise
        _remove(old)


def _discard(path: Path) -> None:
    """After a failure or a stop: remove this run's folders beside ``path`` (named or not yet), keep ``path``."""
    try:
        _clean(path, _mine)
    except OSError:
        for folder, _ in _leftovers(path, (".part",), _mine):
            shutil.rmtree(folder, ignore_errors=True)


@contextmanager
def output_dir(path: str | os.PathLike, inputs=()):
    """Yield a temporary folder that becomes ``path`` (created or replaced) when the block succeeds.

    The parent of ``path`` must exist. An existing ``path`` is replaced only when it is empty or
    was written by gaitdyn (it holds :data:`OUTPUT_MARK`); any other folder or file is refused, so
    ``-o`` can never wipe a user's data, nor a folder holding one of ``inputs`` (the files the run
    reads). The swap is atomic (see the module notes); on any error the
    temporary folder is removed and ``path`` is left as it was. A second run into the same ``path``
    while one writes is refused.

    Raises
    ------
    OutputError
        As :func:`check_output_dir`; another run writing ``path``; any ``OSError`` while writing.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "results"
    >>> with output_dir(target) as tmp:
    ...     _ = (tmp / "a.txt").write_text("1")
    >>> sorted(p.name for p in target.iterdir())
    ['.gaitdyn-output', 'a.txt']
    """
    full = _absolute(path, "output folder")
    check_output_dir(path, inputs)
    try:
        with _lock(full, path):
            _clean(full)
            check_output_dir(path, inputs)  # again, under the lock
            try:
                tmp = Path(tempfile.mkdtemp(**_tmp_name(full, ".part")))
                tmp.chmod(0o777 & ~_umask())
                (tmp / OUTPUT_MARK).write_text(f"written by gaitdyn (pid {os.getpid()}); "
                                               "the folder is replaced on the next run\n")
                yield tmp
                _swap_in(tmp, full)
            except BaseException:
                _discard(full)
                raise
    except OSError as exc:
        if isinstance(exc, GaitdynError):
            raise
        raise _as_output_error(exc, path) from exc
