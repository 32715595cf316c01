"""Fuzz suite: malformed C3D, OpenSim text and URDF inputs never crash, hang or half-write.

Every case runs ``gaitdyn moments`` in a forked child with a time and a memory limit
(``tests/fuzz_runner.py``) and must end in one of two ways:

- exit 0 with outputs that pass physical sanity checks (every angle and moment finite, angles
  within ±180°, moments within ±5 N·m/kg: normal walking peaks near 2);
- exit 2 with exactly one line on stderr and no output folder.

Anything else — a traceback, a signal (the native reader's segmentation fault), a hang, another
exit status, a multi-line refusal — fails the test, which lists every such case by name.
The cases are generated deterministically from real files (``tests/fuzz_cases.py``); the counts
per outcome are printed (``pytest -s``).
"""

from __future__ import annotations

import collections
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from conftest import shared_path
from fuzz_cases import c3d_cases, opensim_cases, trc_cases, urdf_cases

HERE = Path(__file__).resolve().parent
C3D_FILES = ("c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d", "c3dorg_sample00_MotionAnalysis_Walk1.c3d",
             "ezc3dTestFiles_BTS.c3d", "ezc3dTestFiles_FP_Type1.c3d")
MASS = "77.6"


def _run(cases: list[dict], tmp: Path, workers: int = 2) -> list[dict]:
    """Run the cases in ``workers`` runner processes; results in case order."""
    chunks = [cases[i::workers] for i in range(workers)]
    procs = []
    for k, chunk in enumerate(chunks):
        (tmp / f"cases{k}.json").write_text(json.dumps(chunk))
        procs.append(subprocess.Popen([sys.executable, str(HERE / "fuzz_runner.py"), str(tmp / f"cases{k}.json"),
                                       str(tmp / f"results{k}.json")]))
    for p in procs:
        assert p.wait(timeout=1800) == 0
    results = {r["id"]: r for k in range(workers) for r in json.loads((tmp / f"results{k}.json").read_text())}
    return [results[c["id"]] for c in cases]


def _sane(out: Path) -> str | None:
    """None when the moments written in ``out`` are physically plausible, else what is wrong."""
    csv = out / "moments.csv"
    if not csv.is_file():
        return "exit 0 but no moments.csv"
    names = csv.open().readline().strip().split(",")
    values = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    for j, name in enumerate(names):
        col = values[:, j]
        if name.endswith("_deg") and not (np.isfinite(col).all() and np.abs(col).max() <= 180):
            return f"{name} not finite or beyond ±180°"
        # NaN: a leg standing off the plates, its load unmeasured (gaitdyn.moments.stances); never all of it
        if name.endswith("_Nm_per_kg") and not (np.isfinite(col).any() and not np.isinf(col).any()
                                                and np.nanmax(np.abs(col)) <= 5):
            return f"{name} infinite, never known or beyond ±5 N·m/kg (max {np.nanmax(np.abs(col)):.3g})"
    return None


def _judge(cases, results) -> tuple[collections.Counter, list[str]]:
    counts, bad = collections.Counter(), []
    for case, res in zip(cases, results, strict=True):
        cwd = Path(case["cwd"])
        err = (cwd / "stderr").read_text(errors="replace").strip().splitlines() if (cwd / "stderr").exists() else []
        if res["status"] != "exit":
            counts[res["status"]] += 1
            bad.append(f"{case['id']}: {res['status']} {res['code']}: {err[-1] if err else ''}")
        elif res["code"] == 2:
            counts["refused"] += 1
            if len(err) != 1:
                counts["multi-line refusal"] += 1
                bad.append(f"{case['id']}: refusal of {len(err)} lines: {' | '.join(err)[:300]}")
            if (cwd / "out").exists():
                bad.append(f"{case['id']}: refused but wrote {cwd / 'out'}")
        elif res["code"] == 0:
            problem = _sane(cwd / "out")
            counts["ok" if problem is None else "absurd"] += 1
            if problem:
                bad.append(f"{case['id']}: exit 0 with {problem}")
        else:
            counts[f"exit {res['code']}"] += 1
            bad.append(f"{case['id']}: exit {res['code']}: {err[-1] if err else ''}")
    return counts, bad


def _cases_dir(tmp: Path, kind: str, k: int) -> Path:
    d = tmp / kind / f"{k:04d}"
    d.mkdir(parents=True)
    return d


