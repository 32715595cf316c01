"""The tutorials in notebooks/ (jupytext percent format) run from start to end."""

import os
import subprocess
import sys
from pathlib import Path

import jupytext
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.py"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path):
    nb = jupytext.read(path)
    assert any(c.cell_type == "markdown" for c in nb.cells), "a tutorial explains itself"
    code = "\n\n".join(c.source for c in nb.cells if c.cell_type == "code")
    script = tmp_path / path.name
    script.write_text(code)
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                       env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr[-3000:]
