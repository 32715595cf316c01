"""Marker labels and length units as motion-capture files store them (shared by every reader)."""

from __future__ import annotations

import numpy as np

__all__ = ["LENGTH_UNITS", "MAX_MARKER_DISTANCE", "missing_if_damaged", "unique_labels"]

#: Metres per unit of length strings found in C3D and TRC files.
LENGTH_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "dm": 0.1, "in": 0.0254, "inch": 0.0254, "ft": 0.3048}
#: m: a marker farther from the lab origin is a damaged sample, read as missing.
MAX_MARKER_DISTANCE = 1e4


def missing_if_damaged(xyz: np.ndarray, *, copy: bool = True) -> np.ndarray:
    """Marker samples (m), shape (..., 3), with those not finite or beyond 10 km of the origin made NaN.

    ``copy=False`` sets them to NaN in ``xyz`` itself (a float array) and returns it.

    Examples
    --------
    >>> missing_if_damaged(np.array([[0.1, 0.2, 0.3], [1e30, 0.0, 0.0]])).tolist()
    [[0.1, 0.2, 0.3], [nan, nan, nan]]
    """
    with np.errstate(invalid="ignore", over="ignore"):
        bad = ~(np.abs(xyz) <= MAX_MARKER_DISTANCE).all(axis=-1)
    if copy:
        return np.where(bad[..., None], np.nan, xyz)
    xyz[bad] = np.nan
    return xyz


def unique_labels(labels, *, prefix: str = "POINT") -> list[str]:
    """Strip labels, name empty ones ``<prefix><i>`` and suffix repeats with ``_2``, ``_3`` ….

    Examples
    --------
    >>> unique_labels(["RKNE", "RANK", "RKNE", " ", "RKNE"])
    ['RKNE', 'RANK', 'RKNE_2', 'POINT4', 'RKNE_3']
    """
    out: list[str] = []
    seen: dict[str, int] = {}
    taken = set()
    for i, lab in enumerate(labels):
        lab = str(lab).strip() or f"{prefix}{i + 1}"
        if lab in taken:
            k = seen.get(lab, 1) + 1
            while f"{lab}_{k}" in taken:
                k += 1
            seen[lab] = k
            lab = f"{lab}_{k}"
        taken.add(lab)
        out.append(lab)
    return out