def _report(kind, cases, results, counts):
    slow = max(results, key=lambda r: r["seconds"])
    print(f"\nfuzz {kind}: {len(cases)} cases: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
          + f"; slowest {slow['seconds']:.1f} s ({slow['id']})")


def test_fuzz_c3d(tmp_path):
    cases = []
    for name in C3D_FILES:
        content = shared_path("data", "c3d", name).read_bytes()
        for case_name, data in c3d_cases(name, content, flips=2):
            d = _cases_dir(tmp_path, "c3d", len(cases))
            (d / "trial.c3d").write_bytes(data)
            cases.append({"id": case_name, "cwd": str(d),
                          "argv": ["moments", "trial.c3d", "--mass", MASS, "--height", "1.70", "--no-plots",
                                   "-o", "out"]})
    assert len(cases) >= 300
    results = _run(cases, tmp_path)
    counts, bad = _judge(cases, results)
    _report("C3D", cases, results, counts)
    assert not bad, f"{len(bad)} of {len(cases)} cases misbehaved:\n" + "\n".join(bad)


def _opensim_case(tmp, cases, case_id, files, argv_extra=()):
    d = _cases_dir(tmp, "opensim", len(cases))
    for name, content in files.items():
        (d / name).write_bytes(content if isinstance(content, bytes) else content.encode("utf-8", "surrogateescape"))
    cases.append({"id": case_id, "cwd": str(d),
                  "argv": ["moments", "--ik", "ik.mot", "--grf", "grf.mot", "--urdf", "model.urdf", "--mass", MASS,
                           "--no-plots", "-o", "out", *argv_extra]})


def test_fuzz_opensim_text(tmp_path, opensim_inputs):
    cases = []
    for target in ("ik.mot", "grf.mot"):
        for case_id, text in opensim_cases(target, opensim_inputs[target]):
            _opensim_case(tmp_path, cases, case_id, {**opensim_inputs, target: text})
    assert len(cases) >= 100
    results = _run(cases, tmp_path)
    counts, bad = _judge(cases, results)
    _report("OpenSim text", cases, results, counts)
    assert not bad, f"{len(bad)} of {len(cases)} cases misbehaved:\n" + "\n".join(bad)


def test_fuzz_trc(tmp_path):
    """OpenSim's own marker file (TRC) with its GRF .mot and ExternalLoads XML, the TRC malformed."""
    osim = ("data", "opensim_rajagopal")
    grf, loads = shared_path(*osim, "grf_walk.mot").read_bytes(), shared_path(*osim, "grf_walk.xml").read_bytes()
    cases = []
    for case_id, text in trc_cases("walk.trc", shared_path(*osim, "motion_capture_walk.trc").read_text()):
        d = _cases_dir(tmp_path, "trc", len(cases))
        (d / "walk.trc").write_bytes(text.encode("utf-8", "surrogateescape"))
        (d / "grf_walk.mot").write_bytes(grf)
        (d / "grf_walk.xml").write_bytes(loads)
        cases.append({"id": case_id, "cwd": str(d),
                      "argv": ["moments", "walk.trc", "--grf", "grf_walk.mot", "--loads", "grf_walk.xml", "--mass",
                               "72.6", "--height", "1.80", "--no-plots", "-o", "out"]})
    assert len(cases) >= 40
    results = _run(cases, tmp_path)
    counts, bad = _judge(cases, results)
    _report("TRC", cases, results, counts)
    assert not bad, f"{len(bad)} of {len(cases)} cases misbehaved:\n" + "\n".join(bad)


def test_fuzz_urdf(tmp_path, opensim_inputs):
    cases = []
    for case_id, text in urdf_cases(opensim_inputs["model.urdf"]):
        _opensim_case(tmp_path, cases, f"urdf:{case_id}", {**opensim_inputs, "model.urdf": text})
    for case_id, urdf in (("missing", "absent.urdf"), ("folder", "."), ("empty-argument", "")):
        others = {k: v for k, v in opensim_inputs.items() if k != "model.urdf"}
        _opensim_case(tmp_path, cases, f"urdf:{case_id}", others)
        cases[-1]["argv"][cases[-1]["argv"].index("model.urdf")] = urdf
    assert len(cases) >= 40
    results = _run(cases, tmp_path)
    counts, bad = _judge(cases, results)
    _report("URDF", cases, results, counts)
    assert not bad, f"{len(bad)} of {len(cases)} cases misbehaved:\n" + "\n".join(bad)
