"""Multiport (bond-graph) models of planar chains: the seed's 3-link leg (Fig. 6) and 7-link body (Fig. 11).

Generalized coordinates (the seed's, eq. 9 and 12): the absolute angle ``theta_s`` of every
segment ``s`` (of its link frame, 0 when standing, counter-clockwise about +Z) and, for a floating
base, the world position ``(x, y)`` of the root joint. The generalized velocities ``u = dq/dt`` are
the flows of the *generalized 1-junctions* ``1_xdot``, ``1_ydot`` and ``1_w_<segment>``.

The graph, per segment ``s``:

- ``I_w_<s>`` (the rotational inertia ``Izz``) on ``1_w_<s>``: the angular velocity is a
  generalized flow;
- for each translational component ``c`` of the CoM velocity, a 0-junction ``0_v<c>_<s>`` that
  sums the contributions of the row ``v_c = sum_k T_ck(q) u_k`` of the kinematic transform (eq. 10,
  13): one MTF ``T_<c>_<s>_<j>`` from ``1_w_<j>`` for each segment ``j`` from the root to ``s`` whose
  lever arm is not zero (modulus ``rho cos(theta_j + alpha)``, the derivative of ``R(theta_j) r``),
  and a unit bond from ``1_<c>dot`` for a floating base; then a 1-junction ``1_v<c>_<s>`` carrying
  the CoM velocity with the inertia ``I_v<c>_<s>`` (the mass) and, for ``c = y``, gravity
  ``Se`` ``g_<s>`` (``-m g``);
- for the joint to its parent (not the root), the relative rate ``theta_s - theta_parent`` on
  ``1_<joint>`` through ``0_<joint>``, with the joint torque ``Se`` ``tau_<joint>`` on it.

The root carries ``tau_root`` on ``1_w_<root>`` (the hip moment of a pinned leg, the root moment of
a floating base) and, floating, the world forces ``F_root_x``, ``F_root_y`` on ``1_xdot``,
``1_ydot``. Those sources are the graph's inputs, in that order.

Pinocchio's models (:mod:`gaitdyn.models.subject`) use relative joint angles and a planar root
whose linear velocity is in the root link's frame; :meth:`PlanarChain.from_pinocchio`,
:meth:`PlanarChain.to_pinocchio`, :meth:`PlanarChain.accelerations_to_pinocchio` and
:meth:`PlanarChain.inputs_from_pinocchio` convert.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitdyn.bondgraph.equations import MassMatrixEquations, _batch, _batches, _out
from gaitdyn.bondgraph.graph import BondGraph, BondGraphError, TrigModulus
from gaitdyn.conventions import GRAVITY as STANDARD_GRAVITY
from gaitdyn.errors import ModelError


@dataclass(frozen=True)
class PlanarSegment:
    """One rigid segment of a planar chain, in its own link frame (origin at its proximal joint).

    Attributes
    ----------
    name : str
    parent : str or None
        The parent segment, ``None`` for the root.
    joint : str
        Name of the joint to the parent (``"root"`` for the root segment).
    origin : tuple of float
        The joint's position in the parent's frame (x, y), m (ignored for the root).
    mass : float
        kg.
    com : tuple of float
        CoM in the segment's frame (x, y), m.
    izz : float
        Moment of inertia about the CoM, medio-lateral axis, kg m^2.
    """

    name: str
    parent: str | None
    joint: str
    origin: tuple
    mass: float
    com: tuple
    izz: float


def _lever_moduli(r, column: int, nq: int):
    """Moduli of d/dtheta (R(theta) r) = rho (-sin, cos)(theta + alpha): the x and y rows."""
    rho, alpha = math.hypot(*r), math.atan2(r[1], r[0])
    w = tuple(1.0 if i == column else 0.0 for i in range(nq))
    return TrigModulus(rho, alpha + math.pi / 2, w), TrigModulus(rho, alpha, w)


class PlanarChain:
    """The bond graph of a planar chain of rigid segments, its equations and the maps to Pinocchio.

    Parameters
    ----------
    segments : sequence of PlanarSegment
        Parents before children; one root (``parent is None``).
    floating : bool, keyword-only
        ``True``: the root joint is a planar (x, y, theta) joint; ``False``: a pin at the origin.
    gravity : float, keyword-only
        Magnitude of gravity along -Y, m/s^2.

    Attributes
    ----------
    graph : BondGraph
    equations : MassMatrixEquations
    coordinates : list of str
        Names of ``q`` (``x``, ``y``, ``theta_<segment>``).

    Examples
    --------
    A pendulum of one point-like rod (pinned), 1 kg with its CoM 1 m below the pin:

    >>> seg = PlanarSegment("rod", None, "root", (0.0, 0.0), 1.0, (0.0, -1.0), 0.0)
    >>> chain = PlanarChain([seg], floating=False, gravity=10.0)
    >>> chain.coordinates, round(float(chain.equations.accelerations([0.5], [0.0], [0.0])[0]), 4)
    (['theta_rod'], -4.7943)
    """

    def __init__(self, segments, *, floating: bool, gravity: float = STANDARD_GRAVITY):
        self.segments = list(segments)
        self.floating = bool(floating)
        self.gravity = float(gravity)
        names = [s.name for s in self.segments]
        roots = [s for s in self.segments if s.parent is None]
        if len(roots) != 1 or len(set(names)) != len(names):
            raise ModelError("a planar chain needs unique segment names and exactly one root segment")
        for i, s in enumerate(self.segments):
            if s.parent is not None and s.parent not in names[:i]:
                raise ModelError(f"segment {s.name!r}: parent {s.parent!r} must come before it")
        self.index = {n: i for i, n in enumerate(names)}
        self.n_base = 2 if self.floating else 0
        self.coordinates = (["x", "y"] if self.floating else []) + [f"theta_{n}" for n in names]
        self.nq = len(self.coordinates)
        # ancestor matrix: theta_abs = A @ [root angle, relative joint angles]
        n = len(names)
        self._A = np.zeros((n, n))
        for i, s in enumerate(self.segments):
            self._A[i] = self._A[self.index[s.parent]] if s.parent is not None else 0.0
            self._A[i, i] = 1.0
        self._A_inv = np.linalg.inv(self._A)
        self.graph = self._build_graph()
        self.equations = MassMatrixEquations(self.graph)

    # -- structure ---------------------------------------------------------------------------

    def path(self, name: str) -> list:
        """Segments from the root to ``name`` (inclusive)."""
        out = []
        while name is not None:
            out.append(self.segments[self.index[name]])
            name = out[-1].parent
        return out[::-1]

    def _build_graph(self) -> BondGraph:
        g = BondGraph()
        nq = self.nq
        gen = []
        root = next(s for s in self.segments if s.parent is None)
        if self.floating:
            for c in "xy":
                gen.append(g.add("1", f"1_{c}dot", label=f"d{c}/dt", group="generalized"))
        for s in self.segments:
            gen.append(g.add("1", f"1_w_{s.name}", label=f"dtheta_{s.name}/dt", group="generalized"))
        g.generalized = gen
        if self.floating:
            for c in "xy":
                g.connect(g.add("Se", f"F_root_{c}", label=f"F_root_{c}", group="inputs"), f"1_{c}dot")
        g.connect(g.add("Se", "tau_root", label="tau_root", group="inputs"), f"1_w_{root.name}")
        for s in self.segments:
            if s.parent is None:
                continue
            j = s.joint
            g.add("0", f"0_{j}", group=j)
            g.add("1", f"1_{j}", label=f"d{j}/dt", group=j)
            g.connect(f"1_w_{s.name}", f"0_{j}")
            g.connect(f"0_{j}", f"1_w_{s.parent}")
            g.connect(f"0_{j}", f"1_{j}")
            g.connect(g.add("Se", f"tau_{j}", label=f"tau_{j}", group="inputs"), f"1_{j}")
        for s in self.segments:
            g.connect(f"1_w_{s.name}", g.add("I", f"I_w_{s.name}", s.izz, label=f"Izz {s.izz:.4g}", group=s.name))
            chain = self.path(s.name)
            for row, c in enumerate("xy"):
                zero, one = g.add("0", f"0_v{c}_{s.name}", group=s.name), g.add("1", f"1_v{c}_{s.name}",
                                                                                  label=f"v{c} {s.name}",
                                                                                  group=s.name)
                if self.floating:
                    g.connect(f"1_{c}dot", zero)
                for k, seg in enumerate(chain):
                    lever = s.com if seg is s else chain[k + 1].origin
                    if math.hypot(*lever) == 0.0:
                        continue
                    col = self.n_base + self.index[seg.name]
                    mod = _lever_moduli(lever, col, nq)[row]
                    mtf = g.add("MTF", f"T_{c}_{s.name}_{seg.name}", mod, label=f"T {c}{s.name}/{seg.name}",
                                group=s.name)
                    g.connect(f"1_w_{seg.name}", mtf)
                    g.connect(mtf, zero)
                g.connect(zero, one)
                g.connect(one, g.add("I", f"I_v{c}_{s.name}", s.mass, label=f"m {s.mass:.4g}", group=s.name))
                if c == "y":
                    weight = -s.mass * self.gravity
                    g.connect(g.add("Se", f"g_{s.name}", weight, label=f"-m g {weight:.4g}", group=s.name), one)
        return g

    # -- kinematics --------------------------------------------------------------------------

    def kinematic_transform(self, q):
        """``T(q)``: rows ``(vx, vy, omega)`` of each segment's CoM, read off the graph's flows.

        Returns shape ``(N, 3 n_segments, nq)`` (or without ``N``).

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> chain = leg3_graph(segment_parameters(1.741, 73.0))
        >>> T = chain.kinematic_transform([0.0, 0.0, 0.0])
        >>> T.shape, round(float(T[0, 0]), 4)   # thigh CoM vx per dtheta_thigh: the CoM distance
        ((9, 3), 0.1729)
        """
        q, single = _batch(q, self.nq, "q")
        J, _ = self.equations.jacobians(q, np.zeros_like(q))
        rows = [self.graph.port_bond(f"I_{c}_{s.name}") for s in self.segments for c in ("vx", "vy", "w")]
        return _out(J[:, rows], single)

    def com_positions(self, q):
        """World CoM positions, shape ``(N, n_segments, 2)``.

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> chain = leg3_graph(segment_parameters(1.741, 73.0))
        >>> chain.com_positions([0.0, 0.0, 0.0])[1].round(4).tolist()   # shank CoM below the knee
        [0.0, -0.6157]
        """
        q, single = _batch(q, self.nq, "q")
        B = q.shape[0]
        origin = {}
        out = np.empty((B, len(self.segments), 2))
        for i, s in enumerate(self.segments):
            if s.parent is None:
                o = q[:, :2] if self.floating else np.zeros((B, 2))
            else:
                o = origin[s.parent] + _rotate(q[:, self.n_base + self.index[s.parent]], s.origin)
            origin[s.name] = o
            out[:, i] = o + _rotate(q[:, self.n_base + i], s.com)
        return _out(out, single)

    def potential_energy(self, q):
        """Gravitational potential energy ``sum m g y_com``, J.

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> chain = leg3_graph(segment_parameters(1.741, 73.0))
        >>> float(chain.potential_energy([0.0, 0.0, 0.0])) < 0
        True
        """
        m = np.array([s.mass for s in self.segments])
        return self.gravity * np.sum(m * self.com_positions(q)[..., 1], axis=-1)

    def energy(self, q, u):
        """Kinetic (energy in the I elements) plus potential energy, J.

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> chain = leg3_graph(segment_parameters(1.741, 73.0))
        >>> bool(chain.energy([0.1, 0, 0], [1.0, 0, 0]) > chain.energy([0.1, 0, 0], [0.0, 0, 0]))
        True
        """
        return self.equations.stored_energy(q, u) + self.potential_energy(q)

    # -- Pinocchio ---------------------------------------------------------------------------

    def _pin_joints(self, model):
        names = list(model.names)
        out = []
        for s in self.segments:
            if s.joint not in names:
                raise ModelError(f"the Pinocchio model has no joint {s.joint!r} (has {', '.join(names[1:])})")
            j = names.index(s.joint)
            out.append((model.idx_qs[j], model.idx_vs[j], model.nqs[j]))
        if model.nv != self.nq:
            raise ModelError(f"the Pinocchio model has nv = {model.nv}, the chain {self.nq}")
        return out

    def from_pinocchio(self, model, q_pin, v_pin):
        """Bond-graph ``(q, u)`` from Pinocchio's ``(q, v)`` (batched over the first axis).

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> from gaitdyn.models import leg3, load
        >>> p = segment_parameters(1.741, 73.0)
        >>> model = load(leg3(p)).model
        >>> chain = leg3_graph(p, base="floating")
        >>> q, u = chain.from_pinocchio(model, [0, 0, 0, 1, 0.2, 0.1], [1, 0, 0.5, 0, 0])
        >>> q.round(3).tolist(), u.round(3).tolist()
        ([0.0, 0.0, 1.571, 1.771, 1.871], [0.0, 1.0, 0.5, 0.5, 0.5])
        """
        idx = self._pin_joints(model)
        q_pin, v_pin, single = _batches((q_pin, model.nq, "q_pin"), (v_pin, model.nv, "v_pin"))
        B = q_pin.shape[0]
        rel, rel_v = np.empty((B, len(idx))), np.empty((B, len(idx)))
        q = np.empty((B, self.nq))
        u = np.empty((B, self.nq))
        for i, (iq, iv, nq_j) in enumerate(idx):
            if i == 0 and self.floating:
                rel[:, 0] = np.arctan2(q_pin[:, iq + 3], q_pin[:, iq + 2])
                rel_v[:, 0] = v_pin[:, iv + 2]
                q[:, :2] = q_pin[:, iq:iq + 2]
                u[:, :2] = _rotate(rel[:, 0], v_pin[:, iv:iv + 2].T)
            else:
                rel[:, i], rel_v[:, i] = _angle(q_pin, iq, nq_j), v_pin[:, iv]
        q[:, self.n_base:] = rel @ self._A.T
        u[:, self.n_base:] = rel_v @ self._A.T
        return _out(q, single), _out(u, single)

    def to_pinocchio(self, model, q, u):
        """Pinocchio's ``(q, v)`` from the bond-graph ``(q, u)``.

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> from gaitdyn.models import leg3, load
        >>> p = segment_parameters(1.741, 73.0)
        >>> model, chain = load(leg3(p)).model, leg3_graph(p, base="floating")
        >>> q, u = chain.from_pinocchio(model, [0, 0, 0, 1, .2, .1], [1, 0, .5, 0, 0])
        >>> q_pin, v_pin = chain.to_pinocchio(model, q, u)
        >>> q_pin.round(6).tolist(), v_pin.round(6).tolist()
        ([0.0, 0.0, 0.0, 1.0, 0.2, 0.1], [1.0, 0.0, 0.5, 0.0, 0.0])
        """
        idx = self._pin_joints(model)
        q, u, single = _batches((q, self.nq, "q"), (u, self.nq, "u"))
        rel = q[:, self.n_base:] @ self._A_inv.T
        rel_v = u[:, self.n_base:] @ self._A_inv.T
        q_pin = np.zeros((q.shape[0], model.nq))
        v_pin = np.zeros((q.shape[0], model.nv))
        for i, (iq, iv, nq_j) in enumerate(idx):
            if i == 0 and self.floating:
                th = rel[:, 0]
                q_pin[:, iq:iq + 4] = np.stack([q[:, 0], q[:, 1], np.cos(th), np.sin(th)], -1)
                v_pin[:, iv:iv + 2] = _rotate(-th, u[:, :2].T)
                v_pin[:, iv + 2] = rel_v[:, 0]
            else:
                if nq_j == 2:  # unbounded revolute: (cos, sin)
                    q_pin[:, iq], q_pin[:, iq + 1] = np.cos(rel[:, i]), np.sin(rel[:, i])
                else:
                    q_pin[:, iq] = rel[:, i]
                v_pin[:, iv] = rel_v[:, i]
        return _out(q_pin, single), _out(v_pin, single)

    def accelerations_to_pinocchio(self, model, q, u, du):
        """Pinocchio's ``a = dv/dt`` from the bond-graph ``(q, u, du/dt)``.

        The planar root's linear velocity is ``R(theta)^T (dx, dy)``, so its rate is
        ``R^T (ddx, ddy) - omega S R^T (dx, dy)`` with ``S`` the 90-degree rotation.

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> from gaitdyn.models import leg3, load
        >>> p = segment_parameters(1.741, 73.0)
        >>> model, chain = load(leg3(p)).model, leg3_graph(p, base="floating")
        >>> chain.accelerations_to_pinocchio(model, [0, 0, 0, 0, 0], [1, 0, 2, 2, 2], np.zeros(5)).tolist()
        [0.0, -2.0, 0.0, 0.0, 0.0]
        """
        idx = self._pin_joints(model)
        q, u, du, single = _batches((q, self.nq, "q"), (u, self.nq, "u"), (du, self.nq, "du"))
        rel_a = du[:, self.n_base:] @ self._A_inv.T
        a_pin = np.zeros((q.shape[0], model.nv))
        for i, (_, iv, _) in enumerate(idx):
            a_pin[:, iv] = rel_a[:, i]
        if self.floating:
            th, w = q[:, self.n_base], u[:, self.n_base]
            v_loc = _rotate(-th, u[:, :2].T)
            a_loc = _rotate(-th, du[:, :2].T) + w[:, None] * np.stack([v_loc[:, 1], -v_loc[:, 0]], -1)
            iv = idx[0][1]
            a_pin[:, iv:iv + 2] = a_loc
            a_pin[:, iv + 2] = rel_a[:, 0]
        return _out(a_pin, single)

    def inputs_from_pinocchio(self, model, q, tau_pin):
        """The graph's inputs (``F_root_x``, ``F_root_y``, ``tau_root``, ``tau_<joint>``...) from
        Pinocchio's generalized forces (the root's force is in the root frame: rotated to world).

        Examples
        --------
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> from gaitdyn.models import leg3, load
        >>> p = segment_parameters(1.741, 73.0)
        >>> model, chain = load(leg3(p)).model, leg3_graph(p, base="floating")
        >>> chain.graph.inputs
        ['F_root_x', 'F_root_y', 'tau_root', 'tau_knee_r', 'tau_ankle_r']
        >>> chain.inputs_from_pinocchio(model, [0, 0, np.pi / 2, 0, 0], [1, 0, 3, 4, 5]).round(6).tolist()
        [0.0, 1.0, 3.0, 4.0, 5.0]
        """
        idx = self._pin_joints(model)
        q, tau, single = _batches((q, self.nq, "q"), (tau_pin, model.nv, "tau_pin"))
        out = np.empty((q.shape[0], len(self.graph.inputs)))
        col = {n: i for i, n in enumerate(self.graph.inputs)}
        for i, (s, (_, iv, _)) in enumerate(zip(self.segments, idx, strict=True)):
            if i == 0:
                if self.floating:
                    out[:, :2] = _rotate(q[:, self.n_base], tau[:, iv:iv + 2].T)
                    iv += 2
                out[:, col["tau_root"]] = tau[:, iv]
            else:
                out[:, col[f"tau_{s.joint}"]] = tau[:, iv]
        return _out(out, single)


def _angle(q_pin, iq: int, nq: int):
    """A revolute joint's angle from Pinocchio's q: the angle, or (cos, sin) for an unbounded one."""
    return np.arctan2(q_pin[:, iq + 1], q_pin[:, iq]) if nq == 2 else q_pin[:, iq]


def _rotate(theta, r):
    """``R(theta) r`` for angles ``(N,)`` and a vector ``r`` ((2,) or (2, N)), shape ``(N, 2)``."""
    c, s = np.cos(theta), np.sin(theta)
    rx, ry = r[0], r[1]
    return np.stack([c * rx - s * ry, s * rx + c * ry], -1)


def _leg_segments(segs, side: str, parent: str | None, hip_joint: str):
    thigh, shank, foot = segs["thigh"], segs["shank"], segs["foot"]
    xa = foot.ankle_from_heel or 0.0
    ha = foot.ankle_height or 0.0
    return [
        PlanarSegment(f"thigh_{side}", parent, hip_joint, (0.0, 0.0), thigh.mass, (0.0, -thigh.com), thigh.izz),
        PlanarSegment(f"shank_{side}", f"thigh_{side}", f"knee_{side}", (0.0, -thigh.length), shank.mass,
                      (0.0, -shank.com), shank.izz),
        PlanarSegment(f"foot_{side}", f"shank_{side}", f"ankle_{side}", (0.0, -shank.length), foot.mass,
                      (foot.com - xa, -ha), foot.izz),
    ]


def _segment_table(params, needed):
    segs = params.segments if hasattr(params, "segments") else dict(params)
    missing = set(needed) - set(segs)
    if missing:
        raise ModelError(f"segment parameters lack {', '.join(sorted(missing))}")
    return segs


def leg3_graph(params, *, base: str = "pinned", side: str = "r", gravity: float = STANDARD_GRAVITY) -> PlanarChain:
    """The seed's 3-link leg (thigh, shank, foot; Fig. 6) as a bond graph.

    The geometry is :func:`gaitdyn.models.leg3`'s: links hang along -Y from their proximal joint,
    the foot's CoM sits ``com - ankle_from_heel`` in front of and ``ankle_height`` below the ankle.

    Parameters
    ----------
    params : SubjectParameters or mapping of str to Segment
    base : {"pinned", "floating"}, keyword-only
        ``"pinned"``: the hip is fixed at the origin (swing; 3 DOF). ``"floating"``: leg3's planar
        root at the hip (5 DOF: x, y and the three segment angles).
    side : {"r", "l"}, keyword-only
    gravity : float, keyword-only

    Returns
    -------
    PlanarChain

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> chain = leg3_graph(segment_parameters(1.741, 73.0), base="floating")
    >>> chain.coordinates
    ['x', 'y', 'theta_thigh_r', 'theta_shank_r', 'theta_foot_r']
    """
    if base not in ("pinned", "floating"):
        raise BondGraphError(f"base must be 'pinned' or 'floating', got {base!r}")
    segs = _segment_table(params, ("thigh", "shank", "foot"))
    return PlanarChain(_leg_segments(segs, side, None, "root"), floating=base == "floating", gravity=gravity)


def body7_graph(params, *, gravity: float = STANDARD_GRAVITY) -> PlanarChain:
    """The seed's 7-link body (HAT and two thigh-shank-foot legs; Fig. 11) with
    :func:`gaitdyn.models.body7`'s planar floating base at the mid-hip point (9 DOF).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> chain = body7_graph(segment_parameters(1.741, 73.0))
    >>> chain.nq, chain.graph.counts()["I"], chain.graph.counts()["MTF"]
    (9, 21, 26)
    """
    segs = _segment_table(params, ("hat", "thigh", "shank", "foot"))
    hat = segs["hat"]
    segments = [PlanarSegment("hat", None, "root", (0.0, 0.0), hat.mass, (0.0, hat.com), hat.izz)]
    for side in ("r", "l"):
        segments += _leg_segments(segs, side, "hat", f"hip_{side}")
    return PlanarChain(segments, floating=True, gravity=gravity)
