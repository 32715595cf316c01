"""The settings of one moments job, checked when made, and saved beside its results.

:class:`MomentsOptions` holds every choice :func:`gaitdyn.moments.pipeline.compute_moments` makes
on the user's behalf; a result folder's ``settings.json`` (:func:`write_settings`) holds them with
the gaitdyn version and the input file, so ``gaitdyn moments --settings settings.json`` reruns the
job exactly (OpenSim's setup files play the same part).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

from gaitdyn.conventions import CONTACT_N
from gaitdyn.errors import SettingsError, SubjectParameterError

__all__ = ["HIP_METHODS", "LOAD_FILTERS", "MODELS", "SIDES", "MomentsOptions", "Settings", "read_settings",
           "write_settings"]

#: Models the moments job can run (``leg3``: each leg alone, root at its hip joint centre).
MODELS = ("body7", "leg3")
#: Which legs a job reports.
SIDES = ("both", "right", "left")
#: Hip joint centre regressions (:func:`gaitdyn.mocap.markersets.hip_joint_centre`).
HIP_METHODS = ("harrington", "davis")
#: How the ground reaction is low-passed (:mod:`gaitdyn.moments.pipeline`, step 7).
LOAD_FILTERS = ("joint", "wrench")
#: The name of the settings file in a result folder.
SETTINGS_FILE = "settings.json"


def _number(name, value, *, low=None, high=None, low_open=False, optional=False, error=SettingsError):
    """Check that ``value`` is a finite real number in the bounds (None allowed if ``optional``)."""
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise error(f"{name} must be a finite number, got {value!r}")
    if low is not None and (value <= low if low_open else value < low) or high is not None and value > high:
        bounds = f"{'>' if low_open else '>='} {low:g}" if high is None else f"between {low:g} and {high:g}"
        raise error(f"{name} must be {bounds}, got {value!r}")
    return float(value)


def _choice(name, value, allowed, error=SettingsError):
    if value not in allowed:
        raise error(f"{name} must be one of {', '.join(allowed)}, got {value!r}")
    return value


@dataclass(frozen=True)
class MomentsOptions:
    """Every setting of a moments job; checked on creation, written and read back as JSON.

    Attributes
    ----------
    height, mass : float or None
        m and kg; None: the file's PROCESSING values (mass else estimated from the plates).
    sex, table : str
        Anthropometry (:func:`gaitdyn.anthropometry.segment_parameters`).
    model : {"body7", "leg3"}
        ``leg3`` runs each side's leg alone (root at its own hip joint centre).
    markers : str, dict or None
        Marker-set preset name, map, or path of a JSON map; None: detected from the labels.
    side : {"both", "right", "left"}
        Which legs to report.
    cutoff : float or None
        Butterworth low-pass cutoff (Hz, > 0) for markers and forces; None: no filtering. That it
        lies below the Nyquist frequency is checked against the trial's rate when filtering.
    load_filter : {"joint", "wrench"}
        How the cutoff applies to the ground reaction (:mod:`gaitdyn.moments.pipeline`, step 7):
        ``"joint"`` filters each joint's share of the unfiltered loads (the moments are then the
        true ones low-passed); ``"wrench"`` filters the plates' wrench and applies it, so that the
        moments are the inverse dynamics of the reported (filtered) ground reaction and kinematics,
        as OpenSim's inverse dynamics of the exported ``ik.mot`` and ``grf.mot`` gives them.
    max_gap : float
        Longest marker gap to fill, s (>= 0).
    cop_threshold : float
        Vertical force (N, >= 0) above which a plate counts as loaded.
    hip_method : {"harrington", "davis"}
        Hip joint centre regression.
    lab_mapping : str, 3x3 nested tuple or None
        Explicit lab -> ISB axes (:func:`gaitdyn.mocap.frames.parse_mapping`); None: detected.
    allow_no_plates : bool
        Run with no ground reaction at all (swing-phase inverse dynamics).
    static : str or None
        Standing trial (C3D or TRC) for static calibration of cluster marker sets
        (:mod:`gaitdyn.mocap.calibration`); its plates, when stood on, give the mass.
    grf, loads : str or None
        For a TRC trial: the ground-reaction MOT/STO file at its own rate, and the OpenSim
        ExternalLoads XML saying which force acts on which foot (:mod:`gaitdyn.mocap.trc_trial`).

    Raises
    ------
    SubjectParameterError
        Height, mass, sex, table, model or side outside what gaitdyn accepts.
    SettingsError
        Any other option out of bounds or of the wrong type.

    Examples
    --------
    >>> opts = MomentsOptions(cutoff=8.0, side="left")
    >>> MomentsOptions.from_json(opts.to_json()) == opts
    True
    >>> MomentsOptions(cutoff=-1.0)
    Traceback (most recent call last):
    ...
    gaitdyn.errors.SettingsError: cutoff must be > 0, got -1.0
    """

    height: float | None = None
    mass: float | None = None
    sex: str = "male"
    table: str = "de_leva"
    model: str = "body7"
    markers: str | dict | None = None
    side: str = "both"
    cutoff: float | None = 6.0
    load_filter: str = "joint"
    max_gap: float = 0.1
    cop_threshold: float = CONTACT_N
    hip_method: str = "harrington"
    lab_mapping: str | tuple | None = None
    allow_no_plates: bool = False
    static: str | None = None
    grf: str | None = None
    loads: str | None = None

    def __post_init__(self):
        from gaitdyn.anthropometry import HEIGHT_RANGE, MASS_RANGE, SEXES, TABLES  # numpy: only when made

        lo, hi = HEIGHT_RANGE
        fix = {"height": _number("height (m)", self.height, low=lo, high=hi, optional=True,
                                 error=SubjectParameterError)}
        lo, hi = MASS_RANGE
        fix["mass"] = _number("mass (kg)", self.mass, low=lo, high=hi, optional=True, error=SubjectParameterError)
        _choice("sex", self.sex, SEXES, SubjectParameterError)
        _choice("table", self.table, TABLES, SubjectParameterError)
        _choice("model", self.model, MODELS, SubjectParameterError)
        _choice("side", self.side, SIDES, SubjectParameterError)
        _choice("hip_method", self.hip_method, HIP_METHODS)
        _choice("load_filter", self.load_filter, LOAD_FILTERS)
        fix["cutoff"] = _number("cutoff", self.cutoff, low=0.0, low_open=True, optional=True)
        fix["max_gap"] = _number("max_gap", self.max_gap, low=0.0)
        fix["cop_threshold"] = _number("cop_threshold", self.cop_threshold, low=0.0)
        if not isinstance(self.allow_no_plates, bool):
            raise SettingsError(f"allow_no_plates must be true or false, got {self.allow_no_plates!r}")
        for key in ("static", "grf", "loads"):
            value = getattr(self, key)
            if isinstance(value, Path):
                fix[key] = str(value)
            elif not (value is None or isinstance(value, str)):
                raise SettingsError(f"{key} must be a file path, got {value!r}")
        if self.loads is not None and self.grf is None:
            raise SettingsError("loads (an ExternalLoads file) applies only with grf (a force file beside a TRC)")
        if isinstance(self.markers, Path):
            fix["markers"] = str(self.markers)
        elif not (self.markers is None or isinstance(self.markers, str | dict)):
            raise SettingsError(f"markers must be a preset name, a JSON file or a map, got {self.markers!r}")
        if self.lab_mapping is not None and not isinstance(self.lab_mapping, str):
            import numpy as np

            rot = np.asarray(self.lab_mapping, dtype=float)
            if rot.shape != (3, 3):
                raise SettingsError(f"lab_mapping must be a name or a 3x3 rotation, got shape {rot.shape}")
            fix["lab_mapping"] = tuple(tuple(float(x) for x in row) for row in rot)
        for key, value in fix.items():
            object.__setattr__(self, key, value)

    def replace(self, **changes) -> MomentsOptions:
        """A copy with some fields changed (checked again)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """The options as plain JSON values."""
        out = dataclasses.asdict(self)
        if out["lab_mapping"] is not None and not isinstance(out["lab_mapping"], str):
            out["lab_mapping"] = [list(row) for row in out["lab_mapping"]]
        return out

    @classmethod
    def from_dict(cls, values: dict) -> MomentsOptions:
        """Options from :meth:`to_dict`'s output; an unknown key is an error (a typo must not pass)."""
        if not isinstance(values, dict):
            raise SettingsError(f"moments options must be a JSON object, got {type(values).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise SettingsError(f"unknown moments option(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
        return cls(**values)

    def to_json(self) -> str:
        """The options as a JSON object (floats written exactly: a round trip is bit-identical)."""
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def from_json(cls, text: str) -> MomentsOptions:
        """Inverse of :meth:`to_json`."""
        try:
            values = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SettingsError(f"moments options are not valid JSON ({exc})") from exc
        return cls.from_dict(values)


@dataclass(frozen=True)
class Settings:
    """What a result folder's ``settings.json`` says: the ``options`` the job ran with, its ``input``
    (the trial file's absolute path, None for a trial given in memory) and the gaitdyn ``version``."""

    options: MomentsOptions
    input: str | None
    version: str


def settings_json(options: MomentsOptions, input_path=None) -> str:
    """The text of a ``settings.json``: ``{"gaitdyn_version", "job", "input", "options"}``.

    Paths (the input, a marker map's JSON file) are written absolute, so the file reruns from any folder.

    Examples
    --------
    >>> import json
    >>> json.loads(settings_json(MomentsOptions(), "walk.c3d"))["job"]
    'moments'
    """
    from gaitdyn import __version__

    if isinstance(options.markers, str) and Path(options.markers).is_file():  # a JSON map: found from anywhere
        options = options.replace(markers=str(Path(options.markers).resolve()))
    doc = {"gaitdyn_version": __version__, "job": "moments",
           "input": None if input_path is None else str(Path(input_path).resolve()),
           "options": options.to_dict()}
    return json.dumps(doc, indent=2) + "\n"


def write_settings(folder, options: MomentsOptions, input_path=None) -> Path:
    """Write ``settings.json`` into ``folder`` (atomically) and return its path."""
    from gaitdyn.io import atomic_write

    path = Path(folder) / SETTINGS_FILE
    with atomic_write(path) as fh:
        fh.write(settings_json(options, input_path))
    return path


def read_settings(path) -> Settings:
    """Read a ``settings.json`` written by :func:`write_settings`.

    Raises
    ------
    SettingsError
        Not readable, not JSON, not a moments settings file, or holding options gaitdyn refuses.

    Examples
    --------
    >>> import tempfile
    >>> folder = tempfile.mkdtemp()
    >>> read_settings(write_settings(folder, MomentsOptions(cutoff=4.0))).options.cutoff
    4.0
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SettingsError(f"{path}: cannot be read as a settings file ({exc})") from exc
    if not isinstance(doc, dict) or doc.get("job") != "moments" or "options" not in doc:
        raise SettingsError(f"{path}: not a gaitdyn moments settings file (no \"job\": \"moments\" and options)")
    return Settings(MomentsOptions.from_dict(doc["options"]), doc.get("input"), str(doc.get("gaitdyn_version", "")))
