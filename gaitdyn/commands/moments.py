"""``gaitdyn moments``: joint moments from a C3D trial, or from OpenSim coordinates and forces."""

from __future__ import annotations

import argparse
import sys

from gaitdyn.commands._args import input_file, nonnegative_float, output_folder, positive_float
from gaitdyn.errors import SubjectParameterError
from gaitdyn.io import OutputError
from gaitdyn.moments.outputs import write_outputs
from gaitdyn.moments.pipeline import MODELS, compute_moments, compute_moments_opensim


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "moments",
        help="net joint moments, reactions and plots from motion capture",
        description="Example: gaitdyn moments walk.c3d --height 1.80 --mass 72.6 -o results/  |  "
        "gaitdyn moments --ik ik.mot --grf grf.mot --urdf model.urdf --mass 72.6 -o results/",
    )
    p.add_argument("trial", nargs="?", type=input_file, help="C3D file (markers and force plates)")
    p.add_argument("--ik", type=input_file,
                   help="OpenSim coordinates (.mot) of a gaitdyn body7 model (with --grf, --urdf)")
    p.add_argument("--grf", type=input_file, help="OpenSim ground reactions (.mot)")
    p.add_argument("--urdf", type=input_file, help="the body7 URDF the --ik coordinates belong to")
    p.add_argument("--height", type=positive_float, help="stature in m (default: the file's PROCESSING:Height)")
    p.add_argument("--mass", type=positive_float,
                   help="body mass in kg (default: the file's, else estimated from the plates)")
    p.add_argument("--sex", default="male", help="male or female (default male)")
    p.add_argument("--table", default="de_leva", help="de_leva or dempster (default de_leva)")
    p.add_argument("--model", default="body7", help=f"{' or '.join(MODELS)} (default body7)")
    p.add_argument("--markers", help="marker-set preset (plug-in-gait, cgm2, winter) or a JSON map")
    p.add_argument("--side", default="both", help="right, left or both (default both)")
    p.add_argument("--cutoff", type=positive_float, default=6.0,
                   help="low-pass cutoff for markers and forces, Hz (default 6)")
    p.add_argument("--max-gap", type=nonnegative_float, default=0.1, help="longest marker gap to fill, s (default 0.1)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--replay", action="store_true", help="also write replay.html (3-D replay in the browser)")
    p.add_argument("-o", "--output", type=output_folder, required=True, help="output folder (created or replaced)")
    return p


def run(args) -> int:
    say = (lambda msg: print(msg, file=sys.stderr)) if sys.stderr.isatty() else (lambda msg: None)
    if args.ik or args.grf:
        if not (args.ik and args.grf and args.urdf and args.mass):
            raise SubjectParameterError("the OpenSim path needs --ik, --grf, --urdf and --mass")
        say("reading OpenSim files and running inverse dynamics ...")
        result = compute_moments_opensim(args.ik, args.grf, args.urdf, mass=args.mass)
    else:
        if not args.trial:
            raise SubjectParameterError("give a C3D trial, or --ik and --grf")
        say(f"reading {args.trial}, cleaning, kinematics, inverse dynamics ...")
        result = compute_moments(args.trial, height=args.height, mass=args.mass, sex=args.sex, table=args.table,
                                 model=args.model, markers=args.markers, side=args.side, cutoff=args.cutoff,
                                 max_gap=args.max_gap)
    say("writing outputs ...")
    try:
        paths = write_outputs(result, args.output, plots=not args.no_plots)
    except FileNotFoundError as exc:
        raise OutputError(f"cannot write {args.output}: {exc}") from exc
    if args.replay:
        from gaitdyn.viz import write_html

        write_html(paths["trajectory"], paths["trajectory"].with_name("replay.html"))
        paths["replay"] = paths["trajectory"].with_name("replay.html")
    for note in result.notes:
        print(note)
    for kind, path in paths.items():
        print(f"{kind:12s} {path}")
    return 0
