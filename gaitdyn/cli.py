"""The ``gaitdyn`` command: each subcommand is a thin layer over a library call.

Subcommands live in :mod:`gaitdyn.commands`, one module each, with ``add_parser(subparsers)`` and
``run(args) -> int``. What a user sees when a run fails is one line on stderr:

* a :class:`~gaitdyn.errors.GaitdynError`, an ``OSError`` or a usage error: exit status 2;
* SIGINT (Ctrl-C): exit status 130; SIGTERM (``kill``, a supervisor stopping the job): 143.

Signals are installed explicitly for every command (:func:`stop_on_signals`): a job started in the
background by a non-interactive shell (``cmd &``, ``nohup``) inherits SIGINT as ignored, and Python's
default leaves SIGTERM killing the process without unwinding. Either signal raises
:class:`KeyboardInterrupt` in the main thread, so outputs under construction are removed
(:mod:`gaitdyn.io`) and servers close before the command exits.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
from contextlib import contextmanager

from gaitdyn import __version__
from gaitdyn.errors import GaitdynError

#: Subcommand modules in gaitdyn.commands, in the order ``gaitdyn --help`` lists them.
COMMANDS = ("model", "moments", "markers", "passive", "simulate", "replay", "demo")


class Terminated(KeyboardInterrupt):
    """SIGTERM, delivered like Ctrl-C so that every ``except KeyboardInterrupt`` cleans up."""


def _terminate(signum, frame):
    raise Terminated


@contextmanager
def stop_on_signals():
    """SIGINT raises KeyboardInterrupt and SIGTERM :class:`Terminated` while the block runs.

    SIGINT gets Python's own handler back even when the process inherited it as ignored. The
    previous handlers are restored afterwards. Outside the main thread nothing is changed (signals
    are delivered to the main thread only).

    Examples
    --------
    >>> import signal
    >>> with stop_on_signals():
    ...     signal.getsignal(signal.SIGINT) is signal.default_int_handler
    True
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        for s, handler in saved.items():
            signal.signal(s, handler if handler is not None else signal.SIG_DFL)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (with a pointer to ``--help``), exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    parser = _Parser(prog="gaitdyn", description="Dynamics of human walking.")
    parser.add_argument("--version", action="version", version=f"gaitdyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"gaitdyn.commands.{name}")
        module.add_parser(sub).set_defaults(_run=module.run)
    return parser


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, OSError) and not isinstance(exc, GaitdynError) and exc.strerror:
        text = exc.strerror + (f": {exc.filename}" if exc.filename else "")
    else:
        text = str(exc)
    return " ".join(text.split())


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``gaitdyn`` console script; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    name = next((a for a in argv if not a.startswith("-")), None)
    command = f"gaitdyn {name}" if name in COMMANDS else "gaitdyn"  # known before parsing, for an early stop
    with stop_on_signals():
        try:
            args = build_parser().parse_args(argv)
            return int(args._run(args) or 0)
        except (GaitdynError, OSError) as exc:
            print(f"{command}: error: {_one_line(exc)}", file=sys.stderr)
            return 2
        except KeyboardInterrupt as exc:
            stopped = isinstance(exc, Terminated)
            print(f"{command}: {'terminated' if stopped else 'interrupted'}", file=sys.stderr)
            return 128 + (signal.SIGTERM if stopped else signal.SIGINT)


if __name__ == "__main__":
    sys.exit(main())
