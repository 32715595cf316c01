"""``gaitdyn model``: a subject-specific URDF and its segment table."""

from __future__ import annotations

import argparse
import json

from gaitdyn.anthropometry import HEIGHT_RANGE, MASS_RANGE, SEXES, TABLES, segment_parameters
from gaitdyn.commands._args import output_file, positive_float
from gaitdyn.errors import SubjectParameterError
from gaitdyn.io import atomic_write, check_output_file
from gaitdyn.models import SUBJECT_MODELS


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "model",
        help="build a subject-specific URDF from height, mass and sex",
        description="Scale an anthropometric table to a subject and write the model as URDF. "
        "Example: gaitdyn model --height 1.80 --mass 72.6 --sex male --model body7 -o subject.urdf",
    )
    p.add_argument("--height", type=positive_float, required=True,
                   help=f"stature in m ({HEIGHT_RANGE[0]}-{HEIGHT_RANGE[1]})")
    p.add_argument("--mass", type=positive_float, required=True,
                   help=f"body mass in kg ({MASS_RANGE[0]:g}-{MASS_RANGE[1]:g})")
    p.add_argument("--sex", default="male", help=f"{' or '.join(SEXES)} (default male)")
    p.add_argument("--table", default="de_leva", help=f"{' or '.join(TABLES)} (default de_leva)")
    p.add_argument("--model", default="body7", help=f"{', '.join(SUBJECT_MODELS)} (default body7)")
    p.add_argument("-o", "--output", type=output_file, default="subject.urdf",
                   help="URDF file to write (default subject.urdf)")
    p.add_argument("--json", action="store_true", help="print the segment table as JSON")
    return p


def format_table(params) -> str:
    """The segment table as aligned text (mass kg, length m, CoM m from proximal, Izz kg m^2)."""
    lines = [
        f"{params.table} table, {params.sex}, height {params.height:.3f} m, mass {params.mass:.1f} kg",
        f"{'segment':8s} {'mass kg':>9s} {'% body':>7s} {'length m':>9s} {'CoM m':>8s} {'Izz kg m2':>10s}",
    ]
    for name, s in params.segments.items():
        lines.append(f"{name:8s} {s.mass:9.3f} {100 * s.mass / params.mass:7.2f} {s.length:9.4f} "
                     f"{s.com:8.4f} {s.izz:10.5f}")
    lines.append("CoM measured from the proximal joint (HAT: from mid-hip up; foot: from the heel); "
                 "Izz about the medio-lateral axis through the CoM.")
    return "\n".join(lines)


def run(args) -> int:
    if args.model not in SUBJECT_MODELS:
        raise SubjectParameterError(f"model must be one of {', '.join(SUBJECT_MODELS)}, got {args.model!r}")
    params = segment_parameters(args.height, args.mass, args.sex, args.table)
    if args.output:
        check_output_file(args.output)
    xml = SUBJECT_MODELS[args.model](params)
    if args.output:
        with atomic_write(args.output) as fh:
            fh.write(xml)
    if args.json:
        print(json.dumps(params.to_dict(), indent=2))
    else:
        print(format_table(params))
        if args.output:
            print(f"wrote {args.model} URDF to {args.output}")
    return 0
