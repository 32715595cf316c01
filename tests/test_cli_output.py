"""What the commands leave on disk: killed, stopped, raced, refused or done.

The runs go through ``gaitdyn.cli.main`` in processes forked from one warm driver (imports paid once),
so a run here is the console script's code path in a process of its own that can be killed.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from gaitdyn.io import OUTPUT_MARK, output_dir

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")

DRIVER = r"""
import json, os, signal, sys, traceback
from gaitdyn.cli import build_parser, main
build_parser()  # import every subcommand once: each forked run starts warm
# and what `gaitdyn moments` imports only when it runs (the command modules import it lazily)
import gaitdyn.moments.outputs, gaitdyn.moments.pipeline, gaitdyn.viz, gaitdyn.viz.moments_plots
while line := sys.stdin.readline():
    job = json.loads(line)
    if "wait" in job:
        print(json.dumps(os.waitstatus_to_exitcode(os.waitpid(job["wait"], 0)[1])), flush=True)
        continue
    pid = os.fork()
    if pid == 0:
        rc = 70
        try:
            os.dup2(os.open(job["stderr"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC), 2)
            os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
            os.chdir(job["cwd"])
            os.umask(job["umask"])
            if job["ignore_sigint"]:  # as a shell starts a background job
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            rc = main(job["argv"])
        except SystemExit as exc:  # argparse: --help, usage errors
            rc = exc.code if isinstance(exc.code, int) else 1
        except BaseException:
            traceback.print_exc()
        finally:
            sys.stderr.flush()
            os._exit(rc)
    print(json.dumps(pid), flush=True)
"""


def _pythonpath() -> str:
    """PYTHONPATH with this tree first, so the runs use the gaitdyn under test."""
    return os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))


class Lab:
    """A warm driver that forks ``gaitdyn`` runs on request."""

    def __init__(self, home: Path):
        self.home = home
        env = {**os.environ, "PYTHONPATH": _pythonpath(),
               "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
        self.proc = subprocess.Popen([sys.executable, "-c", DRIVER], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     text=True, env=env, cwd=home)
        self.count = 0

    def _ask(self, job):
        self.proc.stdin.write(json.dumps(job) + "\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def start(self, *argv, cwd=None, umask=0o022, ignore_sigint=False):
        """Fork a run of ``gaitdyn ARGV``; return its pid and the file its stderr goes to."""
        self.count += 1
        err = self.home / f"stderr{self.count}.txt"
        pid = self._ask({"argv": [str(a) for a in argv], "stderr": str(err), "cwd": str(cwd or self.home),
                         "umask": umask, "ignore_sigint": ignore_sigint})
        return pid, err

    def wait(self, pid) -> int:
        return self._ask({"wait": pid})

    def run(self, *argv, **kw):
        """Run ``gaitdyn ARGV`` to the end: exit status and stderr."""
        pid, err = self.start(*argv, **kw)
        return self.wait(pid), err.read_text()

    def close(self):
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def _running(pid) -> bool:
    """Whether ``pid`` runs (a finished run stays a zombie until the driver reaps it)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _hidden(parent: Path, name: str) -> list[str]:
    """What gaitdyn keeps beside ``parent/name`` while writing it (temporary folders, the lock)."""
    return sorted(n for n in os.listdir(parent) if n.startswith(f".{name}."))


def _wait_for_writing(parent: Path, name: str, pid, timeout=300) -> float | None:
    """Wait until run ``pid`` starts building its folder ``.NAME.PID.*.part``; the time, or None if it ended first."""
    prefix, end = f".{name}.{pid}.", time.monotonic() + timeout
    while time.monotonic() < end:
        if any(n.startswith(prefix) and n.endswith(".part") for n in os.listdir(parent)):
            return time.monotonic()
        if not _running(pid):
            return None
        time.sleep(0.0005)
    raise AssertionError(f"run {pid} did not start writing in {timeout} s")


def _snapshot(folder: Path) -> dict:
    """Every result file of a gaitdyn folder by name, its content (arrays for .npz); the mark must be there."""
    assert (folder / OUTPUT_MARK).is_file(), f"{folder} has no {OUTPUT_MARK}"
    out = {}
    for p in sorted(folder.rglob("*")):
        if p.is_dir() or p.name == OUTPUT_MARK:
            continue
        if p.suffix == ".npz":
            with np.load(p) as z:
                out[p.name] = {k: z[k].tobytes() for k in z.files}
        else:
            out[p.name] = p.read_bytes()
    return out


def _one_line(err: str, *words):
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for w in words:
        assert w in lines[0], err


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    lab = Lab(tmp_path_factory.mktemp("lab"))
    yield lab
    lab.close()


@pytest.fixture(scope="module")
def lab_trial(lab):
    """A synthetic trial (one gait cycle) and the two results it gives, at cutoffs 6 Hz (old) and 5 Hz (new)."""
    from gaitdyn.datasets import generate_trial, write_trial

    c3d = write_trial(generate_trial(n_cycles=1), lab.home / "walk")["c3d"]
    refs = {}
    for tag, cutoff in (("old", "6"), ("new", "5")):
        rc, err = lab.run("moments", c3d, "--no-plots", "--cutoff", cutoff, "-o", lab.home / tag)
        assert rc == 0, err
        refs[tag] = _snapshot(lab.home / tag)
    assert refs["old"] != refs["new"] and set(refs["old"]) == set(refs["new"])
    return c3d, refs


def _new_args(c3d, target, plots=False):
    return ("moments", c3d, "--cutoff", "5", *(() if plots else ("--no-plots",)), "-o", target)


def _writing_window(lab, c3d, target) -> float:
    """How long a run spends writing its folder, s (from its hidden folder appearing to its end)."""
    pid, _ = lab.start(*_new_args(c3d, target))
    t0 = _wait_for_writing(target.parent, target.name, pid)
    while _running(pid):
        time.sleep(0.0005)
    t1 = time.monotonic()
    assert lab.wait(pid) == 0
    return t1 - (t0 if t0 is not None else t1)


def test_sigkill_while_replacing_leaves_the_old_or_the_new_folder_whole(lab, lab_trial, tmp_path):
    """20 runs replacing a result, each killed (SIGKILL) at a random moment of its writing."""
    c3d, refs = lab_trial
    target = tmp_path / "res"
    window = max(_writing_window(lab, c3d, target), 0.01)
    rng = np.random.default_rng(17)
    outcomes, leftovers = Counter(), Counter()
    for _ in range(20):
        shutil.rmtree(target)
        shutil.copytree(lab.home / "old", target)
        pid, _ = lab.start(*_new_args(c3d, target))
        _wait_for_writing(tmp_path, "res", pid)
        time.sleep(rng.uniform(0, 1.3 * window))
        os.kill(pid, signal.SIGKILL)
        code = lab.wait(pid)
        assert code in (0, -signal.SIGKILL)
        snap = _snapshot(target)
        assert snap in (refs["old"], refs["new"])
        outcomes["old" if snap == refs["old"] else "new"] += 1
        if code == 0:
            assert snap == refs["new"]
        for name in _hidden(tmp_path, "res"):
            leftovers[name.rsplit(".", 1)[1]] += 1
    print(f"\nSIGKILL within a {window * 1e3:.0f} ms writing window, 20 tries: afterwards {dict(outcomes)}; "
          f"left beside it until the next run: {dict(leftovers)}")
    rc, err = lab.run(*_new_args(c3d, target))  # the next run finishes the job and tidies what the kills left
    assert rc == 0, err
    assert _snapshot(target) == refs["new"] and _hidden(tmp_path, "res") == []


@pytest.mark.parametrize(("sig", "code", "word", "ignored"), [(signal.SIGTERM, 143, "terminated", False),
                                                               (signal.SIGINT, 130, "interrupted", True)])
def test_a_signal_while_writing_stops_cleanly(lab, lab_trial, tmp_path, sig, code, word, ignored):
    """SIGTERM, and SIGINT even when the run inherited it as ignored: one line, the old folder, nothing else."""
    c3d, refs = lab_trial
    target = tmp_path / "res"
    shutil.copytree(lab.home / "old", target)
    pid, err = lab.start(*_new_args(c3d, target, plots=True), ignore_sigint=ignored)
    assert _wait_for_writing(tmp_path, "res", pid) is not None
    os.kill(pid, sig)
    assert lab.wait(pid) == code
    _one_line(err.read_text(), f"gaitdyn moments: {word}")
    assert _snapshot(target) == refs["old"] and _hidden(tmp_path, "res") == []


def _signal_mask(pid, field: str) -> int:
    """A signal mask of ``/proc/PID/status`` (``SigIgn``: ignored, ``SigCgt``: caught)."""
    line = next(ln for ln in Path(f"/proc/{pid}/status").read_text().splitlines() if ln.startswith(field + ":"))
    return int(line.split()[1], 16)


def test_sigint_stops_a_run_a_shell_started_in_the_background(lab_trial, tmp_path):
    """``cmd &`` in a script: the shell starts the job with SIGINT ignored; gaitdyn still stops on it."""
    c3d, _ = lab_trial
    env = {**os.environ, "PYTHONPATH": _pythonpath()}
    script = (f'"{sys.executable}" -m gaitdyn.cli moments "{c3d}" --no-plots -o res 2>err.txt & '
              'echo $!; wait $!; echo $?')
    sh = subprocess.Popen(["sh", "-c", script], cwd=tmp_path, stdout=subprocess.PIPE, text=True, env=env)
    pid = int(sh.stdout.readline())
    bit = 1 << (signal.SIGINT - 1)
    ignored, end = False, time.monotonic() + 120
    # The shell echoes $! right after its fork: until the child has exec'd, it is a copy of the shell,
    # with the shell's own SIGINT handling (caught, on a loaded machine, and the signal lost there).
    # Look at the masks only once the process is Python, until gaitdyn has installed its handler.
    while True:
        assert time.monotonic() < end and sh.poll() is None, "gaitdyn never caught SIGINT"
        if Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[0] == os.fsencode(sys.executable):
            if _signal_mask(pid, "SigCgt") & bit:
                break
            ignored = ignored or bool(_signal_mask(pid, "SigIgn") & bit)
        time.sleep(0.002)
    assert ignored, "the shell did not start the job with SIGINT ignored"
    os.kill(pid, signal.SIGINT)
    assert int(sh.communicate(timeout=120)[0].strip()) == 130
    _one_line((tmp_path / "err.txt").read_text(), "gaitdyn moments: interrupted")
    assert sorted(os.listdir(tmp_path)) == ["err.txt"]


def test_two_runs_into_one_folder_one_wins_whole_the_other_says_so(lab, lab_trial, tmp_path):
    c3d, refs = lab_trial
    target = tmp_path / "res"
    with output_dir(target):  # this process is writing the folder: a run into it is refused at once
        rc, err = lab.run(*_new_args(c3d, target))
    assert rc == 2
    _one_line(err, f"another gaitdyn run (pid {os.getpid()}) is writing")
    refused = 0
    for _ in range(4):  # pairs started together
        runs = [lab.start(*_new_args(c3d, target)) for _ in range(2)]
        codes = [lab.wait(pid) for pid, _ in runs]
        assert sorted(codes) in ([0, 0], [0, 2]), codes
        for (_, err), code in zip(runs, codes, strict=True):
            if code == 2:
                _one_line(err.read_text(), "another gaitdyn run (pid", "is writing")
        refused += 2 in codes
        assert _snapshot(target) == refs["new"] and _hidden(tmp_path, "res") == []
    print(f"\n4 pairs of runs into one folder: {refused} with one refused, {4 - refused} one after the other")


def _mount_tmpfs(where: Path, options: str):
    """Mount a tmpfs at ``where`` (root only); skip the test when this system does not allow it."""
    where.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)], capture_output=True, text=True)
    if r.returncode:
        pytest.skip(f"cannot mount a tmpfs here ({r.stderr.strip() or 'mount failed'}): the /sys test covers it")


