"""A solved periodic gait: states, torques and contact loads at the nodes, and their resampling.

A :class:`WalkingSolution` holds one symmetric half stride on its collocation nodes (from
:mod:`gaitdyn.optimal.collocation`). :meth:`WalkingSolution.full_stride` appends the mirrored half
(legs swapped, pelvis advanced), and :meth:`WalkingSolution.resample` repeats that stride for any
number of strides at any rate: positions and rates by cubic Hermite interpolation of the nodes'
positions, rates and accelerations, and accelerations, joint torques, contact forces and contact
points linearly between the nodes, as the trapezoidal collocation assumes them. (Recomputing
the stiff contact forces on the interpolated positions instead would add a node-to-node ripple
that the solution does not have.)

Sign conventions: joint torques are Pinocchio's ``tau`` (proximal on distal segment, CCW about
+Z seen from the right, N m); ground reaction forces act on the foot, world axes (x forward, y
up), N; the centre of pressure lies on the ground (``y = 0``) where the foot's resultant force,
applied alone, has the same moment as its contact points' forces.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicHermiteSpline

from gaitdyn.errors import FileFormatError, InputShapeError
from gaitdyn.io import atomic_write
from gaitdyn.optimal.casadi_dynamics import to_pinocchio
from gaitdyn.trajectory import Trajectory

SIDES = ("r", "l")


@dataclass(frozen=True)
class FootLoads:
    """Per-foot ground reaction and centre of pressure.

    Attributes
    ----------
    force : dict of str to numpy.ndarray, shape (N, 2)
        ``"r"``, ``"l"``: (Fx, Fy) on the foot, N, world.
    cop : dict of str to numpy.ndarray, shape (N,)
        x of the centre of pressure, m (NaN where the foot carries less than 1 N).
    """

    force: dict
    cop: dict


@dataclass
class Samples:
    """A gait sampled at given times (see :meth:`WalkingSolution.resample`).

    Attributes
    ----------
    time : numpy.ndarray, shape (N,)
        s.
    s, sd, sdd : numpy.ndarray, shape (N, ns)
        Minimal coordinates ``[x, y, theta, joints]`` (m, rad) and their derivatives.
    tau : numpy.ndarray, shape (N, n_joints)
        Joint torques, N m.
    point_forces : numpy.ndarray, shape (N, n_points, 2)
        (Fx, Fy) of each contact frame, N.
    points : numpy.ndarray, shape (N, n_points, 2)
        World (x, y) of each contact frame, m.
    frames : tuple of str
        The contact frames.
    """

    time: np.ndarray
    s: np.ndarray
    sd: np.ndarray
    sdd: np.ndarray
    tau: np.ndarray
    point_forces: np.ndarray
    points: np.ndarray
    frames: tuple

    def pinocchio(self):
        """Pinocchio's ``(q, v, a)`` of these samples (see :func:`~gaitdyn.optimal.casadi_dynamics.to_pinocchio`)."""
        return to_pinocchio(self.s, self.sd, self.sdd)

    def foot_loads(self, threshold: float = 1.0) -> FootLoads:
        """Resultant ground reaction and CoP of each foot (CoP NaN where ``Fy < threshold`` N)."""
        force, cop = {}, {}
        for side in SIDES:
            idx = [i for i, f in enumerate(self.frames) if f.endswith(f"_{side}")]
            f, p = self.point_forces[:, idx], self.points[:, idx]
            total = f.sum(axis=1)
            moment = (p[..., 0] * f[..., 1] - p[..., 1] * f[..., 0]).sum(axis=1)
            with np.errstate(invalid="ignore", divide="ignore"):
                cop[side] = np.where(total[:, 1] >= threshold, moment / total[:, 1], np.nan)
            force[side] = total
        return FootLoads(force, cop)


