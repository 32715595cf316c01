"""The published anthropometric tables, read from the package's CSV files.

The CSV files in ``gaitdyn/anthropometry/tables/`` carry their citation in ``#`` header lines:

- ``de_leva_1996.csv``: de Leva P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia
  parameters. J Biomech 29(9):1223-1230, Table 4 (male and female).
- ``dempster_winter_2009.csv``: Winter D.A. (2009) Biomechanics and Motor Control of Human
  Movement, 4th ed., Table 4.1 (Dempster's data).
- ``winter_2009_lengths.csv``: Winter (2009) Fig. 4.1, segment lengths as fractions of height.
"""

from __future__ import annotations

import csv
from functools import cache
from importlib import resources


def _read(name: str) -> list[dict[str, str]]:
    text = resources.files("gaitdyn.anthropometry").joinpath("tables", name).read_text()
    lines = [line for line in text.splitlines() if line and not line.startswith("#")]
    return list(csv.DictReader(lines))


@cache
def de_leva_rows() -> tuple[dict[str, str], ...]:
    """Rows of de Leva (1996) Table 4, as strings (columns as in the CSV header)."""
    return tuple(_read("de_leva_1996.csv"))


@cache
def dempster_rows() -> dict[str, dict[str, str]]:
    """Rows of Winter (2009) Table 4.1 (Dempster), keyed by segment name."""
    return {row["segment"]: row for row in _read("dempster_winter_2009.csv")}


@cache
def winter_length_fractions() -> dict[str, float]:
    """Winter (2009) Fig. 4.1: segment lengths and landmark heights as fractions of height."""
    return {row["name"]: float(row["fraction_of_H"]) for row in _read("winter_2009_lengths.csv")}


def de_leva_row(origin: str, other: str) -> dict[str, str]:
    """The de Leva row of the segment between two endpoint codes (for example ``HJC``, ``KJC``).

    Rows are picked by endpoints, not by name, since the table gives alternative endpoint
    definitions of several segments.
    """
    for row in de_leva_rows():
        if row["origin"] == origin and row["other"] == other:
            return row
    raise KeyError(f"de Leva (1996) Table 4 has no segment {origin}-{other}")
