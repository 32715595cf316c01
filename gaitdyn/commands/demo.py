"""``gaitdyn demo``: the main job end to end on data gaitdyn makes itself.

1. a subject model (de Leva, 1.80 m, 72.6 kg, male) as URDF;
2. a synthetic walking trial of that subject (its optimal-control gait recorded as a C3D with force
   plates, and its true moments; see :mod:`gaitdyn.datasets.synthetic`);
3. ``gaitdyn moments`` on the C3D: moments, cycles, OpenSim files, plots, the 3-D replay;
4. the compass gait's periodic orbit (Goswami's walker on a 3 deg slope) and its replay;
5. a summary of where each output is.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from gaitdyn.commands.model import format_table
from gaitdyn.commands.moments import fill_folder
from gaitdyn.io import output_dir


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("demo", help="run gaitdyn's main job on built-in data",
                       description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("-o", "--output", default="demo_output",
                   help="output folder, created or replaced whole as for gaitdyn moments (default demo_output)")
    return p


def run(args) -> int:
    start = time.perf_counter()
    out = Path(args.output)
    with output_dir(out) as tmp:
        lines, result, errors = _subject_and_moments(tmp, out)
        print("finding the compass gait's periodic orbit ...")
        lines += _passive(tmp)
    print("\n" + "\n".join(result.notes))
    print("recovered vs true moments, RMS error (% of peak): "
          + ", ".join(f"{k} {v:.1f}" for k, v in errors.items()))
    print(f"\ndone in {time.perf_counter() - start:.1f} s; outputs in {out}:")
    print("\n".join("  " + line for line in lines))
    return 0


def _subject_and_moments(folder: Path, final: Path):
    """Steps 1-3 into ``folder`` (that becomes ``final``): the subject's URDF, the synthetic trial and its
    moments; the lines of the summary (paths relative to the folder), the result and its recovery errors."""
    from gaitdyn.datasets import generate_trial, read_truth, recovery_errors, write_trial
    from gaitdyn.models.person import Subject
    from gaitdyn.moments.pipeline import compute_moments

    subject = Subject(1.80, 72.6, "male")
    subject.model("body7").save(folder / "subject_body7.urdf")
    print(format_table(subject.parameters))
    lines = ["subject model (URDF)           subject_body7.urdf"]

    print("\ngenerating a synthetic walking trial ...")
    trial = generate_trial(subject.height, subject.mass, subject.sex)
    files = write_trial(trial, folder / "trial")
    lines.append(f"synthetic trial (C3D)          {files['c3d'].relative_to(folder)}")
    lines.append(f"its true joint moments         {files['truth'].relative_to(folder)}")

    print("computing joint moments from the C3D (gaitdyn moments) ...")
    result = compute_moments(files["c3d"])
    result.source = final.resolve() / files["c3d"].relative_to(folder)  # where the trial will be, for settings.json
    (folder / "moments").mkdir()
    written = fill_folder(result, folder / "moments", plots=True, replay=True)
    errors = recovery_errors(result, read_truth(files["truth"]))
    where = {k: f"moments/{v}" for k, v in written.items()}
    lines.append(f"joint moments (CSV)            {where['moments']}")
    lines.append(f"gait-cycle curves (CSV)        {where['cycles']}")
    lines.append(f"OpenSim files                  {where['sto']}, {where['ik']}, {where['grf']}")
    lines.append(f"plots                          {where['angles_png']}, {where['moments_png']}, {where['grf_png']}")
    lines.append(f"3-D replay of the trial        {where['replay']}")
    lines.append(f"settings (rerun with --settings) {where['settings']}")
    return lines, result, errors


def _passive(out: Path) -> list[str]:
    """Goswami's compass gait on a 3 deg slope: its fixed point, stability and a replay of 8 steps."""
    from gaitdyn.passive import compass_walker, find_gait
    from gaitdyn.passive.replay import walk
    from gaitdyn.viz import write_html

    gait = find_gait(compass_walker(), math.radians(3.0))
    print(f"compass gait at 3 deg: period {gait.period:.4f} s, step length {gait.step_length:.4f} m, "
          f"|lambda|max {gait.spectral_radius:.3f} ({'stable' if gait.stable else 'unstable'})")
    traj = walk(gait, 8)
    folder = out / "passive"
    folder.mkdir()
    traj.save(folder / "compass_walk.npz")
    write_html(traj, folder / "compass_replay.html")
    return ["compass gait trajectory        passive/compass_walk.npz",
            "3-D replay of the compass gait passive/compass_replay.html"]
