"""The import-linter contracts that ``make test`` checks do bite: on a copy of the package with
imports against them, each is reported broken (a contract that matched no module would stay kept)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINT = Path(sys.executable).with_name("lint-imports")


def _lint(tree: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(tree)}  # the copy, not the installed package
    return subprocess.run([str(LINT)], cwd=tree, env=env, capture_output=True, text=True, timeout=120)


def test_each_contract_reports_an_import_that_breaks_it(tmp_path):
    shutil.copytree(ROOT / "gaitdyn", tmp_path / "gaitdyn", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    clean = _lint(tmp_path)
    assert clean.returncode == 0 and "Contracts: 5 kept, 0 broken" in clean.stdout, clean.stdout
    with open(tmp_path / "gaitdyn" / "moments" / "stances.py", "a") as fh:  # a lower layer importing a higher one
        fh.write("\n\ndef _probe():\n    import gaitdyn.batch  # noqa: F401\n")
    with open(tmp_path / "gaitdyn" / "processing" / "runs.py", "a") as fh:  # computation drawing and optimising
        fh.write("\nimport matplotlib  # noqa: F401,E402\nimport casadi  # noqa: F401,E402\n")
    with open(tmp_path / "gaitdyn" / "mocap" / "events.py", "a") as fh:  # a reader needing the batch's Parquet
        fh.write("\n\ndef _table():\n    import pyarrow  # noqa: F401\n")
    with open(tmp_path / "gaitdyn" / "optimal" / "lagrangian.py", "a") as fh:  # the Hessian needing a problem
        fh.write("\n\ndef _probe():\n    import gaitdyn.optimal.tracking  # noqa: F401\n")
    broken = _lint(tmp_path)
    out = " ".join(broken.stdout.split())  # import-linter wraps long contract names
    assert broken.returncode != 0 and "Contracts: 0 kept, 5 broken" in out, out
    for name in ("Layers: each gaitdyn package imports only the packages listed below it",
                 "Computation never draws: nothing below viz imports matplotlib or gaitdyn.viz",
                 "The batch engine stays in gaitdyn.batch: nothing below it imports dask, distributed or pyarrow",
                 "Inverse dynamics from motion capture needs no optimiser or viewer: moments and below import no "
                 "casadi or meshcat",
                 "Optimal control in layers: the problems over the collocation over its dynamics, contact and Hessian"):
        assert f"{name} BROKEN" in out
    assert "gaitdyn.moments.stances -> gaitdyn.batch" in out
    assert "gaitdyn.processing.runs -> casadi" in out and "gaitdyn.mocap.events -> pyarrow" in out
    assert "gaitdyn.optimal.lagrangian -> gaitdyn.optimal.tracking" in out
