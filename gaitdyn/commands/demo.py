"""``gaitdyn demo``: the main job end to end on data gaitdyn makes itself."""

from __future__ import annotations

import argparse
from pathlib import Path

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.commands.model import format_table
from gaitdyn.io import atomic_write
from gaitdyn.models import body7


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("demo", help="run gaitdyn's main job on built-in data")
    p.add_argument("-o", "--output", default="demo_output", help="folder for the outputs (default demo_output)")
    return p


def run(args) -> int:
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    params = segment_parameters(1.80, 72.6, "male")
    urdf = out / "subject_body7.urdf"
    with atomic_write(urdf) as fh:
        fh.write(body7(params))
    print(format_table(params))
    print(f"\nsubject model (URDF): {urdf}")
    return 0
