"""Reference curves drawn behind a subject's gait curves: what they are, and where they come from.

**What gaitdyn ships: none.** A normative band (mean ± SD of healthy adults over the gait cycle)
belongs in the package only as a published data set whose licence allows redistribution, copied
from its source, with its citation. No such set was at hand when this was written, and curves
digitised from a figure, or typed from memory, would be a silent wrong answer. The lookup below is
ready for one: a CSV per variable in ``gaitdyn/viz/data/normative/`` (``percent, mean, sd``, the
citation in ``#`` lines, read by :func:`gaitdyn.viz.plots.read_normative`; the file name is the
variable, e.g. ``knee flexion.csv``) is drawn by default, with its first comment line as the
source.

**What is drawn meanwhile: Winter's subject, computed when found.** Winter's Table A.1 (Winter
D.A., *Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley 2009, Appendix A; raw
2-D markers of one healthy young woman, 55.7 kg, 1.56 m, walking at natural cadence) is not
package data: where a copy lies at ``$GAITDYN_SHARED/data/winter/WinterTableA1.txt`` (default:
the project's ``../shared``), its one complete right stride (heel strike to heel strike) is run
through gaitdyn's own moments pipeline (``leg3`` model, the same angle definitions as the
subject's curves) and its hip, knee and ankle angles drawn as a dashed line: one subject, one
stride, so **no SD band**, and the figure says so. Table A.1 holds no force-plate data, so there
is no reference for the joint moments (its swing-phase moments alone are no cycle).

Examples
--------
>>> bands, source = reference({"knee flexion": None, "hip power": None})
>>> set(bands) <= {"knee flexion"}, isinstance(source, str)
(True, True)
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

import numpy as np

#: Package folder of shipped normative bands (one CSV per variable; empty: see the module docstring).
DATA = Path(__file__).with_name("data") / "normative"
WINTER_SOURCE = ("reference: Winter (2009) Table A.1, one subject, one stride, angles computed by gaitdyn "
                 "(no SD: not a normative band)")
_WINTER = {"hip": "hip flexion", "knee": "knee flexion", "ankle": "ankle dorsiflexion"}


def variable_key(name: str) -> str:
    """The side- and unit-free name of a plotted variable, as the reference curves are keyed.

    Examples
    --------
    >>> variable_key("knee_r_flexion_deg"), variable_key("Knee flexion")
    ('knee flexion', 'knee flexion')
    >>> variable_key("hip_l_extension_moment_Nm_per_kg")
    'hip extension'
    """
    drop = {"r", "l", "deg", "moment", "nm", "per", "kg"}
    return " ".join(w for w in name.lower().replace("_", " ").split() if w not in drop)


def winter_table() -> Path | None:
    """Winter's Table A.1 where the project's shared data holds it, else None."""
    shared = Path(os.environ.get("GAITDYN_SHARED", Path(__file__).resolve().parents[3] / "shared"))
    path = shared / "data" / "winter" / "WinterTableA1.txt"
    return path if path.is_file() else None


@cache
def _winter_angles() -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    from gaitdyn.errors import GaitdynError
    from gaitdyn.mocap.events import normalise_cycle
    from gaitdyn.mocap.winter import read_winter_table
    from gaitdyn.moments.pipeline import compute_moments

    path = winter_table()
    if path is None:
        return {}
    try:
        r = compute_moments(read_winter_table(path), height=1.56, mass=55.7, sex="female", model="leg3",
                            side="right", allow_no_plates=True)
        first = r.cycles_of("r")[0]
    except (GaitdynError, IndexError, ValueError):
        return {}
    pct = np.linspace(0.0, 100.0, 101)
    return {key: (pct, normalise_cycle(r.time, r.angle(joint, "r"), first.start, first.end), np.zeros(101))
            for joint, key in _WINTER.items()}


def _shipped() -> dict[str, tuple[Path, str]]:
    out = {}
    for csv in sorted(DATA.glob("*.csv")) if DATA.is_dir() else ():
        lines = [ln.lstrip("# ").strip() for ln in csv.read_text(encoding="utf-8").splitlines() if ln.startswith("#")]
        out[variable_key(csv.stem)] = (csv, lines[0] if lines else csv.name)
    return out


def reference(variables, /, *, kind: str = "reference") -> tuple[dict, str]:
    """Reference curves for the plotted ``variables`` and the line that says what they are.

    Parameters
    ----------
    variables : iterable of str
        The plotted variables' names (``"knee flexion"`` or a column name such as
        ``knee_r_flexion_deg``).
    kind : {"reference"}
        What to look for: shipped bands first, then Winter's subject (see the module docstring).

    Returns
    -------
    bands : dict of str to CSV path or (percent, mean, sd)
        Per variable found, as :func:`gaitdyn.viz.plots.plot_cycles` takes them (``sd`` zero for
        Winter's single stride: drawn as a line).
    source : str
        The citation of what was found, or why nothing was.
    """
    if kind != "reference":
        raise ValueError(f"normative must be a mapping, None or 'reference', got {kind!r}")
    shipped, bands, sources = _shipped(), {}, []
    for name in variables:
        key = variable_key(name)
        if key in shipped:
            bands[name] = shipped[key][0]
            sources.append(shipped[key][1])
        elif key in _WINTER.values() and key in _winter_angles():
            bands[name] = _winter_angles()[key]
            sources.append(WINTER_SOURCE)
    if not bands:
        return {}, "no normative reference for these curves (gaitdyn ships none: see gaitdyn.viz.normative)"
    return bands, "; ".join(dict.fromkeys(sources))
