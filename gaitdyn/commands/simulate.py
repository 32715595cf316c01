"""``gaitdyn simulate``: a tracking or predictive body7 gait by optimal control, with its outputs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from gaitdyn.errors import ModelError

EXAMPLE = ("Examples: gaitdyn simulate --height 1.80 --mass 72.6 --sex male --speed 1.3 --track winter -o walk; "
           "gaitdyn simulate --height 1.80 --mass 72.6 --sex male --speed 1.0 -o predicted")


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("simulate", help="walking by optimal control: track Winter's stride or predict (min effort)",
                       description="Solve a periodic body7 gait by direct collocation (CasADi, IPOPT) and write "
                       "the trajectory, joint torques, per-foot GRF and CoP, plots and a replay; the solution is "
                       "checked with Pinocchio (RNEA at the nodes, an ABA forward simulation over 0.2 s), on the "
                       "console and in summary.json, with a warning when ABA leaves it by more than 1 deg. " + EXAMPLE)
    p.add_argument("--height", type=float, required=True, help="body height, m")
    p.add_argument("--mass", type=float, required=True, help="body mass, kg")
    p.add_argument("--sex", choices=("male", "female"), required=True)
    p.add_argument("--speed", type=float, required=True, help="average walking speed, m/s")
    p.add_argument("--track", help="'winter' (Winter 2009 Table A.1) or a CSV of one stride from heel strike with "
                   "columns percent,hip_flexion_deg,knee_flexion_deg,ankle_dorsiflexion_deg[,trunk_deg] "
                   "(needs --stride-time); without --track: the predictive, minimum-effort gait")
    p.add_argument("--stride-time", type=float, help="target stride time, s (tracking; default scaled from Winter)")
    p.add_argument("--nodes", type=int, help="collocation nodes per half stride (default: tracking 160, solved "
                   "first on 40 nodes; predictive 100, solved first on 40 and 80)")
    p.add_argument("--strides", type=int, default=2, help="strides written to the trajectory (default 2)")
    p.add_argument("-o", "--output", required=True, help="output folder (created or replaced)")
    return p


def _reference(track: str, stride_time):
    from gaitdyn.optimal.tracking import default_winter_path, read_reference_csv, winter_reference

    if track.lower() == "winter":
        path = default_winter_path()
        if not path.is_file():
            raise ModelError(f"Winter's Table A.1 is not at {path}: set GAITDYN_WINTER to its path")
        return winter_reference(path)
    if stride_time is None:
        raise ModelError(f"--track {track}: a CSV reference has no timing; give --stride-time")
    return read_reference_csv(track, stride_time)


def run(args) -> int:
    from gaitdyn.anthropometry import segment_parameters
    from gaitdyn.io import output_dir
    from gaitdyn.optimal.figures import gait_figures
    from gaitdyn.optimal.outputs import write_solution
    from gaitdyn.optimal.verify import consistency
    from gaitdyn.viz import write_html
    from gaitdyn.viz.solution_plots import plot_solution

    if args.strides < 1 or (args.nodes is not None and args.nodes < 10):
        raise ModelError(f"--strides must be >= 1 and --nodes >= 10, got {args.strides}, {args.nodes}")
    params = segment_parameters(args.height, args.mass, args.sex)
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise ModelError(f"-o {out} is a file, not a folder")
    nodes = {} if args.nodes is None else {"n_nodes": args.nodes}  # else each problem's default
    if args.track:
        from gaitdyn.optimal.tracking import solve_tracking

        reference = _reference(args.track, args.stride_time)
        sol = solve_tracking(params, args.speed, reference=reference, stride_time=args.stride_time, verbose=True,
                             **nodes)
    else:
        from gaitdyn.optimal.predictive import solve_predictive

        reference = None
        sol = solve_predictive(params, args.speed, verbose=True, **nodes)
    figs = gait_figures(sol, reference)
    check = consistency(sol)
    with output_dir(out) as tmp:
        paths = write_solution(sol, tmp, n_strides=args.strides, figures=figs, consistency=check)
        paths += plot_solution(sol, figs, tmp)
        write_html(tmp / "trajectory.npz", tmp / "replay.html")
        paths.append(tmp / "replay.html")
    print(f"{sol.kind} gait: {solve_summary(sol)}; stride {sol.stride_length:.3f} m in {sol.stride_time:.3f} s; "
          f"stance {figs['stance_percent']:.1f} %")
    print(consistency_line(check))
    if not check["consistent"]:
        print(f"warning: {inconsistency_warning(check)}", file=sys.stderr)
    print(f"wrote {', '.join(sorted(p.name for p in paths))} to {out}")
    return 0


def consistency_line(check: dict) -> str:
    """The console's line of :func:`gaitdyn.optimal.verify.consistency`.

    Examples
    --------
    >>> consistency_line({"rnea_torque_max_abs_Nm": 2e-13, "aba_max_angle_error_deg": 0.61, "aba_seconds": 0.2})
    'dynamic consistency (Pinocchio): RNEA reproduces the torques to 2e-13 N m; ABA, driven by them, follows the \
angles within 0.61 deg over 0.2 s'
    """
    return (f"dynamic consistency (Pinocchio): RNEA reproduces the torques to "
            f"{check['rnea_torque_max_abs_Nm']:.2g} N m; ABA, driven by them, follows the angles within "
            f"{check['aba_max_angle_error_deg']:.2f} deg over {check['aba_seconds']:g} s")


def inconsistency_warning(check: dict) -> str:
    """What a solution that fails a check of :func:`gaitdyn.optimal.verify.consistency` means, and what to do.

    Examples
    --------
    >>> check = {"rnea_torque_max_abs_Nm": 1e-13, "rnea_root_max_abs": 1e-9, "aba_max_angle_error_deg": 16.48,
    ...          "aba_seconds": 0.2}
    >>> inconsistency_warning(check)[:85]
    'the forward simulation leaves the solution by 16.5 deg within 0.2 s (more than 1 deg)'
    >>> inconsistency_warning({**check, "rnea_root_max_abs": 0.02})[:69]
    "RNEA at the nodes is 0.02 off the solution's torques or a free pelvis"
    """
    from gaitdyn.optimal.verify import ABA_TOLERANCE_DEG, RNEA_TOLERANCE

    rnea = max(check["rnea_torque_max_abs_Nm"], check["rnea_root_max_abs"])
    if rnea > RNEA_TOLERANCE:
        return (f"RNEA at the nodes is {rnea:.2g} off the solution's torques or a free pelvis (more than "
                f"{RNEA_TOLERANCE:g}): the solution does not satisfy its own equations of motion; do not use it")
    return (f"the forward simulation leaves the solution by {check['aba_max_angle_error_deg']:.1f} deg within "
            f"{check['aba_seconds']:g} s (more than {ABA_TOLERANCE_DEG:g} deg): the collocation mesh does not resolve "
            "this gait's dynamics, and its torques and forces are those of the discretised problem; solve on more "
            "--nodes")


def solve_summary(sol) -> str:
    """IPOPT's status, iterations, meshes and seconds of a solution, every solve that led to it.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> sol = SimpleNamespace(stats={"status": "Solve_Succeeded", "iterations": 80, "solve_time_s": 5.2,
    ...                              "coarse": {"n_nodes": 40, "iterations": 635, "solve_time_s": 20.4}},
    ...                       problem=SimpleNamespace(n_nodes=80))
    >>> solve_summary(sol)
    'Solve_Succeeded in 635 + 80 iterations on 40 and 80 nodes, 25.6 s'
    >>> sol.stats["coarse"] = {"n_nodes": 40, "iterations": 25, "solve_time_s": 1.0, "speed": 1.1,
    ...                        "coarse": {"n_nodes": 40, "iterations": 635, "solve_time_s": 20.4, "speed": 1.3}}
    >>> solve_summary(sol)
    'Solve_Succeeded in 635 + 25 + 80 iterations on 40 and 80 nodes, 26.6 s (speed continued from 1.3 m/s)'
    >>> sol.stats = {"status": "Solve_Succeeded", "iterations": 40, "solve_time_s": 8.0,
    ...              "coarse": {**sol.stats, "n_nodes": 80}}
    >>> sol.problem.n_nodes = 100
    >>> solve_summary(sol)
    'Solve_Succeeded in 635 + 25 + 80 + 40 iterations on 40, 80 and 100 nodes, 34.6 s (speed continued from 1.3 m/s)'
    """
    from gaitdyn.optimal.solving import solve_chain

    chain = solve_chain(sol.stats)
    meshes = [*dict.fromkeys([s["n_nodes"] for s in chain[:-1]] + [sol.problem.n_nodes])]
    nodes = " and ".join(filter(None, [", ".join(map(str, meshes[:-1])), str(meshes[-1])]))
    text = (f"{sol.stats['status']} in {' + '.join(str(s['iterations']) for s in chain)} iterations on "
            f"{nodes} nodes, {sum(s['solve_time_s'] for s in chain):.1f} s")
    speeds = [*dict.fromkeys(s["speed"] for s in chain if "speed" in s)]
    return text + (f" (speed continued from {speeds[0]:g} m/s)" if len(speeds) > 1 else "")
