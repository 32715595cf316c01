"""Run many ``gaitdyn`` command lines, each in a forked child with time and memory limits.

Used by ``tests/test_fuzz.py`` as ``python tests/fuzz_runner.py cases.json results.json``. The
runner imports gaitdyn once, then forks one child per case, so a case costs its own work and not
the interpreter's start-up; a child that crashes in native code (a signal), runs out of memory or
hangs is contained and reported, never the runner.

``cases.json`` is a list of ``{"id", "argv", "cwd"}``; each child runs ``gaitdyn.cli.main(argv)``
in ``cwd`` with stdout and stderr in ``cwd/stdout`` and ``cwd/stderr``. ``results.json`` gets, per
case, ``{"id", "status", "code", "seconds"}`` with status ``exit`` (``code`` is the exit status),
``signal`` (``code`` is the signal number), ``hang`` (killed at the time limit) or ``traceback``
(an exception escaped ``main``: exit status 1 and the traceback on stderr).
"""

from __future__ import annotations

import json
import os
import resource
import signal
import sys
import time
import traceback

TIME_LIMIT = 60.0  # s per case
MEMORY_LIMIT = 4 << 30  # bytes of address space per case


def _child(case) -> int:
    os.chdir(case["cwd"])
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
    for fd, name in ((1, "stdout"), (2, "stderr")):
        out = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(out, fd)
        os.close(out)
    sys.stdout = os.fdopen(1, "w", buffering=1)
    sys.stderr = os.fdopen(2, "w", buffering=1)
    from gaitdyn.cli import main

    try:
        code = int(main(case["argv"]) or 0)
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code if isinstance(exc.code, int) else 1
    except BaseException:
        traceback.print_exc()
        code = 1
        sys.stderr.write("\n[fuzz_runner: traceback]\n")
    sys.stdout.flush()
    sys.stderr.flush()
    return code


def run_case(case) -> dict:
    """Fork, run one case, wait for it within :data:`TIME_LIMIT`."""
    t0 = time.monotonic()
    pid = os.fork()
    if pid == 0:  # the child never returns
        code = 1
        try:
            code = _child(case)
        finally:
            os._exit(code)
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() - t0 > TIME_LIMIT:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            return {"id": case["id"], "status": "hang", "code": None, "seconds": TIME_LIMIT}
        time.sleep(0.005)
    seconds = time.monotonic() - t0
    if os.WIFSIGNALED(status):
        return {"id": case["id"], "status": "signal", "code": os.WTERMSIG(status), "seconds": seconds}
    code = os.WEXITSTATUS(status)
    with open(os.path.join(case["cwd"], "stderr"), errors="replace") as fh:
        tb = "[fuzz_runner: traceback]" in fh.read()
    return {"id": case["id"], "status": "traceback" if tb else "exit", "code": code, "seconds": seconds}


def main(argv) -> int:
    cases_path, results_path = argv
    with open(cases_path) as fh:
        cases = json.load(fh)
    import importlib

    for name in ("gaitdyn.cli", "gaitdyn.commands.model", "gaitdyn.commands.moments", "gaitdyn.commands.replay",
                 "gaitdyn.moments.pipeline", "gaitdyn.moments.outputs", "ezc3d"):
        importlib.import_module(name)  # the heavy imports (2.4 s of CPU) once, before forking
    results = [run_case(case) for case in cases]
    with open(results_path, "w") as fh:
        json.dump(results, fh)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