@dataclass
class WalkingSolution:
    """One symmetric half stride solved by collocation, and what is derived from it.

    Attributes
    ----------
    kind : str
        ``"tracking"`` or ``"predictive"``.
    urdf : str
        The model's URDF text.
    speed : float
        Average speed, m/s.
    nodes : Samples
        The half stride at its collocation nodes (``nodes.time`` from 0 to ``duration``).
    stats : dict
        IPOPT's ``iterations``, ``solve_time_s``, ``status`` and ``objective``.
    problem : HalfStride
        The problem's structure (node function, mirror map), for resampling.

    Examples
    --------
    >>> sol = solve_tracking(segment_parameters(1.80, 72.6, "male"), 1.3)  # doctest: +SKIP
    >>> walk = sol.resample(n_strides=3, rate=100.0)                        # doctest: +SKIP
    """

    kind: str
    urdf: str
    speed: float
    nodes: Samples
    stats: dict
    problem: object = field(repr=False)

    @classmethod
    def from_nodes(cls, kind: str, urdf: str, problem, speed: float, s, sd, sdd, duration: float,
                   stats: dict) -> WalkingSolution:
        """The solution whose half stride has the node states ``s, sd, sdd`` (n_nodes, ns) over ``duration`` s.

        Torques, contact forces and contact points are evaluated from the states by ``problem``'s node
        function (:class:`~gaitdyn.optimal.collocation.HalfStride`), as the solver saw them.
        """
        s, sd, sdd = (np.asarray(x, float) for x in (s, sd, sdd))
        _, tau, forces, points = problem.evaluate(s, sd, sdd)
        npts = len(problem.frames)
        nodes = Samples(np.linspace(0.0, float(duration), problem.n_nodes), s, sd, sdd, tau,
                        forces.reshape(-1, npts, 2), points.reshape(-1, npts, 2), problem.frames)
        return cls(kind, urdf, float(speed), nodes, dict(stats), problem)

    def save(self, path) -> None:
        """Write the solution's node states and what rebuilds it (``.npz``; :meth:`load` reads it back).

        Examples
        --------
        >>> sol.save("walk.npz")                                   # doctest: +SKIP
        >>> WalkingSolution.load("walk.npz").stride_time == sol.stride_time  # doctest: +SKIP
        True
        """
        n = self.nodes
        meta = {"kind": self.kind, "speed": self.speed, "duration": self.duration, "n_nodes": len(n.time),
                "stats": self.stats}
        with atomic_write(Path(path), "wb") as fh:
            np.savez_compressed(fh, s=n.s, sd=n.sd, sdd=n.sdd, urdf=np.array(self.urdf),
                                meta=np.array(json.dumps(meta)))

    @classmethod
    def load(cls, path) -> WalkingSolution:
        """A solution written by :meth:`save` (its problem rebuilt from the stored URDF).

        Raises
        ------
        FileFormatError
            Not such a file.
        """
        from gaitdyn.models import load
        from gaitdyn.optimal.collocation import HalfStride

        try:
            with np.load(Path(path), allow_pickle=False) as z:
                s, sd, sdd, urdf, meta = z["s"], z["sd"], z["sdd"], str(z["urdf"]), json.loads(str(z["meta"]))
        except (OSError, ValueError, KeyError) as exc:
            raise FileFormatError(f"{path}: not a saved walking solution ({exc})") from exc
        problem = HalfStride(load(urdf).model, n_nodes=int(meta["n_nodes"]))
        return cls.from_nodes(meta["kind"], urdf, problem, meta["speed"], s, sd, sdd, meta["duration"], meta["stats"])

    @property
    def duration(self) -> float:
        """Half-stride duration, s."""
        return float(self.nodes.time[-1])

    @property
    def stride_time(self) -> float:
        """Stride duration, s."""
        return 2.0 * self.duration

    @property
    def stride_length(self) -> float:
        """Stride length, m."""
        return self.speed * self.stride_time

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Columns of ``tau`` and of ``s[:, 3:]``."""
        return self.problem.tree.joint_names

    @property
    def mass(self) -> float:
        """Body mass, kg."""
        return self.problem.mass

    def _mirror(self, arr_s):
        return arr_s @ self.problem.mirror.T

    def full_stride(self) -> Samples:
        """The whole stride on the nodes: this half, then the mirrored half (2N - 1 samples)."""
        n = self.nodes
        T = self.duration
        M = self.problem.mirror
        jm = M[3:, 3:]
        s2 = self._mirror(n.s)
        s2[:, 0] += self.speed * T
        frame_swap = [n.frames.index(self._swap(f)) for f in n.frames]
        cat = np.concatenate
        return Samples(
            time=cat([n.time, n.time[1:] + T]),
            s=cat([n.s, s2[1:]]), sd=cat([n.sd, self._mirror(n.sd)[1:]]), sdd=cat([n.sdd, self._mirror(n.sdd)[1:]]),
            tau=cat([n.tau, (n.tau @ jm.T)[1:]]),
            point_forces=cat([n.point_forces, n.point_forces[1:, frame_swap]]),
            points=cat([n.points, (n.points[:, frame_swap] + [self.speed * T, 0.0])[1:]]), frames=n.frames)

    @staticmethod
    def _swap(frame: str) -> str:
        return frame[:-1] + ("l" if frame.endswith("r") else "r")

    def resample(self, n_strides: int = 1, rate: float = 100.0, *, start: float = 0.0) -> Samples:
        """The periodic gait over ``n_strides`` strides at ``rate`` Hz (see the module docstring).

        Parameters
        ----------
        n_strides : int
            Strides to generate (the stride is repeated, the pelvis advancing by the stride length).
        rate : float
            Samples per second.
        start : float
            Time of the first sample from the solution's start (right heel strike region), s.

        Returns
        -------
        Samples
            Times from ``start`` on (see the module docstring for the interpolation).
        """
        if n_strides < 1 or not (np.isfinite(rate) and rate > 0):
            raise InputShapeError(f"need n_strides >= 1 and a positive rate, got {n_strides}, {rate}")
        full = self.full_stride()
        Ts = self.stride_time
        t = start + np.arange(int(np.floor(n_strides * Ts * rate + 1e-9)) + 1) / rate
        k, tau_in = np.divmod(t, Ts)
        s_spline = CubicHermiteSpline(full.time, full.s, full.sd, axis=0)
        v_spline = CubicHermiteSpline(full.time, full.sd, full.sdd, axis=0)
        s = s_spline(tau_in)
        s[:, 0] += k * self.stride_length
        sd = v_spline(tau_in)
        x = k * self.stride_length

        def lin(arr):
            flat = arr.reshape(len(full.time), -1)
            return np.column_stack([np.interp(tau_in, full.time, c) for c in flat.T]).reshape((-1, *arr.shape[1:]))

        points = lin(full.points)
        points[..., 0] += x[:, None]
        return Samples(t, s, sd, lin(full.sdd), lin(full.tau), lin(full.point_forces), points, full.frames)

    def to_trajectory(self, n_strides: int = 2, rate: float = 100.0) -> Trajectory:
        """A :class:`~gaitdyn.trajectory.Trajectory` (what the replay reads) with per-foot loads on ``sole_s``."""
        smp = self.resample(n_strides, rate)
        q, _, _ = to_pinocchio(smp.s, smp.sd)
        loads = smp.foot_loads()
        model = self.problem.model
        data = model.createData()
        pin.framesForwardKinematics(model, data, pin.neutral(model))
        forces, cops = {}, {}
        for side in SIDES:
            z = data.oMf[model.getFrameId(f"sole_{side}")].translation[2]  # the foot's lateral offset
            f = np.column_stack([loads.force[side], np.zeros(len(q))])
            unloaded = np.isnan(loads.cop[side])
            f[unloaded] = np.nan
            cop = np.column_stack([loads.cop[side], np.zeros(len(q)), np.full(len(q), z)])
            forces[f"sole_{side}"], cops[f"sole_{side}"] = f, cop
        return Trajectory(self.urdf, smp.time, q, forces, cops)
