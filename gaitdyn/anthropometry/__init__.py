"""Anthropometric tables and their scaling to a subject (de Leva 1996; Dempster via Winter 2009).

>>> from gaitdyn.anthropometry import segment_parameters
>>> p = segment_parameters(1.80, 72.6, "male")
>>> sorted(p.segments)
['foot', 'hat', 'shank', 'thigh']
"""

from gaitdyn.anthropometry.scaling import (
    DE_LEVA_REFERENCE,
    HEIGHT_RANGE,
    MASS_RANGE,
    SEXES,
    TABLES,
    Segment,
    SubjectParameters,
    check_subject,
    segment_parameters,
)

__all__ = [
    "DE_LEVA_REFERENCE",
    "HEIGHT_RANGE",
    "MASS_RANGE",
    "SEXES",
    "TABLES",
    "Segment",
    "SubjectParameters",
    "check_subject",
    "segment_parameters",
]
