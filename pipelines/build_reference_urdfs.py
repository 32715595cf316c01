"""Write the reference URDFs into ``urdf/`` (run after changing a builder or a table).

Usage: ``python pipelines/build_reference_urdfs.py [OUT_DIR]``
"""

import sys
from pathlib import Path

from gaitdyn.io import atomic_write
from gaitdyn.models.reference import reference_urdfs


def main(out_dir: str | None = None) -> None:
    out = Path(out_dir) if out_dir else Path(__file__).resolve().parents[1] / "urdf"
    out.mkdir(exist_ok=True)
    for name, text in reference_urdfs().items():
        with atomic_write(out / name) as fh:
            fh.write(text)
        print(f"wrote {out / name}")


if __name__ == "__main__":
    main(*sys.argv[1:])
