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


def _number(text: str, kind=float):
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be {'an integer' if kind is int else 'a number'}, "
                                         f"got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """A finite number above 0 (a mass, a height, a cutoff frequency)."""
    value = _number(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be a number above 0, got {text!r}")
    return value


def nonnegative_float(text: str) -> float:
    """A finite number of at least 0 (a duration that may be zero).

    Examples
    --------
    >>> nonnegative_float("0"), nonnegative_float("0.25")
    (0.0, 0.25)
    """
    value = _number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """An integer of at least 1 (a number of steps).

    Examples
    --------
    >>> positive_int("3")
    3
    """
    value = _number(text, int)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer of at least 1, got {text!r}")
    return value


def nonnegative_int(text: str) -> int:
    """An integer of at least 0 (a count that may be zero)."""
    value = _number(text, int)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer of at least 0, got {text!r}")
    return value


def port(text: str) -> int:
    """A TCP port, 0 (any free one) to 65535.

    Examples
    --------
    >>> port("8000")
    8000
    >>> port("70000")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a port from 0 (any free one) to 65535, got '70000'
    """
    value = _number(text, int)
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be a port from 0 (any free one) to 65535, got {text!r}")
    return value


def input_file(text: str) -> str:
    """The path of an existing file (not a folder), returned as given."""
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty: give a file path")
    if os.path.isdir(text):
        raise argparse.ArgumentTypeError(f"{text} is a folder, not a file")
    if not os.path.isfile(text):
        raise argparse.ArgumentTypeError(f"file {text} does not exist")
    return text


def output_file(text: str) -> str:
    """A file that can be written (see :func:`gaitdyn.io.check_output_file`), returned as given."""
    try:
        check_output_file(text)
    except OutputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def output_folder(text: str) -> str:
    """A folder that can be created or replaced (see :func:`gaitdyn.io.check_output_dir`), as given."""
    try:
        check_output_dir(text)
    except OutputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text
