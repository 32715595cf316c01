"""The ``gaitdyn`` command: each subcommand is a thin layer over a library call.

Subcommands live in :mod:`gaitdyn.commands`, one module each, with ``add_parser(subparsers)`` and
``run(args) -> int``. A :class:`~gaitdyn.errors.GaitdynError` becomes one line on stderr and exit
status 2; argparse's own usage errors exit 2 as well.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from gaitdyn import __version__
from gaitdyn.errors import GaitdynError

#: Subcommand -> one-line help, in the order ``gaitdyn --help`` lists them. Each is the module
#: ``gaitdyn.commands.<name>``, imported only when its command is parsed (``gaitdyn --help`` stays fast).
COMMANDS = {
    "model": "build a subject-specific URDF from height, mass and sex",
    "moments": "net joint moments, reactions and plots from motion capture",
    "passive": "passive dynamic walking: periodic gait, stability, slope sweep",
    "replay": "replay a trajectory in 3-D (meshcat): an HTML file, or a live viewer on 127.0.0.1",
    "demo": "run gaitdyn's main job on built-in data",
    "batch": "joint moments of many trials in parallel (Dask): per-trial results and group tables",
}


class _LazySubcommands(argparse._SubParsersAction):
    """Subparsers listed by name and help; the chosen one's module is imported and its parser built on use."""

    def __call__(self, parser, namespace, values, option_string=None):
        name = values[0]
        if name in COMMANDS and not self._name_parser_map[name].get_default("_run"):
            del self._name_parser_map[name]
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
    parser = argparse.ArgumentParser(prog="gaitdyn", description="Dynamics of human walking.")
    parser.register("action", "parsers", _LazySubcommands)
    parser.add_argument("--version", action="version", version=f"gaitdyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_text in COMMANDS.items():
        sub.add_parser(name, help=help_text)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``gaitdyn`` console script; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except GaitdynError as exc:
        print(f"gaitdyn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"gaitdyn {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
