"""Runs of True in a boolean series: contacts, gaps, stances.

>>> import numpy as np
>>> runs(np.array([False, True, True, False, True]))
[(1, 2), (4, 4)]
"""

from __future__ import annotations

import numpy as np

__all__ = ["runs"]


def runs(mask) -> list[tuple[int, int]]:
    """``(first, last)`` index of each run of True in a 1-D ``mask`` (both included), in order.

    Examples
    --------
    >>> runs(np.array([True, False, True]))
    [(0, 0), (2, 2)]
    >>> runs(np.zeros(3, bool))
    []
    """
    d = np.diff(np.concatenate([[0], np.asarray(mask).astype(np.int8), [0]]))
    return [(int(a), int(b)) for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1, strict=True)]
