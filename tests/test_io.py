"""Outputs are written whole or not at all, and never over a user's own files."""

import errno
import os
import stat
import subprocess
import sys
import tempfile

import pytest

import gaitdyn.io
from gaitdyn.io import OUTPUT_MARK, OutputError, atomic_write, check_output_file, output_dir


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    with pytest.raises(RuntimeError):
        with atomic_write(target) as fh:
            fh.write("half")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_output_dir_keeps_the_old_folder_on_failure(tmp_path):
    target = tmp_path / "results"
    with output_dir(target) as tmp:
        (tmp / "a.txt").write_text("first")
    with pytest.raises(RuntimeError):
        with output_dir(target) as tmp:
            (tmp / "a.txt").write_text("second")
            raise RuntimeError("boom")
    assert (target / "a.txt").read_text() == "first"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_output_dir_refuses_a_folder_it_did_not_write(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "precious.txt").write_text("data")
    with pytest.raises(OutputError, match="not a gaitdyn output folder"):
        with output_dir(mine):
            pass
    assert (mine / "precious.txt").read_text() == "data"
    with output_dir(tmp_path / "ours") as tmp:
        (tmp / "x").write_text("1")
    assert (tmp_path / "ours" / OUTPUT_MARK).exists()
    with output_dir(tmp_path / "ours") as tmp:  # a gaitdyn folder is replaced
        (tmp / "y").write_text("2")
    assert sorted(p.name for p in (tmp_path / "ours").iterdir()) == [OUTPUT_MARK, "y"]


def _dead_pid() -> int:
    """The pid of a process that has exited (and been reaped)."""
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    return int(proc.stdout)


def _with_umask(mask, fn):
    old = os.umask(mask)
    try:
        return fn()
    finally:
        os.umask(old)


@pytest.mark.parametrize(("mask", "file_mode", "dir_mode"), [(0o022, 0o644, 0o755), (0o027, 0o640, 0o750)])
def test_modes_follow_the_umask(tmp_path, mask, file_mode, dir_mode):
    def write():
        with atomic_write(tmp_path / "a.html") as fh:
            fh.write("x")
        with output_dir(tmp_path / "res") as tmp:
            with atomic_write(tmp / "b.png", "wb") as fh:
                fh.write(b"x")
            (tmp / "c.csv").write_text("1")

    _with_umask(mask, write)
    assert stat.S_IMODE((tmp_path / "a.html").stat().st_mode) == file_mode
    assert stat.S_IMODE((tmp_path / "res").stat().st_mode) == dir_mode
    for name in ("b.png", "c.csv", OUTPUT_MARK):
        assert stat.S_IMODE((tmp_path / "res" / name).stat().st_mode) == file_mode, name


def _ours(folder, text):
    folder.mkdir()
    (folder / OUTPUT_MARK).write_text("gaitdyn")
    (folder / "a.txt").write_text(text)


def test_leftovers_of_dead_runs_are_cleaned_and_live_or_foreign_ones_kept(tmp_path):
    dead = _dead_pid()
    target = tmp_path / "res"
    _ours(target, "current")
    _ours(tmp_path / f".res.{dead}.ab12.part", "half new")
    _ours(tmp_path / f".res.{dead}.cd34.old", "old")
    (tmp_path / f".res.{dead}.ef56.part").mkdir()  # empty: a removal that was cut short
    _ours(tmp_path / f".res.{os.getpid()}.gh78.part", "a live run's")
    foreign = tmp_path / f".res.{dead}.ij90.part"
    foreign.mkdir()
    (foreign / "mine.txt").write_text("user data, no mark")
    (tmp_path / f".res.csv.{dead}.kl12.part").write_text("another target's file")
    (tmp_path / f".res.{dead}.mn34.lock").write_text("")  # not a .part or .old: not touched
    with output_dir(target) as tmp:
        (tmp / "a.txt").write_text("new")
    assert (target / "a.txt").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["res", f".res.{os.getpid()}.gh78.part", foreign.name, f".res.csv.{dead}.kl12.part", f".res.{dead}.mn34.lock"])


def test_a_folder_a_kill_left_aside_is_put_back(tmp_path):
    dead = _dead_pid()
    _ours(tmp_path / f".res.{dead}.ab12.old", "old whole")
    _ours(tmp_path / f".res.{dead}.cd34.part", "new, maybe half")
    with pytest.raises(RuntimeError):
        with output_dir(tmp_path / "res"):
            raise RuntimeError("boom")
    assert (tmp_path / "res" / "a.txt").read_text() == "old whole"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_atomic_write_cleans_its_dead_temporary_files(tmp_path):
    dead = _dead_pid()
    (tmp_path / f".out.txt.{dead}.ab12.part").write_text("half")
    (tmp_path / f".out.txt.{os.getpid()}.cd34.part").write_text("live")
    with atomic_write(tmp_path / "out.txt") as fh:
        fh.write("whole")
    assert sorted(p.name for p in tmp_path.iterdir()) == [f".out.txt.{os.getpid()}.cd34.part", "out.txt"]


