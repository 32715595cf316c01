"""Write the seed paper's Fig. 7, 9, 12 and 13 from a real trial, as PNGs.

Usage::

    python pipelines/seed_figures.py [TRIAL.c3d] [OUTDIR]

Defaults: the Vicon CGM2.4 sample in ``../shared/data/c3d`` and ``out/seed_figures``. Prints the
figures' key numbers (thigh correlation, body5 tracking, ankle-moment error).
"""

from __future__ import annotations

import sys
from pathlib import Path

from gaitdyn.active.figures import seed_figure_data, write_seed_figures

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_TRIAL = ROOT.parent / "shared" / "data" / "c3d" / "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    trial = Path(argv[0]) if argv else DEFAULT_TRIAL
    outdir = Path(argv[1]) if len(argv) > 1 else ROOT / "out" / "seed_figures"
    data = seed_figure_data(trial)
    for p in write_seed_figures(data, outdir):
        print(p)
    f9, f13 = data["fig09"], data["fig13"]
    print(f"{data['side']} cycle {data['cycle'][0]:.3f}-{data['cycle'][1]:.3f} s; thighs r = {f9['r']:.3f}; "
          f"body5 closed-loop RMS {f9['rms_deg']:.2e} deg; ankle-moment error {f13['error']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
