"""Closing the loop: forward simulations of body5 and body7 driven by inverse-dynamics torques.

Both simulations start on the recorded state at ``t_start`` and integrate with a fixed-step
classical Runge-Kutta (RK4, step ``dt``); the recorded kinematics (a :class:`RecordedCycle`) are
evaluated at the integrator's own stage times, and inverse dynamics there gives the driving
torques, so that a simulation started on the record stays on it up to integration error and the
growth of that error (both models are unstable: inverted pendulums).

body5 (:func:`simulate_body5`)
    The pinned 5-DOF body (:class:`~gaitdyn.active.body5.PinnedBody5`), stance foot set by the
    recorded foot strikes (the stance of a whole step is that at its start: the support changes
    on the step grid). Torques ``T`` (N m, conjugate to the absolute angles) by RNEA of the pinned
    chain. Its state is body5's absolute segment angles, continuous through support changes.

body7 (:func:`simulate_body7`)
    The floating-base body7. Inputs, as OpenSim's residual actuators do: the joint moments and the
    root residual (``Fx, Fy`` world axes, ``Mz`` about the root) of
    :func:`gaitdyn.dynamics.inverse_dynamics`, plus the measured ground reactions
    (:class:`~gaitdyn.dynamics.ContactLoad`, at the measured centre of pressure, on the feet).
    State: the root's world position and the seven absolute angles.

Feedback (``feedback=(f, zeta)``)
    A PD term on the recorded path, scaled by the mass matrix so that each coordinate's error
    obeys ``e'' + 2 zeta w e' + w^2 e = 0`` (w = 2 pi f) for small errors:
    ``T_fb = D(phi) (w^2 (phi_ref - phi) + 2 zeta w (phidot_ref - phidot))`` (body5) and
    ``tau_fb = M(q) (w^2 dq + 2 zeta w (v_ref - v))`` (body7, ``dq = pin.difference(q, q_ref)``).
    Its size is reported (:attr:`Tracking.feedback_ratio`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from gaitdyn.active.body5 import PinnedBody5
from gaitdyn.dynamics import (
    InverseDynamics,
    contact_generalized_forces,
    q_to_segments,
    segment_accelerations_to_a,
    segment_names,
    segment_velocities_to_v,
    segments_to_q,
)
from gaitdyn.models import body5, load


@dataclass(frozen=True)
class Tracking:
    """A simulation against the record.

    Attributes
    ----------
    time : numpy.ndarray, shape (N,)
        s (step boundaries).
    names : tuple of str
        Segments, columns of the angle arrays.
    simulated, recorded : numpy.ndarray, shape (N, n)
        Absolute segment angles, rad; ``simulated`` is NaN from where a simulation diverged.
    feedback_ratio : float
        RMS of the feedback torques over the RMS of the inverse-dynamics torques (0 open loop).
    """

    time: np.ndarray
    names: tuple
    simulated: np.ndarray
    recorded: np.ndarray
    feedback_ratio: float

    def rms_deg(self, duration: float | None = None) -> float:
        """RMS over all segments of the simulated minus recorded angles, deg, over the first ``duration`` s.

        Examples
        --------
        >>> t = Tracking(np.arange(3.0), ("a",), np.zeros((3, 1)), np.full((3, 1), np.radians(1.0)), 0.0)
        >>> round(t.rms_deg(), 6)
        1.0
        """
        sel = slice(None) if duration is None else self.time <= self.time[0] + duration + 1e-9
        return float(np.degrees(np.sqrt(np.mean((self.simulated[sel] - self.recorded[sel]) ** 2))))

    def time_to(self, threshold_deg: float = 1.0) -> float:
        """Time (s from the start) when some angle error first exceeds ``threshold_deg``; inf if never.

        Examples
        --------
        >>> t = Tracking(np.arange(3.0), ("a",), np.radians([[0.0], [0.5], [2.0]]), np.zeros((3, 1)), 0.0)
        >>> t.time_to(1.0)
        2.0
        """
        with np.errstate(invalid="ignore"):
            bad = ~(np.degrees(np.abs(self.simulated - self.recorded)).max(axis=1) <= threshold_deg)
        return float(self.time[np.argmax(bad)] - self.time[0]) if bad.any() else float("inf")

    def max_deg(self) -> float:
        """Largest absolute angle error, deg (NaN once a simulation has diverged)."""
        return float(np.degrees(np.abs(self.simulated - self.recorded).max()))


def _window(gait, t_start, t_end, dt):
    t0 = gait.t_start if t_start is None else t_start
    t1 = gait.t_end if t_end is None else t_end
    n = max(1, int(round((t1 - t0) / dt)))
    return t0 + dt * np.arange(n + 1)


def _rk4(f, x, t, dt, step):
    k1 = f(x, t, step, 0)
    k2 = f(x + 0.5 * dt * k1, t + 0.5 * dt, step, 1)
    k3 = f(x + 0.5 * dt * k2, t + 0.5 * dt, step, 1)
    k4 = f(x + dt * k3, t + dt, step, 2)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def _stage_times(times, dt):
    """(n_steps, 3) the RK4 stage times t, t + dt/2, t + dt of each step."""
    return times[:-1, None] + dt * np.array([0.0, 0.5, 1.0])[None]


def simulate_body5(gait, *, t_start: float | None = None, t_end: float | None = None, dt: float = 0.002,
                   feedback: tuple[float, float] | None = None) -> Tracking:
    """Forward-simulate the pinned body5 with the inverse-dynamics torques of a recorded cycle.

    Parameters
    ----------
    gait : RecordedCycle
    t_start, t_end : float, optional
        s; default the cycle's.
    dt : float
        RK4 step, s.
    feedback : (float, float), optional
        ``(f Hz, zeta)`` of the PD term (module docstring); None: open loop.

    Returns
    -------
    Tracking
        Columns: body5's segments (hat, thigh_l, shank_l, thigh_r, shank_r).

    Examples
    --------
    >>> tr = simulate_body5(recorded_cycle("walk.c3d"), feedback=(2.0, 1.0))  # doctest: +SKIP
    >>> tr.rms_deg() < 2  # doctest: +SKIP
    True
    """
    times = _window(gait, t_start, t_end, dt)
    m5 = load(body5(gait.moments.params)).model
    pinned = {k: PinnedBody5(m5, k) for k in ("r", "l")}
    names = segment_names(m5)
    stage = _stage_times(times, dt)
    flat = stage.ravel()
    ref = [gait.segment_angles(flat, names, nu).reshape(stage.shape + (5,)) for nu in (0, 1, 2)]
    stance = gait.stance(times[:-1])
    torques = np.empty(stage.shape + (5,))
    for k, p in pinned.items():
        rows = stance == k
        if rows.any():
            torques[rows] = p.inverse(*(p.phi_from_body5(r[rows].reshape(-1, 5)) for r in ref)).reshape(-1, 3, 5)
    w = None if feedback is None else 2 * np.pi * feedback[0]
    fb_sq, id_sq = [0.0], [float(np.mean(torques ** 2))]

    def rhs(x, t, step, j):
        p = pinned[stance[step]]
        phi, phidot = p.phi_from_body5(x[:5]), p.phi_from_body5(x[5:])
        T = torques[step, j].copy()
        if w is not None:
            e = p.phi_from_body5(ref[0][step, j]) - phi
            ed = p.phi_from_body5(ref[1][step, j]) - phidot
            D, _, _ = p.dynamics(phi, phidot)
            fb = D @ (w * w * e + 2 * feedback[1] * w * ed)
            fb_sq.append(float(np.mean(fb ** 2)))
            T += fb
        return np.concatenate([x[5:], p.body5_from_phi(p.forward(phi, phidot, T))])

    x = np.concatenate([ref[0][0, 0], ref[1][0, 0]])
    out = [x[:5]]
    for i in range(len(times) - 1):
        x = _rk4(rhs, x, times[i], dt, i)
        out.append(x[:5])
    recorded = gait.segment_angles(times, names)
    ratio = float(np.sqrt(np.mean(fb_sq[1:]) / id_sq[0])) if len(fb_sq) > 1 else 0.0
    return Tracking(times, tuple(names), np.array(out), recorded, ratio)


def body7_torques(gait, times) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Recorded q, v, a of body7 and the generalized forces that reproduce them, at times ``times``.

    ``tau`` (N, nv) holds the inverse-dynamics joint moments (N m) in the revolute joints' slots
    and the root residual in the root's: ``R(theta)^T (Fx, Fy)`` (N, the root link's axes, as
    Pinocchio's planar joint takes it) and ``Mz`` (N m), so that with the ground loads
    ``gait.contacts(times)``, ``M a + h = tau + sum J^T w``.

    Examples
    --------
    >>> q, v, a, tau = body7_torques(recorded_cycle("walk.c3d"), [3.0])  # doctest: +SKIP
    """
    model = gait.model
    times = np.asarray(times, float)
    root, ang = gait.kinematics(times)
    rv, om = gait.kinematics(times, 1)
    ra, al = gait.kinematics(times, 2)
    q = segments_to_q(model, root, ang)
    v = segment_velocities_to_v(model, ang, rv, om)
    a = segment_accelerations_to_a(model, ang, rv, om, ra, al)
    res = InverseDynamics(model)(q, v, a, gait.contacts(times))
    tau = np.zeros_like(v)
    c, s = q[:, 2], q[:, 3]
    tau[:, 0] = c * res.residual[:, 0] + s * res.residual[:, 1]
    tau[:, 1] = -s * res.residual[:, 0] + c * res.residual[:, 1]
    tau[:, 2] = res.residual[:, 2]
    for j, name in enumerate(res.joint_names):
        tau[:, model.joints[model.getJointId(name)].idx_v] = res.moments[:, j]
    return q, v, a, tau


