"""Exception types of gaitdyn, one per failure family.

Every message says what was wrong, where, and what to do. The command-line interface turns a
:class:`GaitdynError` into one line on stderr and exit status 2, and writes no partial output.
"""


class GaitdynError(Exception):
    """Base class of every error gaitdyn raises on purpose."""


class SubjectParameterError(GaitdynError, ValueError):
    """Height, mass, sex, table or model name outside what gaitdyn accepts."""


class ModelError(GaitdynError, ValueError):
    """A model, URDF or frame that does not exist or does not fit the request."""


class InputShapeError(GaitdynError, ValueError):
    """Arrays of the wrong shape or length, or non-finite values where data are needed."""


class FileFormatError(GaitdynError, ValueError):
    """A file that cannot be read as the format it claims (C3D, TRC, MOT/STO, URDF)."""


class OutputError(GaitdynError, OSError):
    """An output gaitdyn cannot write: a missing, read-only or full place, a link, a user's own folder."""


class MissingMarkerError(GaitdynError, KeyError):
    """A marker named by a marker map is absent from the trial."""

    def __str__(self):  # KeyError quotes its message; keep it readable
        return str(self.args[0]) if self.args else ""


class GapTooLongError(GaitdynError, ValueError):
    """A marker gap longer than the allowed maximum."""


class NoGaitCycleError(GaitdynError, ValueError):
    """No usable gait cycle or plate contact in a trial."""


class ConvergenceError(GaitdynError, RuntimeError):
    """A numerical search (periodic gait, root finding) that did not converge."""


class SettingsError(GaitdynError, ValueError):
    """A job option or a settings file outside what gaitdyn accepts (a cutoff <= 0, an unknown key)."""