def _umount(where: Path):
    subprocess.run(["umount", str(where)], check=True)


def test_a_full_disk_is_one_line_and_leaves_nothing(lab, lab_trial, tmp_path):
    c3d, _ = lab_trial
    small = tmp_path / "small"
    _mount_tmpfs(small, "size=16k")
    try:
        rc, err = lab.run(*_new_args(c3d, small / "res"))
        assert rc == 2
        _one_line(err, "gaitdyn moments: error: cannot write", "No space left on device")
        assert os.listdir(small) == []
    finally:
        _umount(small)


def _writers(lab_trial, place: Path):
    """Every command that writes, each aimed at ``place`` (argv, what it would create there)."""
    c3d, _ = lab_trial
    npz = c3d.parents[1] / "old" / "trajectory.npz"
    return {"model": (("model", "--height", "1.8", "--mass", "72.6", "-o", place / "s.urdf"),),
            "moments": (_new_args(c3d, place / "res"),),
            "replay": (("replay", npz, "--plain", "-o", place / "r.html"),),
            "passive": (("passive", "compass", "--slope", "3deg", "--steps", "2", "-o", place / "walk"),),
            "demo": (("demo", "-o", place / "demo"),)}


def _refused_everywhere(lab, lab_trial, place: Path):
    for command, (argv,) in _writers(lab_trial, place).items():
        rc, err = lab.run(*argv)
        assert rc == 2, (command, err)
        _one_line(err, f"gaitdyn {command}: error:")
        assert "Traceback" not in err


