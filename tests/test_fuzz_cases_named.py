"""The wrong-number cases of issue 17, one test each: every one is refused with exit 2 and one line.

Before the readers validated their inputs, each of these ran to exit 0 with absurd results
(a plate origin of 1e30 gave moments of 1e28 N·m/kg; degrees read as radians gave 849 N·m/kg; one
cell of 1e300 made half of ``moments.csv`` non-finite; a foot's missing force columns left it
silently unloaded; a negative link mass gave moments of 1e234). The fuzz suite
(``tests/test_fuzz.py``) covers them among hundreds of others; these name them.
"""

from __future__ import annotations

import re
import struct

import pytest
from conftest import shared_path
from fuzz_cases import _records

from gaitdyn.cli import main

VICON = "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"


def _refused(argv, capsys, *words) -> str:
    """Run the CLI: exit 2, one line on stderr naming every word, no output folder."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    for word in words:
        assert word in err[0], err[0]
    return err[0]


def _opensim(tmp_path, files, **changed):
    for name, text in {**files, **changed}.items():
        (tmp_path / name).write_text(text)
    return ["moments", "--ik", str(tmp_path / "ik.mot"), "--grf", str(tmp_path / "grf.mot"), "--urdf",
            str(tmp_path / "model.urdf"), "--mass", "77.6", "--no-plots", "-o", str(tmp_path / "out")]


def test_plate_origin_1e30_is_refused(tmp_path, capsys):
    content = bytearray(shared_path("data", "c3d", VICON).read_bytes())
    start, endian, params = _records(bytes(content))
    rec = params[("FORCE_PLATFORM", "ORIGIN")]
    n = 1
    for d in rec.dims:
        n *= d
    for i in range(n):  # every plate's origin, the loaded one among them
        content[start + rec.data + 4 * i:start + rec.data + 4 * i + 4] = struct.pack(endian + "f", 1e30)
    path = tmp_path / "origin.c3d"
    path.write_bytes(bytes(content))
    _refused(["moments", str(path), "--mass", "77.6", "--height", "1.70", "--no-plots", "-o", str(tmp_path / "out")],
             capsys, "FORCE_PLATFORM:ORIGIN", "plate")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("header", ["inDegrees=no", None])
def test_in_degrees_wrong_or_missing_is_refused(tmp_path, capsys, opensim_inputs, header):
    ik = opensim_inputs["ik.mot"]
    assert "inDegrees=yes" in ik
    ik = ik.replace("inDegrees=yes\n", "" if header is None else header + "\n")
    _refused(_opensim(tmp_path, opensim_inputs, **{"ik.mot": ik}), capsys, "ik.mot", "inDegrees")
    assert not (tmp_path / "out").exists()


def test_a_1e300_cell_is_refused(tmp_path, capsys, opensim_inputs):
    lines = opensim_inputs["ik.mot"].splitlines()
    row = lines.index("endheader") + 12
    cells = lines[row].split("\t")
    cells[3] = "1e300"  # pelvis_ty
    lines[row] = "\t".join(cells)
    line = _refused(_opensim(tmp_path, opensim_inputs, **{"ik.mot": "\n".join(lines) + "\n"}), capsys,
                    "ik.mot", "pelvis_ty", "row 11")
    assert "1e+300" in line


@pytest.mark.parametrize("foot", ["r", "1_l"])
def test_missing_force_columns_are_refused(tmp_path, capsys, opensim_inputs, foot):
    lines = opensim_inputs["grf.mot"].splitlines()
    at = lines.index("endheader") + 1
    names = lines[at].split("\t")
    keep = [j for j, c in enumerate(names) if not c.startswith(f"{foot}_ground")]
    assert len(keep) == len(names) - 9
    grf = lines[:at] + ["\t".join(r.split("\t")[j] for j in keep) for r in lines[at:]]
    grf = [f"nColumns={len(keep)}" if ln.startswith("nColumns=") else ln for ln in grf]
    _refused(_opensim(tmp_path, opensim_inputs, **{"grf.mot": "\n".join(grf) + "\n"}), capsys, "grf.mot",
             "Right" if foot == "r" else "Left")


@pytest.mark.parametrize("mass", ["-1", "nan"])
def test_negative_or_nan_urdf_mass_is_refused(tmp_path, capsys, opensim_inputs, mass):
    urdf, k = re.subn(r'<mass value="[^"]+"', f'<mass value="{mass}"', opensim_inputs["model.urdf"], count=1)
    assert k == 1
    _refused(_opensim(tmp_path, opensim_inputs, **{"model.urdf": urdf}), capsys, "model.urdf", "mass")
