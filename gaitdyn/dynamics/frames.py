"""Checks of per-frame arrays (time on the first axis) for every dynamics module, planar or not."""

from __future__ import annotations

import numpy as np

from gaitdyn.errors import InputShapeError


def frames_list(mask: np.ndarray, limit: int = 10) -> str:
    """'3, 4, 17 (and 5 more)' for the 0-based frame numbers where ``mask`` is true."""
    idx = np.flatnonzero(mask)
    text = ", ".join(str(i) for i in idx[:limit])
    if idx.size > limit:
        text += f" (and {idx.size - limit} more)"
    return text


def as_frames(name: str, x, n_cols: int | tuple[int, ...], n_frames: int | None = None,
              *, allow_nan: bool = False) -> np.ndarray:
    """Check and return ``x`` as a C-contiguous float array of shape (N, n_cols)."""
    arr = np.ascontiguousarray(x, dtype=float)
    if arr.ndim == 1 and n_frames is None and isinstance(n_cols, int):
        raise InputShapeError(f"{name} must be 2-D (frames x {n_cols}), got shape {arr.shape}")
    cols = (n_cols,) if isinstance(n_cols, int) else n_cols
    if arr.ndim != 2 or arr.shape[1] not in cols:
        want = " or ".join(str(c) for c in cols)
        raise InputShapeError(f"{name} must have shape (frames, {want}), got {arr.shape}")
    if n_frames is not None and arr.shape[0] != n_frames:
        raise InputShapeError(f"{name} has {arr.shape[0]} frames but q has {n_frames}: give every array "
                              "one row per frame")
    if not allow_nan:
        bad = ~np.isfinite(arr).all(axis=1)
        if bad.any():
            raise InputShapeError(f"{name} has NaN or infinite values at frames {frames_list(bad)} (0-based): "
                                  "fill the gaps or cut those frames before the dynamics")
    return arr
