"""A subject as one object: height, mass, sex and table -> segment parameters and models.

:class:`Subject` only delegates (as Pinocchio's ``RobotWrapper`` delegates to ``pin.*``):
:func:`gaitdyn.anthropometry.segment_parameters` gives :attr:`Subject.parameters`, the builders of
:data:`gaitdyn.models.SUBJECT_MODELS` give :meth:`Subject.model`'s URDF, :func:`gaitdyn.models.load`
its Pinocchio model.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from gaitdyn.anthropometry import SubjectParameters, check_subject, segment_parameters
from gaitdyn.conventions import GRAVITY_VECTOR
from gaitdyn.errors import SubjectParameterError
from gaitdyn.models import SUBJECT_MODELS
from gaitdyn.models.loading import LoadedModel, load

__all__ = ["Subject", "SubjectModel"]


@dataclass(frozen=True)
class SubjectModel:
    """One model of a subject: its ``name`` (``leg3``, ``body5``, ``body7``) and ``urdf`` text, the single
    source of its geometry and inertia."""

    name: str
    urdf: str

    def load(self, *, gravity=GRAVITY_VECTOR) -> LoadedModel:
        """Pinocchio's ``(model, data, visual_model)`` of the URDF (:func:`gaitdyn.models.load`)."""
        return load(self.urdf, gravity=gravity)

    def save(self, path) -> None:
        """Write the URDF to ``path`` (atomically)."""
        from gaitdyn.io import atomic_write

        with atomic_write(path) as fh:
            fh.write(self.urdf)


@dataclass(frozen=True)
class Subject:
    """A person's size and the anthropometric table that scales to it.

    ``height`` (m), ``mass`` (kg), ``sex`` and ``table`` are those of
    :func:`gaitdyn.anthropometry.segment_parameters`, checked on creation (a
    :class:`~gaitdyn.errors.SubjectParameterError` names the one outside what gaitdyn accepts).

    Examples
    --------
    >>> import gaitdyn as gd
    >>> s = gd.Subject(1.80, 72.6, "male")
    >>> round(s.parameters["thigh"].mass, 3) == round(gd.segment_parameters(1.80, 72.6)["thigh"].mass, 3)
    True
    >>> model, data, visual = s.model("body7").load()
    >>> model.nq
    10
    """

    height: float
    mass: float
    sex: str = "male"
    table: str = "de_leva"

    def __post_init__(self):
        check_subject(self.height, self.mass, self.sex, self.table)

    @cached_property
    def parameters(self) -> SubjectParameters:
        """Per-segment mass, length, CoM and inertia (:func:`gaitdyn.anthropometry.segment_parameters`)."""
        return segment_parameters(self.height, self.mass, self.sex, self.table)

    def model(self, name: str = "body7", **options) -> SubjectModel:
        """The subject's ``leg3``, ``body5`` or ``body7`` model (``options`` go to the builder, e.g. ``side``)."""
        if name not in SUBJECT_MODELS:
            raise SubjectParameterError(f"model must be one of {', '.join(SUBJECT_MODELS)}, got {name!r}")
        return SubjectModel(name, SUBJECT_MODELS[name](self.parameters, **options))
