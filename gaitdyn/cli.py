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

#: Subcommand modules in gaitdyn.commands, in the order ``gaitdyn --help`` lists them.
COMMANDS = ("model", "moments", "markers", "passive", "replay", "demo")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(prog="gaitdyn", description="Dynamics of human walking.")
    parser.add_argument("--version", action="version", version=f"gaitdyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"gaitdyn.commands.{name}")
        module.add_parser(sub).set_defaults(_run=module.run)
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
