"""``gaitdyn replay``: a trajectory in the browser, as a self-contained HTML file or a live viewer."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from gaitdyn.errors import FileFormatError
from gaitdyn.io import check_output_file
from gaitdyn.trajectory import EXPECTED, Trajectory


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "replay",
        help="replay a trajectory in 3-D (meshcat): an HTML file, or a live viewer on 127.0.0.1",
        description="Draw a trajectory's model, ground, CoM and ground reaction forces with meshcat. "
        "Examples: gaitdyn replay results/ -o replay.html; gaitdyn replay walk.npz --serve",
    )
    p.add_argument("source", metavar="RESULT_DIR|TRAJECTORY",
                   help="a trajectory .npz, or a result folder holding trajectory.npz")
    p.add_argument("--model", metavar="URDF", help="draw this URDF instead of the one stored in the trajectory")
    p.add_argument("-o", "--output", metavar="HTML", help="write a self-contained HTML replay (no server needed)")
    p.add_argument("--serve", action="store_true",
                   help="serve a live viewer on 127.0.0.1 until Ctrl-C (SIGINT) or SIGTERM")
    p.add_argument("--port", default="0", metavar="PORT",
                   help="port of the live viewer, 0 to 65535 (default 0: a free one)")
    p.add_argument("--open", action="store_true", help="open the live viewer in the default browser")
    p.add_argument("--plain", action="store_true", help="draw the URDF's plain shapes, not human meshes")
    p.add_argument("--force-scale", type=float, metavar="M_PER_N",
                   help="GRF arrow length per newton (default: body weight draws 0.8 m)")
    p.add_argument("--title", help="the trial's name shown on the page (default: the result folder's or file's name)")
    return p


def resolve_trajectory(source: str) -> Path:
    """The trajectory file named by ``source`` (a ``.npz``, or a folder holding ``trajectory.npz``)."""
    path = Path(source)
    if path.is_dir():
        if not (path / "trajectory.npz").is_file():
            raise FileFormatError(f"folder {path} holds no trajectory.npz: give {EXPECTED}")
        return path / "trajectory.npz"
    if not path.is_file():
        raise FileFormatError(f"{path} does not exist: give {EXPECTED}")
    return path


def trial_name(source: str) -> str:
    """The name a replay shows: the result folder's name, or the trajectory file's stem.

    Examples
    --------
    >>> trial_name("runs/walk01/"), trial_name("runs/walk01/trajectory.npz"), trial_name("slope.npz")
    ('walk01', 'walk01', 'slope')
    """
    path = Path(source)
    if path.suffix == ".npz":
        return path.parent.name if path.stem == "trajectory" and path.parent.name else path.stem
    return path.resolve().name if path.name in ("", ".") else path.name


def run(args) -> int:
    from gaitdyn.viz.replay import check_port, serve, write_html
    from gaitdyn.viz.scene import build_scene

    if not args.output and not args.serve:
        print("gaitdyn replay: nothing to do: give -o replay.html and/or --serve", file=sys.stderr)
        return 2
    port = check_port(args.port) if args.serve else 0
    if args.output:
        check_output_file(args.output)
    trajectory = Trajectory.load(resolve_trajectory(args.source))
    scene = build_scene(trajectory, urdf=args.model, meshes="plain" if args.plain else "human",
                        force_scale=args.force_scale)
    title = args.title or trial_name(args.source)
    if args.output:
        write_html(scene, args.output, title=title)
        print(f"wrote replay to {args.output} ({scene.duration:.2f} s of motion)")
    if args.serve:
        serve(scene, port=port, open_browser=args.open, title=title,
              announce=lambda url: print(f"replay viewer at {url} (Ctrl-C to stop)", flush=True))
    return 0
