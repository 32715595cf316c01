"""``gaitdyn demo``: the main job end to end on data gaitdyn makes itself.

1. a subject model (de Leva, 1.80 m, 72.6 kg, male) as URDF;
2. a synthetic walking trial of that subject (C3D with force plates, and its true moments);
3. ``gaitdyn moments`` on the C3D: moments, cycles, OpenSim files, plots, the 3-D replay;
4. the compass gait's periodic orbit (Goswami's walker on a 3 deg slope) and its replay;
5. a summary of where each output is.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.commands.model import format_table
from gaitdyn.io import atomic_write
from gaitdyn.models import body7


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("demo", help="run gaitdyn's main job on built-in data",
                       description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("-o", "--output", default="demo_output", help="folder for the outputs (default demo_output)")
    return p


def run(args) -> int:
    from gaitdyn.datasets import generate_trial, read_truth, recovery_errors, write_trial
    from gaitdyn.moments.outputs import write_outputs
    from gaitdyn.moments.pipeline import compute_moments
    from gaitdyn.viz import write_html

    start = time.perf_counter()
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    lines = []

    params = segment_parameters(1.80, 72.6, "male")
    urdf = out / "subject_body7.urdf"
    with atomic_write(urdf) as fh:
        fh.write(body7(params))
    print(format_table(params))
    lines.append(f"subject model (URDF)           {urdf}")

    print("\ngenerating a synthetic walking trial ...")
    trial = generate_trial(1.80, 72.6, "male")
    files = write_trial(trial, out / "trial")
    lines.append(f"synthetic trial (C3D)          {files['c3d']}")
    lines.append(f"its true joint moments         {files['truth']}")

    print("computing joint moments from the C3D (gaitdyn moments) ...")
    result = compute_moments(files["c3d"])
    paths = write_outputs(result, out / "moments")
    write_html(paths["trajectory"], out / "moments" / "replay.html")
    errors = recovery_errors(result, read_truth(files["truth"]))
    lines.append(f"joint moments (CSV)            {paths['moments']}")
    lines.append(f"gait-cycle curves (CSV)        {paths['cycles']}")
    lines.append(f"OpenSim files                  {paths['sto']}, {paths['ik']}, {paths['grf']}")
    lines.append(f"plots                          {paths['angles_png']}, {paths['moments_png']}, {paths['grf_png']}")
    lines.append(f"3-D replay of the trial        {out / 'moments' / 'replay.html'}")

    print("finding the compass gait's periodic orbit ...")
    lines += _passive(out)

    print("\n" + "\n".join(result.notes))
    print("recovered vs true moments, RMS error (% of peak): "
          + ", ".join(f"{k} {v:.1f}" for k, v in errors.items()))
    print(f"\ndone in {time.perf_counter() - start:.1f} s; outputs:")
    print("\n".join("  " + line for line in lines))
    return 0


def _passive(out: Path) -> list[str]:
    """Goswami's compass gait on a 3 deg slope: its fixed point, stability and a replay of 8 steps."""
    from gaitdyn.passive import compass_walker, find_gait
    from gaitdyn.passive.replay import walk
    from gaitdyn.viz import write_html

    gait = find_gait(compass_walker(), np.deg2rad(3.0))
    print(f"compass gait at 3 deg: period {gait.period:.4f} s, step length {gait.step_length:.4f} m, "
          f"|lambda|max {gait.spectral_radius:.3f} ({'stable' if gait.stable else 'unstable'})")
    traj = walk(gait, 8)
    folder = out / "passive"
    folder.mkdir(exist_ok=True)
    traj.save(folder / "compass_walk.npz")
    write_html(traj, folder / "compass_replay.html")
    return [f"compass gait trajectory        {folder / 'compass_walk.npz'}",
            f"3-D replay of the compass gait {folder / 'compass_replay.html'}"]
