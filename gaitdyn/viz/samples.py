"""Synthetic trajectories for trying the replay and the plots (and for their tests and examples).

They are kinematically plausible, not measured: sinusoidal joint angles at a 1-Hz stride, the
pelvis height set so that the lowest foot point touches the ground, and a ground reaction force of
body weight shared by the feet in contact, applied under the ankle.

Examples
--------
>>> walk = body7_walk(duration=1.0, rate=50.0)
>>> walk.q.shape, sorted(walk.forces)
((51, 10), ['sole_l', 'sole_r'])
>>> compass_swing(duration=1.0, rate=50.0).q.shape
(51, 2)
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from gaitdyn.anthropometry import segment_parameters
from gaitdyn.conventions import GRAVITY as G
from gaitdyn.models import body7, compass, load
from gaitdyn.trajectory import Trajectory


def body7_walk(*, duration: float = 2.0, rate: float = 100.0, speed: float = 1.3, height: float = 1.80,
               mass: float = 72.6, sex: str = "male", slope: float = 0.0) -> Trajectory:
    """A body7 subject walking forward at ``speed`` m/s with sinusoidal joint angles (1-Hz stride)."""
    urdf = body7(segment_parameters(height, mass, sex))
    model, data, _ = load(urdf)
    t = np.arange(int(round(duration * rate)) + 1) / rate
    phase = 2 * np.pi * t
    q = np.tile(pin.neutral(model), (len(t), 1))
    angles = {
        "hip_r": 0.35 * np.sin(phase), "hip_l": -0.35 * np.sin(phase),
        "knee_r": -0.30 * (1 - np.cos(phase + 0.9)), "knee_l": -0.30 * (1 - np.cos(phase + 0.9 + np.pi)),
        "ankle_r": 0.15 * np.sin(phase + 2.0), "ankle_l": 0.15 * np.sin(phase + 2.0 + np.pi),
    }
    for name, values in angles.items():
        q[:, model.joints[model.getJointId(name)].idx_q] = values
    q[:, 0] = speed * t
    trunk = 0.05 * np.sin(2 * phase)  # a little forward lean oscillation of the HAT
    q[:, 2], q[:, 3] = np.cos(trunk), np.sin(trunk)
    soles = {s: [model.getFrameId(f"{p}_{s}") for p in ("heel", "toe")] for s in ("r", "l")}
    lowest = {s: np.empty(len(t)) for s in soles}
    under_ankle = {s: np.empty((len(t), 3)) for s in soles}
    for k in range(len(t)):
        pin.framesForwardKinematics(model, data, q[k])
        for s, ids in soles.items():
            lowest[s][k] = min(data.oMf[i].translation[1] for i in ids)
            under_ankle[s][k] = data.oMf[model.getFrameId(f"sole_{s}")].translation
    drop = np.minimum(lowest["r"], lowest["l"])
    q[:, 1] -= drop  # the lowest point of either foot on the ground (y = 0)
    in_contact = {s: (lowest[s] - drop) < 0.01 for s in soles}
    n_contact = sum(in_contact.values())
    total = float(sum(i.mass for i in model.inertias))
    forces, cops = {}, {}
    for s in soles:
        f = np.full((len(t), 3), np.nan)
        share = np.where(in_contact[s], total * G / np.maximum(n_contact, 1), np.nan)
        f[:, 1] = share * (1 + 0.15 * np.sin(2 * phase))
        f[:, 0] = 0.1 * share * np.sin(phase)
        f[:, 2] = 0.0 * share
        cop = under_ankle[s] - np.c_[np.zeros(len(t)), drop, np.zeros(len(t))]
        cop[:, 1] = 0.0
        cop[~in_contact[s]] = np.nan
        forces[f"sole_{s}"], cops[f"sole_{s}"] = f, cop
    return Trajectory(urdf, t, q, forces=forces, cops=cops, slope=slope)


def compass_swing(*, duration: float = 2.0, rate: float = 100.0, slope: float = 0.05) -> Trajectory:
    """The compass walker rocking over its stance foot while swinging its other leg (1-Hz cycle)."""
    t = np.arange(int(round(duration * rate)) + 1) / rate
    theta_st = 0.3 * np.cos(2 * np.pi * t)
    q = np.c_[theta_st, -2 * theta_st]
    return Trajectory(compass(), t, q, slope=slope)
