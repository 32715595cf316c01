"""The ``gaitdyn`` command: each subcommand is a thin layer over a library call.

Subcommands live in :mod:`gaitdyn.commands`, one module each, with ``add_parser(subparsers)`` and
``run(args) -> int``. What a user sees when a run fails is one line on stderr:

* a :class:`~gaitdyn.errors.GaitdynError`, an ``OSError`` or a usage error: exit status 2;
* SIGINT (Ctrl-C): exit status 130; SIGTERM (``kill``, a supervisor stopping the job): 143.

Signals are installed explicitly for every command (:func:`gaitdyn.stopping.stop_on_signals`): a job started in the
background by a non-interactive shell (``cmd &``, ``nohup``) inherits SIGINT as ignored, and Python's
default leaves SIGTERM killing the process without unwinding. Either signal raises
:class:`KeyboardInterrupt` in the main thread, so outputs under construction are removed
(:mod:`gaitdyn.io`) and servers close before the command exits.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import signal
import sys

from gaitdyn import __version__
from gaitdyn.errors import GaitdynError
from gaitdyn.stopping import Terminated, stop_on_signals

#: Subcommand -> one-line help, in the order ``gaitdyn --help`` lists them. Each is the module
#: ``gaitdyn.commands.<name>``, imported only when its command is parsed (``gaitdyn --help`` stays fast).
COMMANDS = {
    "model": "build a subject-specific URDF from height, mass and sex",
    "moments": "net joint moments, reactions and plots from motion capture",
    "markers": "list a file's marker labels, the matching marker-set preset, and write a map template",
    "passive": "passive dynamic walking: periodic gait, stability, slope sweep",
    "simulate": "walking by optimal control: track Winter's stride or predict (min effort)",
    "replay": "replay a trajectory in 3-D (meshcat): an HTML file, or a live viewer on 127.0.0.1",
    "demo": "run gaitdyn's main job on built-in data",
    "batch": "joint moments of many trials in parallel (Dask): per-trial results and group tables",
}


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (with a pointer to ``--help``), exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


class _LazySubcommands(argparse._SubParsersAction):
    """Subparsers listed by name and help; the chosen one's module is imported and its parser built on use."""

    def __call__(self, parser, namespace, values, option_string=None):
        name = values[0]
        if name in COMMANDS and not self._name_parser_map[name].get_default("_run"):
            del self._name_parser_map[name]
            self._choices_actions = [a for a in self._choices_actions if a.dest != name]
            module = importlib.import_module(f"gaitdyn.commands.{name}")
            module.add_parser(self).set_defaults(_run=module.run)
        super().__call__(parser, namespace, values, option_string)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser: every subcommand listed, each built in full only when it is parsed.

    Examples
    --------
    >>> args = build_parser().parse_args(["model", "--height", "1.8", "--mass", "70"])
    >>> args.command, args.height
    ('model', 1.8)
    """
    parser = _Parser(prog="gaitdyn", description="Dynamics of human walking.")
    parser.register("action", "parsers", _LazySubcommands)
    parser.add_argument("--version", action="version", version=f"gaitdyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        sub.add_parser(name, help=help_text)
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


def console() -> int:
    """The ``gaitdyn`` console script: :func:`main`, then Python's garbage collector frozen for the exit.

    The interpreter's final collections over the modules a command loaded (Pinocchio, SciPy,
    matplotlib) took about 0.3 s of each run: ``gaitdyn moments`` on the demo trial took 2.5-2.6 s
    whole process instead of 2.8-2.9 (three runs each way, alternated). Frozen (:func:`gc.freeze`), they are
    skipped; every output is written and closed by then. Tests call :func:`main` in-process.
    """
    status = main()
    gc.freeze()
    return status


if __name__ == "__main__":
    sys.exit(console())
