"""Winter's 2-D marker tables (Winter 2009, Appendix A, Table A.1) as a :class:`Trial`.

The text file has two header lines (marker names in quotes, then ``N S X Y X Y ...``) and one
row per frame: frame number, time (s), then X and Y (cm) of each marker, X the walking direction
and Y up: already ISB axes (Z = 0).
"""

from __future__ import annotations

import shlex
from pathlib import Path

import numpy as np

from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.trial import Trial


def read_winter_table(path) -> Trial:
    """Read a Winter-style table of 2-D marker coordinates (cm) into a Trial in ISB axes (m).

    Examples
    --------
    >>> t = read_winter_table("WinterTableA1.txt")  # doctest: +SKIP
    >>> sorted(t.markers)[:2]  # doctest: +SKIP
    ['RIB CAGE', 'RIGHT ANKLE']
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
        names = shlex.split(lines[0])[2:]
        data = np.loadtxt(lines[2:], ndmin=2)
    except (OSError, ValueError, IndexError) as exc:
        raise FileFormatError(f"{path}: not a Winter marker table ({exc})") from exc
    if data.shape[1] != 2 + 2 * len(names):
        raise FileFormatError(f"{path}: {len(names)} markers named but {data.shape[1]} columns")
    zeros = np.zeros(len(data))
    markers = {n: np.column_stack([data[:, 2 + 2 * i], data[:, 3 + 2 * i], zeros]) / 100.0
               for i, n in enumerate(names)}
    time = data[:, 1]
    rate = (len(time) - 1) / (time[-1] - time[0])
    # Table A.1's time column is rounded to 1 ms: use the uniform clock it stands for
    return Trial(markers, rate, time[0] + np.arange(len(time)) / rate, source=str(path),
                 lab_to_isb=np.eye(3))
