"""A model trajectory on disk: what the replay reads and every producer writes.

A trajectory is one ``.npz`` file holding

``urdf``
    the model's URDF text (so the file replays on its own);
``time``
    (N,) s;
``q``
    (N, nq) Pinocchio configurations of that model;
``forces/<frame>``, ``cops/<frame>`` (optional)
    (N, 3) ground reaction force (N) and centre of pressure (m, world frame) acting on the named
    contact frame; NaN rows where the foot is unloaded;
``slope`` (optional)
    ground slope, rad, positive downhill in +X (the ground plane is drawn tilted);
``com`` (optional)
    (N, 3) whole-body CoM, m.
``cycles/<side>`` (optional)
    (k, 2) start and end times (s, on ``time``'s clock) of that side's gait cycles, heel strike to
    heel strike: the replay shows the percent of the cycle (``side`` ``"right"`` or ``"left"``).

Examples
--------
>>> import numpy as np, tempfile, pathlib
>>> from gaitdyn.models import compass
>>> t = Trajectory(compass(), np.linspace(0, 1, 11), np.zeros((11, 2)))
>>> path = pathlib.Path(tempfile.mkdtemp()) / "walk.npz"
>>> t.save(path)
>>> Trajectory.load(path).q.shape
(11, 2)
"""

from __future__ import annotations

import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gaitdyn.errors import FileFormatError, InputShapeError
from gaitdyn.io import atomic_write

#: Largest trajectory :meth:`Trajectory.load` reads, bytes of uncompressed arrays (1 GiB: a
#: 10-minute trial at 1 kHz of a 10-DoF model with two feet' forces needs about 0.15 GiB).
MAX_NPZ_BYTES = 1 << 30

#: What a trajectory file is, for messages about files that are not one.
EXPECTED = ("a trajectory .npz (as gaitdyn moments writes into its result folder, and passive --steps "
            "writes as STEM.npz), or a result folder holding trajectory.npz")


def check_npz(path: str | os.PathLike, *, max_bytes: int = MAX_NPZ_BYTES) -> None:
    """Refuse, before reading any array, a file that is not a zip of arrays or would inflate past ``max_bytes``.

    The sizes come from the zip's central directory (what each member claims to inflate to); a
    member that inflates past its claim is stopped by :mod:`zipfile` itself (``Bad CRC`` / size
    errors), so nothing larger than ``max_bytes`` is ever allocated.

    Raises
    ------
    FileFormatError
        When ``path`` is not a zip archive (a CSV, a C3D, text: the message names what the replay
        reads), holds something other than ``.npy`` members, or inflates past ``max_bytes``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "moments.csv"
    >>> _ = f.write_text("time_s,knee\\n0,1\\n")
    >>> check_npz(f)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    gaitdyn.errors.FileFormatError: ...moments.csv is not a trajectory: give a trajectory .npz ...
    """
    path = Path(path)
    try:
        if not zipfile.is_zipfile(path):
            raise FileFormatError(f"{path} is not a trajectory: give {EXPECTED}")
        with zipfile.ZipFile(path) as z:
            members = z.infolist()
            odd = [m.filename for m in members if not m.filename.endswith(".npy")]
            if odd:
                raise FileFormatError(f"{path} is not a trajectory: member {odd[0]!r} is not a numpy array; "
                                      f"give {EXPECTED}")
            total = sum(m.file_size for m in members)
            if total > max_bytes:
                raise FileFormatError(f"{path} would inflate to {total / 2**20:.0f} MiB, more than a trajectory may "
                                      f"({max_bytes / 2**20:.0f} MiB): refused unread")
            for m in members:
                _check_member(path, z, m)
    except (OSError, zipfile.BadZipFile) as exc:
        raise FileFormatError(f"{path} cannot be read as a trajectory (.npz): {exc}") from exc


