"""One entry point for every motion-capture file: :func:`read_trial` picks the reader.

Each reader turns one format into the one :class:`~gaitdyn.mocap.trial.Trial` structure (lab
axes, SI units); the readers import :class:`Trial`, the trial module imports no reader. The
format is found from the file's content first (a C3D header's parameter-section byte, a TRC
file's ``PathFileType`` line), then from its suffix, so a C3D file saved as ``.dat`` is still read
and a text file named ``.c3d`` is refused by the C3D reader with a clear message.

A new format is one function ``(path, **options) -> Trial`` added to :data:`READERS` with the test
that recognises its content (:data:`SNIFFERS`).
"""

from __future__ import annotations

from pathlib import Path

from gaitdyn.conventions import CONTACT_N
from gaitdyn.errors import FileFormatError
from gaitdyn.mocap.c3d import read_c3d
from gaitdyn.mocap.opensim import read_trc
from gaitdyn.mocap.trc_trial import read_trc_grf
from gaitdyn.mocap.trial import Trial

__all__ = ["READERS", "SNIFFERS", "read_trc_trial", "read_trial", "trial_format"]


def read_trc_trial(path, **_options) -> Trial:
    """A TRC marker file as a :class:`Trial` (markers only; rate from ``DataRate``).

    Examples
    --------
    >>> trial = read_trc_trial("walk.trc")  # doctest: +SKIP
    """
    markers, time, header = read_trc(path)
    return Trial(markers=markers, point_rate=header["DataRate"], time=time, source=Path(path))


#: Format name -> reader ``(path, *, cop_threshold) -> Trial``.
READERS = {"c3d": read_c3d, "trc": read_trc_trial}
#: Format name -> test of the file's first 512 bytes.
SNIFFERS = {
    "c3d": lambda head: len(head) >= 2 and head[1] == 0x50,
    "trc": lambda head: head.startswith(b"PathFileType"),
}
#: File suffix -> format name, where the content says nothing.
SUFFIXES = {".c3d": "c3d", ".trc": "trc"}


def trial_format(path) -> str:
    """The format of a motion-capture file: from its content, else its suffix.

    Raises
    ------
    FileFormatError
        No such file, or neither content nor suffix names a format gaitdyn reads.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "walk.txt"
    >>> _ = p.write_text("PathFileType\\t4\\t(X/Y/Z)\\twalk.trc\\n")
    >>> trial_format(p)
    'trc'
    """
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(f"{path}: no such file; give the path of a motion-capture file (.c3d, .trc)")
    with open(path, "rb") as fh:
        head = fh.read(512)
    found = [name for name, sniff in SNIFFERS.items() if sniff(head)]
    if len(found) == 1:
        return found[0]
    by_suffix = SUFFIXES.get(path.suffix.lower())
    if by_suffix is None:
        raise FileFormatError(f"{path}: not a motion-capture file gaitdyn reads (C3D or TRC, by content or suffix)")
    return by_suffix


def read_trial(path, *, cop_threshold: float = CONTACT_N, grf=None, loads=None, cutoff=None) -> Trial:
    """Read a motion-capture file (C3D, TRC) into a :class:`Trial` in the lab's axes, SI units.

    Parameters
    ----------
    path : str or Path
    cop_threshold : float, optional
        Vertical force (N) above which a force plate counts as loaded.
    grf, loads : str or Path, optional
        A TRC file's ground reactions (MOT/STO, any rate) and the ExternalLoads XML naming the
        feet (:func:`gaitdyn.mocap.trc_trial.read_trc_grf`); refused with a C3D file.
    cutoff : float, optional
        With ``grf``: the low-pass cutoff (Hz) applied to the forces at their own rate.

    Raises
    ------
    FileFormatError
        The file is missing, of no known format, or unreadable as its format.

    Examples
    --------
    >>> import gaitdyn as gd
    >>> trial = gd.read_trial("walk.c3d")  # doctest: +SKIP
    >>> trial.point_rate, len(trial.forceplates)  # doctest: +SKIP
    (100.0, 2)
    """
    fmt = trial_format(path)
    if grf is not None or loads is not None:
        if fmt != "trc":
            raise FileFormatError(f"{path}: a {fmt.upper()} file carries its own force plates; --grf and --loads "
                                  "go with a TRC marker file")
        if grf is None:
            raise FileFormatError("--loads names which force acts on which foot: give the force file with --grf")
        return read_trc_grf(path, grf, loads=loads, cutoff=cutoff, cop_threshold=cop_threshold)
    return READERS[fmt](Path(path), cop_threshold=cop_threshold)
