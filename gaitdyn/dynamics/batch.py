"""Thin batched wrappers over Pinocchio: ABA, CRBA, nonlinear effects, energies, whole-body CoM, frame positions.

Each takes arrays with time on the first axis (q: N x nq, v and a: N x nv) and loops once over
frames with one Pinocchio call per frame into a preallocated array. They work on any Pinocchio
model (not only the planar ones). SI units: kg, m, s, N, N m, J.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from gaitdyn.dynamics.contacts import contact_generalized_forces
from gaitdyn.dynamics.frames import as_frames


def _qv(model, q, v=None, vname="v"):
    q = as_frames("q", q, model.nq)
    if v is None:
        return q, None
    return q, as_frames(vname, v, model.nv, q.shape[0])


def _per_frame(model, algorithm, shape, *frames):
    """``algorithm(model, data, f[i] for f in frames)`` for every frame ``i``, into an (N, *shape) array."""
    data = model.createData()
    n = frames[0].shape[0]
    out = np.empty((n, *shape))
    for i in range(n):
        out[i] = algorithm(model, data, *(f[i] for f in frames))
    return out


def forward_dynamics(model: pin.Model, q, v, tau, contacts=()) -> np.ndarray:
    """Accelerations from torques by the articulated-body algorithm (``pin.aba``), per frame.

    Parameters
    ----------
    model : pinocchio.Model
    q : array_like, shape (N, nq)
    v : array_like, shape (N, nv)
    tau : array_like, shape (N, nv)
        Generalized forces, N m for revolute joints (0 for an unactuated root).
    contacts : sequence of ContactLoad
        External loads, world coordinates (added as ``J^T w``, see :mod:`gaitdyn.dynamics.contacts`).

    Returns
    -------
    numpy.ndarray, shape (N, nv)
        ``a``, with ``M(q) a + h(q, v) = tau + sum J^T w``.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0)), gravity=(0, -10.0, 0)).model
    >>> a = forward_dynamics(model, [[0, 1, 1, 0, 0, 0]], np.zeros((1, 5)), np.zeros((1, 5)))
    >>> (a.round(6) + 0.0).tolist()  # a free-falling straight leg
    [[0.0, -10.0, 0.0, 0.0, 0.0]]
    """
    q, v = _qv(model, q, v)
    tau = as_frames("tau", tau, model.nv, q.shape[0])
    if contacts:
        tau = tau + contact_generalized_forces(model, q, contacts)
    return _per_frame(model, pin.aba, (model.nv,), q, v, tau)


def mass_matrix(model: pin.Model, q) -> np.ndarray:
    """Joint-space inertia matrices (``pin.crba``), full and symmetric, shape (N, nv, nv).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> M = mass_matrix(model, [[0, 1, 1, 0, 0, 0]])
    >>> bool(np.allclose(M[0], M[0].T)), round(float(M[0, 0, 0]), 4)  # total mass on x
    (True, 14.895)
    """
    q, _ = _qv(model, q)
    out = _per_frame(model, pin.crba, (model.nv, model.nv), q)
    upper = np.triu(out)
    return upper + np.swapaxes(np.triu(out, 1), 1, 2)


def nonlinear_effects(model: pin.Model, q, v) -> np.ndarray:
    """Coriolis, centrifugal and gravity terms ``h(q, v)`` (``pin.nonLinearEffects``), (N, nv).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0)), gravity=(0, -10.0, 0)).model
    >>> h = nonlinear_effects(model, [[0, 1, 1, 0, 0, 0]], np.zeros((1, 5)))
    >>> round(float(h[0, 1]), 3)  # m g, N (g = 10 m/s^2 here)
    148.95
    """
    q, v = _qv(model, q, v)
    return _per_frame(model, pin.nonLinearEffects, (model.nv,), q, v)


def kinetic_energy(model: pin.Model, q, v) -> np.ndarray:
    """Kinetic energy per frame, J (``pin.computeKineticEnergy``), shape (N,).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> round(float(kinetic_energy(model, [[0, 1, 1, 0, 0, 0]], [[2.0, 0, 0, 0, 0]])[0]), 4)  # m v^2 / 2
    29.79
    """
    q, v = _qv(model, q, v)
    return _per_frame(model, pin.computeKineticEnergy, (), q, v)


def potential_energy(model: pin.Model, q) -> np.ndarray:
    """Gravitational potential energy per frame, J, zero at y = 0 (``pin.computePotentialEnergy``).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0)), gravity=(0, -10.0, 0)).model
    >>> pe = potential_energy(model, [[0, 1, 1, 0, 0, 0], [0, 2, 1, 0, 0, 0]])
    >>> round(float(pe[1] - pe[0]), 3)  # m g * 1 m
    148.95
    """
    q, _ = _qv(model, q)
    return _per_frame(model, pin.computePotentialEnergy, (), q)


class CenterOfMass(NamedTuple):
    """Whole-body CoM position (m), velocity (m/s) and acceleration (m/s^2), each (N, 3) or None."""

    position: np.ndarray
    velocity: np.ndarray | None
    acceleration: np.ndarray | None


def center_of_mass(model: pin.Model, q, v=None, a=None) -> CenterOfMass:
    """Whole-body centre of mass per frame, world axes (``pin.centerOfMass``).

    Parameters
    ----------
    model : pinocchio.Model
    q : array_like, shape (N, nq)
    v, a : array_like, shape (N, nv), optional
        Give ``v`` for the velocity, ``v`` and ``a`` for the acceleration too.

    Returns
    -------
    CenterOfMass

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> com = center_of_mass(model, [[0, 1, 1, 0, 0, 0]], [[1.0, 0, 0, 0, 0]])
    >>> com.velocity.round(6).tolist(), com.acceleration
    ([[1.0, 0.0, 0.0]], None)
    """
    q, v = _qv(model, q, v)
    n = q.shape[0]
    if a is not None:
        if v is None:
            raise ValueError("give v with a")
        a = as_frames("a", a, model.nv, n)
    data = model.createData()
    pos = np.empty((n, 3))
    vel = np.empty((n, 3)) if v is not None else None
    acc = np.empty((n, 3)) if a is not None else None
    com = pin.centerOfMass
    for i in range(n):
        if a is not None:
            com(model, data, q[i], v[i], a[i], False)
            acc[i] = data.acom[0]
            vel[i] = data.vcom[0]
        elif v is not None:
            com(model, data, q[i], v[i], False)
            vel[i] = data.vcom[0]
        else:
            com(model, data, q[i], False)
        pos[i] = data.com[0]
    return CenterOfMass(pos, vel, acc)


def frame_positions(model: pin.Model, q, *frames: str) -> np.ndarray:
    """World positions of the model's ``frames`` per configuration (one forward-kinematics pass each).

    Parameters
    ----------
    model : pinocchio.Model
    q : array_like, shape (N, nq)
    *frames : str
        Frame names.

    Returns
    -------
    ndarray, shape (N, len(frames), 3)
        m.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> from gaitdyn.models import leg3, load
    >>> model = load(leg3(segment_parameters(1.8, 75.0))).model
    >>> frame_positions(model, [[0, 1, 1, 0, 0, 0]], "universe").tolist()
    [[[0.0, 0.0, 0.0]]]
    """
    q = as_frames("q", q, model.nq)
    fids = [model.getFrameId(f) for f in frames]

    def placements(model, data, qi):
        pin.forwardKinematics(model, data, qi)
        return [pin.updateFramePlacement(model, data, fid).translation for fid in fids]

    return _per_frame(model, placements, (len(fids), 3), q)
