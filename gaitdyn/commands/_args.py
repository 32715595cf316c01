"""Argument types shared by the subcommands: numbers in bounds, ports, input files, outputs.

Each is an ``argparse`` ``type=``: it returns the parsed value or raises
``argparse.ArgumentTypeError`` with a one-line message, which the CLI prints as
``gaitdyn CMD: error: argument --opt: MESSAGE`` with exit status 2. Numbers must be finite.

Examples
--------
>>> import argparse
>>> p = argparse.ArgumentParser()
>>> _ = p.add_argument("--mass", type=positive_float)
>>> p.parse_args(["--mass", "72.6"]).mass
72.6
>>> positive_float("0")
Traceback (most recent call last):
...
argparse.ArgumentTypeError: must be a number above 0, got '0'
"""

from __future__ import annotations

import argparse
import math
import os

from gaitdyn.errors import OutputError
from gaitdyn.io import check_output_dir, check_output_file


def _bounded(kind, low, high=None, *, above=False, words: str, doc: str):
    """An argument type: a finite ``kind`` from ``low`` (excluded when ``above``) to ``high``."""

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {'an integer' if kind is int else 'a number'}, "
                                             f"got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        if value < low or (above and value == low) or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"must be {words}, got {text!r}")
        return value

    parse.__doc__ = doc
    return parse


positive_float = _bounded(float, 0, above=True, words="a number above 0",
                          doc="A finite number above 0 (a mass, a height, a cutoff frequency).")
nonnegative_float = _bounded(float, 0, words="0 or more", doc="""A finite number of at least 0 (a duration, s).

    Examples
    --------
    >>> nonnegative_float("0"), nonnegative_float("0.25")
    (0.0, 0.25)
    """)
positive_int = _bounded(int, 1, words="an integer of at least 1", doc="An integer of at least 1 (a number of steps).")
nonnegative_int = _bounded(int, 0, words="an integer of at least 0", doc="An integer of at least 0 (a count).")
port = _bounded(int, 0, 65535, words="a port from 0 (any free one) to 65535", doc="""A TCP port (0: any free one).

    Examples
    --------
    >>> port("8000")
    8000
    >>> port("70000")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a port from 0 (any free one) to 65535, got '70000'
    """)


def input_file(text: str) -> str:
    """The path of an existing file (not a folder), returned as given."""
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty: give a file path")
    if os.path.isdir(text):
        raise argparse.ArgumentTypeError(f"{text} is a folder, not a file")
    if not os.path.isfile(text):
        raise argparse.ArgumentTypeError(f"file {text} does not exist")
    return text


def _output(check, doc: str):
    """An argument type that runs one of :mod:`gaitdyn.io`'s checks and returns the text as given."""

    def parse(text: str) -> str:
        try:
            check(text)
        except OutputError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return text

    parse.__doc__ = doc
    return parse


output_file = _output(check_output_file, "A file that can be written (see :func:`gaitdyn.io.check_output_file`).")
output_folder = _output(check_output_dir, "A folder that can be created or replaced "
                        "(see :func:`gaitdyn.io.check_output_dir`).")