def test_replacing_without_an_atomic_exchange(tmp_path, monkeypatch):
    """Where renameat2 is missing the old folder goes aside, the new one in, then the old one away."""
    monkeypatch.setattr(gaitdyn.io, "_renameat2", lambda: None)
    for text in ("first", "second"):
        with output_dir(tmp_path / "res") as tmp:
            (tmp / "a.txt").write_text(text)
    assert (tmp_path / "res" / "a.txt").read_text() == "second"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_the_exchange_is_one_step(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    (a / "x").write_text("a")
    (b / "x").write_text("b")
    if not gaitdyn.io._exchange(a, b):
        pytest.skip("renameat2(RENAME_EXCHANGE) not available here: the rename fallback is used")
    assert (a / "x").read_text() == "b" and (b / "x").read_text() == "a"


def test_a_second_run_into_the_same_folder_is_refused_in_one_line(tmp_path):
    target = tmp_path / "res"
    with output_dir(target) as tmp:
        (tmp / "a.txt").write_text("first")
        with pytest.raises(OutputError, match=rf"another gaitdyn run \(pid {os.getpid()}\) is writing") as info:
            with output_dir(target):
                pass
        assert "\n" not in str(info.value)
    assert (target / "a.txt").read_text() == "first"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]  # the lock file went with the run


@pytest.mark.parametrize("kind", ["link", "dangling", "file"])
def test_links_and_files_are_refused_as_output_folders(tmp_path, kind):
    real = tmp_path / "real"
    _ours(real, "x")
    target = tmp_path / "res"
    if kind == "file":
        target.write_text("a user's file")
    else:
        target.symlink_to(real if kind == "link" else tmp_path / "nowhere")
    with pytest.raises(OutputError, match="not a gaitdyn output folder" if kind == "file" else "symbolic link"):
        with output_dir(target):
            pass
    if kind != "file":
        with pytest.raises(OutputError, match="symbolic link"):
            check_output_file(target)
    assert (real / "a.txt").read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["real", "res"]


def test_os_errors_while_writing_become_output_errors(tmp_path):
    full = tmp_path / "res"
    with pytest.raises(OutputError, match="cannot write .*res: No space left on device"):
        with output_dir(full):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    with pytest.raises(OutputError, match="cannot write .*f.txt: Read-only file system"):
        with atomic_write(tmp_path / "f.txt"):
            raise OSError(errno.EROFS, os.strerror(errno.EROFS))
    assert list(tmp_path.iterdir()) == []


def test_a_folder_holding_an_input_is_not_replaced(tmp_path):
    with output_dir(tmp_path / "res") as tmp:
        (tmp / "walk.c3d").write_text("the trial being read")
    with pytest.raises(OutputError, match=r"holds the input .*walk\.c3d"):
        with output_dir(tmp_path / "res", inputs=[None, tmp_path / "res" / "walk.c3d"]):
            pass
    assert (tmp_path / "res" / "walk.c3d").read_text() == "the trial being read"
    with output_dir(tmp_path / "other", inputs=[tmp_path / "res" / "walk.c3d"]) as tmp:
        (tmp / "a.txt").write_text("1")


@pytest.mark.parametrize("make", ["mkdtemp", "mkstemp"])
def test_a_stop_between_making_the_temporary_and_naming_it_leaves_nothing(tmp_path, monkeypatch, make):
    """A signal can land after the temporary folder (file) exists but before gaitdyn holds its name."""
    real = getattr(tempfile, make)

    def made_then_stopped(**kw):
        real(**kw)
        raise KeyboardInterrupt

    _ours(tmp_path / "res", "old")
    monkeypatch.setattr(tempfile, make, made_then_stopped)
    with pytest.raises(KeyboardInterrupt):
        with output_dir(tmp_path / "res") if make == "mkdtemp" else atomic_write(tmp_path / "f.txt"):
            pass
    monkeypatch.undo()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]
    assert (tmp_path / "res" / "a.txt").read_text() == "old"


def test_a_refused_run_names_the_holder_that_is_still_writing_its_pid(tmp_path):
    """The holder locks the lock file, then writes its pid: a run refused in between still names it
    (it read an empty file and said only "another gaitdyn run" once in a CI run)."""
    import fcntl
    import threading

    target = tmp_path / "res"
    lock = tmp_path / ".res.lock"
    fd = os.open(lock, os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    late = threading.Timer(0.05, lambda: os.write(fd, b"4242\n"))
    late.start()
    try:
        with pytest.raises(OutputError, match=r"another gaitdyn run \(pid 4242\) is writing"):
            with output_dir(target):
                pass
    finally:
        late.join()
        os.close(fd)
    assert not target.exists()
