"""Motion capture: file formats, marker sets, cleaning, events and planar kinematics.

Modules: :mod:`~gaitdyn.mocap.trial` (the :class:`Trial` container), :mod:`~gaitdyn.mocap.c3d`,
:mod:`~gaitdyn.mocap.opensim` (TRC/MOT/STO), :mod:`~gaitdyn.mocap.frames` (lab → ISB axes),
:mod:`~gaitdyn.mocap.markersets`, :mod:`~gaitdyn.mocap.gaps`, :mod:`~gaitdyn.mocap.events`,
:mod:`~gaitdyn.mocap.kinematics`. Filtering and derivatives are in :mod:`gaitdyn.processing`.
"""

from gaitdyn.mocap.trial import Event, ForcePlate, Trial

__all__ = ["Event", "ForcePlate", "Trial"]