def test_a_read_only_place_is_one_line_exit_2_for_every_command(lab, lab_trial, tmp_path):
    ro = tmp_path / "ro"
    _mount_tmpfs(ro, "ro")
    try:
        _refused_everywhere(lab, lab_trial, ro)
        assert os.listdir(ro) == []
    finally:
        _umount(ro)


def test_a_place_under_sys_is_one_line_exit_2_for_every_command(lab, lab_trial):
    """/sys refuses new files to everyone, root included (CI runs as root, which ignores permission bits)."""
    place = Path("/sys/kernel")
    if not place.is_dir():
        pytest.skip("no /sys/kernel here")
    before = set(os.listdir(place))
    _refused_everywhere(lab, lab_trial, place)
    assert set(os.listdir(place)) == before


@pytest.mark.parametrize("kind", ["link", "dangling"])
def test_a_symbolic_link_as_output_is_refused(lab, lab_trial, tmp_path, kind):
    real = tmp_path / "real"
    real.mkdir()
    for command, (argv,) in _writers(lab_trial, tmp_path).items():
        if command == "demo":  # see test_demo_refuses_a_folder_it_did_not_write
            continue
        out = Path(argv[-1]).with_suffix(".npz") if command == "passive" else Path(argv[-1])
        out.symlink_to(real if kind == "link" else tmp_path / "nowhere")
        rc, err = lab.run(*argv)
        assert rc == 2, (command, err)
        _one_line(err, f"gaitdyn {command}: error:", "symbolic link")
        out.unlink()
    assert os.listdir(real) == []


