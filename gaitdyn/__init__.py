"""gaitdyn: dynamics of human walking.

The front door, ``import gaitdyn as gd``, gives the nouns a user thinks in; each delegates to the
free functions of the subpackages, which stay public:

- :class:`gd.Subject <gaitdyn.models.person.Subject>` (height, mass, sex, table) -> ``.parameters``,
  ``.model("body7")`` (URDF text, ``.load()`` into Pinocchio);
- :func:`gd.read_trial <gaitdyn.mocap.readers.read_trial>` (C3D, TRC) -> a
  :class:`~gaitdyn.mocap.trial.Trial`;
- :func:`gd.compute_moments <gaitdyn.moments.pipeline.compute_moments>` (trial or path, subject,
  :class:`gd.MomentsOptions <gaitdyn.moments.options.MomentsOptions>`) -> a result with
  ``.moment("knee", "r", per_kg=True)``, ``.cycles`` and ``.save(folder)``;
- :mod:`gaitdyn.conventions`: gravity, :class:`~gaitdyn.conventions.Side`, signs and column names.

Subpackages: :mod:`gaitdyn.anthropometry`, :mod:`gaitdyn.models`, :mod:`gaitdyn.dynamics`
(Pinocchio), :mod:`gaitdyn.mocap`, :mod:`gaitdyn.moments`, :mod:`gaitdyn.passive` (CasADi),
:mod:`gaitdyn.bondgraph`, :mod:`gaitdyn.viz` (meshcat, plots). Axes follow ISB/OpenSim: X forward,
Y up, Z to the subject's right; SI units throughout.

The names are loaded on first use (``import gaitdyn`` itself imports no numerical library).

Examples
--------
>>> import gaitdyn as gd
>>> gd.Side.parse("left").code, gd.GRAVITY
('l', 9.80665)
"""

from __future__ import annotations

import importlib

from gaitdyn.errors import GaitdynError

__version__ = "0.2.0"

#: Public name -> the module that defines it (imported on first access).
_LAZY = {
    "Subject": "gaitdyn.models.person",
    "SubjectModel": "gaitdyn.models.person",
    "read_trial": "gaitdyn.mocap.readers",
    "Trial": "gaitdyn.mocap.trial",
    "compute_moments": "gaitdyn.moments.pipeline",
    "compute_moments_opensim": "gaitdyn.moments.pipeline",
    "MomentsOptions": "gaitdyn.moments.options",
    "MomentsResult": "gaitdyn.moments.result",
    "Cycle": "gaitdyn.moments.result",
    "read_settings": "gaitdyn.moments.options",
    "segment_parameters": "gaitdyn.anthropometry",
    "load": "gaitdyn.models",
    "Side": "gaitdyn.conventions",
    "GRAVITY": "gaitdyn.conventions",
    "column_name": "gaitdyn.conventions",
    "parse_column": "gaitdyn.conventions",
}

__all__ = ["GaitdynError", "__version__", *_LAZY]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'gaitdyn' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
