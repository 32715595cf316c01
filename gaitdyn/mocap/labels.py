"""Marker labels and length units as motion-capture files store them (shared by every reader)."""

from __future__ import annotations

__all__ = ["LENGTH_UNITS", "unique_labels"]

#: Metres per unit of length strings found in C3D and TRC files.
LENGTH_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "dm": 0.1, "in": 0.0254}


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