def test_outputs_are_0644_and_folders_0755_under_umask_022(lab, lab_trial, tmp_path):
    writers = _writers(lab_trial, tmp_path)
    for command in ("model", "moments", "replay", "passive"):
        (argv,) = writers[command]
        rc, err = lab.run(*argv, umask=0o022)
        assert rc == 0, (command, err)
    made = [p for p in tmp_path.rglob("*") if not p.name.startswith("stderr")]
    assert {p.name for p in made} >= {"s.urdf", "res", "moments.csv", "trajectory.npz", "r.html", "walk.npz",
                                      "walk_limit_cycle.png", OUTPUT_MARK}
    modes = {p.relative_to(tmp_path).as_posix(): oct(p.stat().st_mode & 0o777) for p in made}
    assert modes == {k: oct(0o755 if (tmp_path / k).is_dir() else 0o644) for k in modes}


def test_demo_refuses_a_folder_it_did_not_write(lab, tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "subject_body7.urdf").write_text("<robot name='my own, hand-tuned'/>")
    rc, err = lab.run("demo", "-o", mine)
    assert (mine / "subject_body7.urdf").read_text() == "<robot name='my own, hand-tuned'/>"
    assert sorted(os.listdir(mine)) == ["subject_body7.urdf"]
    assert rc == 2
    _one_line(err, "gaitdyn demo: error:", "not a gaitdyn output folder")


def test_moments_refuses_to_replace_the_folder_holding_its_input(lab, lab_trial, tmp_path):
    """``-o`` naming a gaitdyn output folder that holds the trial being read: refused before anything is lost."""
    c3d, _ = lab_trial
    res = tmp_path / "res"
    rc, err = lab.run("moments", c3d, "--no-plots", "-o", res)
    assert rc == 0, err
    inside = res / "walk.c3d"
    shutil.copy(c3d, inside)
    before = _snapshot(res)
    rc, err = lab.run("moments", inside, "--no-plots", "-o", res)
    assert rc == 2
    _one_line(err, "gaitdyn moments: error:", "walk.c3d")
    assert _snapshot(res) == before
