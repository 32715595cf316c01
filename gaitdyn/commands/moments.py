"""``gaitdyn moments``: joint moments from a motion-capture trial, or from OpenSim coordinates and forces."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from gaitdyn.commands._args import input_file, nonnegative_float, output_folder, positive_float
from gaitdyn.errors import SettingsError, SubjectParameterError
from gaitdyn.io import OutputError, output_dir
from gaitdyn.moments.options import LOAD_FILTERS, MODELS, MomentsOptions, read_settings

_DEFAULTS = {f.name: f.default for f in dataclasses.fields(MomentsOptions)}  # help text; numpy not imported
#: The MomentsOptions fields a command-line flag sets (the flag's argparse dest is the field's name).
OPTION_FLAGS = ("height", "mass", "sex", "table", "model", "markers", "side", "cutoff", "load_filter", "max_gap",
                "static", "grf", "loads")
#: Those that apply to the --ik/--grf/--urdf path (:func:`gaitdyn.moments.pipeline.compute_moments_opensim`).
OPENSIM_FLAGS = ("mass", "cutoff", "grf")


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "moments",
        help="net joint moments, reactions and plots from motion capture",
        description="Example: gaitdyn moments walk.c3d --height 1.80 --mass 72.6 -o results/  |  "
        "gaitdyn moments --settings results/settings.json -o again/  |  "
        "gaitdyn moments walk.trc --grf grf.mot --loads ExternalLoads.xml -o results/  |  "
        "gaitdyn moments walk.c3d --static standing.c3d -o results/  |  "
        "gaitdyn moments --ik ik.mot --grf grf.mot --urdf model.urdf --mass 72.6 -o results/. "
        "Marker maps (--markers FILE.json): see `gaitdyn markers --help`.",
    )
    p.add_argument("trial", nargs="?", type=input_file,
                   help="motion-capture file: C3D (markers and force plates) or TRC")
    p.add_argument("--settings", type=input_file,
                   help="a result's settings.json: rerun it (its input, unless a trial is given; "
                   "options given here override it)")
    p.add_argument("--ik", type=input_file,
                   help="OpenSim coordinates (.mot) of a gaitdyn body7 model (with --grf, --urdf)")
    p.add_argument("--grf", type=input_file,
                   help="OpenSim ground reactions (.mot/.sto, any rate): with a TRC trial, or with --ik")
    p.add_argument("--loads", type=input_file,
                   help="OpenSim ExternalLoads XML saying which --grf force acts on which foot "
                   "(default: the column names, e.g. ground_force_r_vx)")
    p.add_argument("--static", type=input_file,
                   help="standing trial (C3D or TRC) of the same session: landmarks of technical "
                   "clusters calibrated in it (Cappozzo 1995); its plates, when stood on, give the mass")
    p.add_argument("--urdf", type=input_file, help="the body7 URDF the --ik coordinates belong to")
    p.add_argument("--height", type=positive_float, help="stature in m (default: the file's PROCESSING:Height)")
    p.add_argument("--mass", type=positive_float,
                   help="body mass in kg (default: the file's, else estimated from the plates)")
    p.add_argument("--sex", help=f"male or female (default {_DEFAULTS['sex']})")
    p.add_argument("--table", help=f"de_leva or dempster (default {_DEFAULTS['table']})")
    p.add_argument("--model", help=f"{' or '.join(MODELS)} (default {_DEFAULTS['model']})")
    p.add_argument("--markers", help="marker-set preset (plug-in-gait, cgm2, davis, qualisys, opensim, clusters, isb, "
                   "winter) or a JSON map (format: gaitdyn markers --help; template: gaitdyn markers FILE -o map.json)")
    p.add_argument("--side", help=f"right, left or both (default {_DEFAULTS['side']})")
    p.add_argument("--cutoff", type=positive_float,
                   help=f"low-pass cutoff for markers and forces, Hz (default {_DEFAULTS['cutoff']:g})")
    p.add_argument("--load-filter", choices=LOAD_FILTERS,
                   help="joint: filter each joint's share of the ground reaction (the true moments low-passed); "
                   "wrench: filter the plates' wrench, so that the moments are the inverse dynamics of the written "
                   f"grf.mot and ik.mot (default {_DEFAULTS['load_filter']})")
    p.add_argument("--max-gap", type=nonnegative_float,
                   help=f"longest marker gap to fill, s (default {_DEFAULTS['max_gap']:g})")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--replay", action="store_true", help="also write replay.html (3-D replay in the browser)")
    p.add_argument("-o", "--output", type=output_folder, required=True, help="output folder (created or replaced)")
    return p


def options_from_args(args, base: MomentsOptions | None = None) -> MomentsOptions:
    """The :class:`MomentsOptions` of a command line: ``base`` (default ones) with the flags given."""
    given = {k: getattr(args, k) for k in OPTION_FLAGS if getattr(args, k) is not None}
    return dataclasses.replace(base or MomentsOptions(), **given)


def _compute(args, say):
    """The result the command line asks for."""
    from gaitdyn.moments.pipeline import compute_moments, compute_moments_opensim

    if args.ik or (args.grf and not args.trial):
        if not (args.ik and args.grf and args.urdf and args.mass):
            raise SubjectParameterError("the OpenSim path needs --ik, --grf, --urdf and --mass")
        idle = [f"--{k.replace('_', '-')}" for k in (*OPTION_FLAGS, "settings")
                if k not in OPENSIM_FLAGS and getattr(args, k) is not None]
        if idle:
            verb, it = ("does", "it") if len(idle) == 1 else ("do", "them")
            raise SettingsError(f"{', '.join(idle)} {verb} not apply to --ik/--grf/--urdf (the model, its coordinates "
                                f"and the forces are given): leave {it} out")
        say("reading OpenSim files and running inverse dynamics ...")
        return compute_moments_opensim(args.ik, args.grf, args.urdf, mass=args.mass, cutoff=args.cutoff)
    base, trial = None, args.trial
    if args.settings:
        settings = read_settings(args.settings)
        base, trial = settings.options, trial or settings.input
    if not trial:
        raise SubjectParameterError("give a trial (C3D or TRC), --settings, or --ik and --grf")
    say(f"reading {trial}, cleaning, kinematics, inverse dynamics ...")
    return compute_moments(trial, options=options_from_args(args, base))


def fill_folder(result, folder, *, plots: bool = True, replay: bool = False) -> dict[str, str]:
    """Write the result's data files, then (as asked) its plots and replay, into the existing ``folder``."""
    from gaitdyn.moments.outputs import write_files

    folder = Path(folder)
    written = write_files(result, folder)
    if plots:
        from gaitdyn.viz.moments_plots import plot_result

        written.update(plot_result(result, folder))
    if replay:
        from gaitdyn.viz import write_html

        write_html(folder / written["trajectory"], folder / "replay.html")
        written["replay"] = "replay.html"
    return written


def write_result(result, out, *, plots: bool = True, replay: bool = False, inputs=()) -> dict[str, Path]:
    """:func:`fill_folder` into the folder ``out``, created or replaced whole, or not at all.

    ``out`` is refused when it holds one of ``inputs`` (the files the run read) or the result's source.
    """
    out = Path(out)
    try:
        with output_dir(out, (*inputs, result.source)) as tmp:
            written = fill_folder(result, tmp, plots=plots, replay=replay)
    except FileNotFoundError as exc:
        raise OutputError(f"cannot write {out}: {exc}") from exc
    return {k: out / v for k, v in written.items()}


def run(args) -> int:
    say = (lambda msg: print(msg, file=sys.stderr)) if sys.stderr.isatty() else (lambda msg: None)
    result = _compute(args, say)
    say("writing outputs ...")
    inputs = (args.trial, args.settings, args.ik, args.grf, args.loads, args.static, args.urdf)
    paths = write_result(result, args.output, plots=not args.no_plots, replay=args.replay, inputs=inputs)
    for note in result.notes:
        print(note)
    for kind, path in paths.items():
        print(f"{kind:12s} {path}")
    return 0