def simulate_body7(gait, *, t_start: float | None = None, t_end: float | None = None, dt: float = 0.001,
                   feedback: tuple[float, float] | None = None) -> Tracking:
    """Forward-simulate the floating body7 with ID moments, root residuals and measured ground loads.

    Parameters and returns as :func:`simulate_body5` (default step 1 ms: the stance foot, light and
    loaded by the full ground reaction, needs it); the columns are body7's segments.

    Examples
    --------
    >>> tr = simulate_body7(recorded_cycle("walk.c3d"), t_end=3.0)  # doctest: +SKIP
    """
    model, data = gait.model, gait.model.createData()
    times = _window(gait, t_start, t_end, dt)
    stage = _stage_times(times, dt)
    flat = stage.ravel()
    q_ref, v_ref, _, tau = body7_torques(gait, flat)
    loads = gait.contacts(flat)
    w = None if feedback is None else 2 * np.pi * feedback[0]
    nj = model.nq - 4
    fb_sq = []

    # State z = (x, y, theta, joint angles) with x, y = q[0:2] (Pinocchio's planar root stores the
    # world position of a root placed at the origin) and its rates zdot = (R v[0:2], v[2:]).
    def to_qv(z):
        c, s = np.cos(z[2]), np.sin(z[2])
        q = np.concatenate([z[:2], [c, s], z[3:3 + nj]])
        zd = z[3 + nj:]
        v = np.concatenate([[c * zd[0] + s * zd[1], -s * zd[0] + c * zd[1]], zd[2:]])
        return q, v, c, s

    def rhs(x, t, step, j):
        i = 3 * step + j
        q, v, c, s = to_qv(x)
        one = [type(ld)(ld.frame, ld.force[i:i + 1], ld.cop[i:i + 1], ld.moment[i:i + 1]) for ld in loads]
        u = tau[i] + contact_generalized_forces(model, q[None], one)[0]
        if w is not None:
            M = pin.crba(model, data, q)
            M = np.triu(M) + np.triu(M, 1).T
            fb = M @ (w * w * pin.difference(model, q, q_ref[i]) + 2 * feedback[1] * w * (v_ref[i] - v))
            fb_sq.append(float(np.mean(fb ** 2)))
            u = u + fb
        a = pin.aba(model, data, q, v, u)
        lin = a[:2] - v[2] * np.array([v[1], -v[0]])  # a[0:2] = R^T pdd + w (v_y, -v_x)
        pdd = np.array([c * lin[0] - s * lin[1], s * lin[0] + c * lin[1]])
        return np.concatenate([x[3 + nj:], pdd, a[2:]])

    q0 = q_ref[0]
    theta0 = np.arctan2(q0[3], q0[2])
    c0, s0 = q0[2], q0[3]
    v0 = v_ref[0]
    x = np.concatenate([q0[:2], [theta0], q0[4:], [c0 * v0[0] - s0 * v0[1], s0 * v0[0] + c0 * v0[1]], v0[2:]])
    qs = [to_qv(x)[0]]
    with np.errstate(all="ignore"):
        for i in range(len(times) - 1):
            x = _rk4(rhs, x, times[i], dt, i)
            if not np.isfinite(x).all() or np.abs(x).max() > 1e6:
                break  # diverged: the rest stays NaN
            qs.append(to_qv(x)[0])
    simulated = np.full((len(times), len(gait.names)), np.nan)
    simulated[:len(qs)] = q_to_segments(model, np.array(qs))[1]
    ratio = float(np.sqrt(np.mean(fb_sq) / np.mean(tau ** 2))) if fb_sq else 0.0
    return Tracking(times, tuple(gait.names), simulated, gait.angles(times), ratio)