def _check_member(path: Path, z: zipfile.ZipFile, member: zipfile.ZipInfo) -> None:
    """The ``.npy`` header of one member: no objects, and exactly the size the zip directory gives.

    Otherwise numpy would allocate whatever shape the header claims before finding the data short.
    """
    from numpy.lib import format as npy

    name = member.filename.removesuffix(".npy")
    with z.open(member) as fh:
        try:
            version = npy.read_magic(fh)
            read = {(1, 0): npy.read_array_header_1_0, (2, 0): npy.read_array_header_2_0}.get(version)
            if read is None:
                raise ValueError(f"unsupported .npy version {version}")
            shape, _, dtype = read(fh)
        except ValueError as exc:
            raise FileFormatError(f"{path}: array {name!r} is not a plain numpy array: {exc}") from exc
        claimed = fh.tell() + int(np.prod(shape, dtype=np.float64)) * dtype.itemsize
    if dtype.hasobject:
        raise FileFormatError(f"{path}: array {name!r} holds Python objects, which a trajectory never does "
                              "(refused: loading them would run pickled code)")
    if claimed != member.file_size:
        raise FileFormatError(f"{path}: array {name!r} claims {claimed} bytes but the archive holds "
                              f"{member.file_size}: a damaged or crafted file, refused unread")


@dataclass
class Trajectory:
    """Configurations of one model over time, with optional contact forces (see the module doc)."""

    urdf: str
    time: np.ndarray
    q: np.ndarray
    forces: dict[str, np.ndarray] = field(default_factory=dict)
    cops: dict[str, np.ndarray] = field(default_factory=dict)
    slope: float = 0.0
    com: np.ndarray | None = None
    cycles: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        self.time = np.asarray(self.time, dtype=float)
        self.q = np.atleast_2d(np.asarray(self.q, dtype=float))
        n = self.time.shape[0]
        if self.time.ndim != 1 or self.q.shape[0] != n:
            raise InputShapeError(f"time has {n} samples but q has {self.q.shape[0]} rows")
        for name, arr in (*self.forces.items(), *self.cops.items()):
            if np.shape(arr) != (n, 3):
                raise InputShapeError(f"contact array for {name!r} must be ({n}, 3), got {np.shape(arr)}")
        self.cycles = {side: np.asarray(c, float).reshape(-1, 2) for side, c in self.cycles.items()}
        for side, c in self.cycles.items():
            if not (np.all(np.isfinite(c)) and np.all(c[:, 1] > c[:, 0])):
                raise InputShapeError(f"cycles of {side!r} must be finite (start, end) rows with end > start")

    @property
    def rate(self) -> float:
        """Mean sample rate, Hz."""
        return (len(self.time) - 1) / (self.time[-1] - self.time[0]) if len(self.time) > 1 else 1.0

    def save(self, path: str | os.PathLike) -> None:
        """Write the trajectory as one ``.npz`` (atomically)."""
        arrays = {"urdf": np.array(self.urdf), "time": self.time, "q": self.q, "slope": np.array(self.slope)}
        for name, arr in self.forces.items():
            arrays[f"forces/{name}"] = np.asarray(arr, float)
        for name, arr in self.cops.items():
            arrays[f"cops/{name}"] = np.asarray(arr, float)
        if self.com is not None:
            arrays["com"] = np.asarray(self.com, float)
        for side, c in self.cycles.items():
            arrays[f"cycles/{side}"] = c
        with atomic_write(path, "wb") as fh:
            np.savez_compressed(fh, **arrays)

    @classmethod
    def load(cls, path: str | os.PathLike, *, max_bytes: int = MAX_NPZ_BYTES) -> Trajectory:
        """Read a trajectory written by :meth:`save` (never unpickling; size-checked first, see :func:`check_npz`)."""
        path = Path(path)
        check_npz(path, max_bytes=max_bytes)
        try:
            with np.load(path, allow_pickle=False) as z:
                keys = set(z.files)
                forces = {k.split("/", 1)[1]: z[k] for k in keys if k.startswith("forces/")}
                cops = {k.split("/", 1)[1]: z[k] for k in keys if k.startswith("cops/")}
                return cls(str(z["urdf"]), z["time"], z["q"], forces, cops, float(z["slope"]),
                           z["com"] if "com" in keys else None,
                           {k.split("/", 1)[1]: z[k] for k in keys if k.startswith("cycles/")})
        except KeyError as exc:
            raise FileFormatError(f"{path} is not a gaitdyn trajectory: it lacks the array {exc}; "
                                  f"give {EXPECTED}") from exc
        except (OSError, ValueError, zipfile.BadZipFile) as exc:
            raise FileFormatError(f"{path} is not a readable gaitdyn trajectory (.npz): {exc}") from exc
