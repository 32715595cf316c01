"""A small bond-graph representation and the sequential causal assignment procedure (SCAP).

Conventions
-----------
Every bond carries an effort ``e`` and a flow ``f``; its half arrow points from ``tail`` to
``head`` and the power ``e * f`` is positive in that direction.

Elements (``kind``):

``I``, ``C``, ``R``
    One-port inertia (``p = m f``), compliance (``q = c e``) and resistance (``e = r f``). Their
    bond points *into* the element.
``Se``, ``Sf``
    Effort and flow sources; their bond points *out of* the source. ``value`` is a constant, or
    ``None`` for an input (the ``inputs`` argument of the equations, in the order of
    :attr:`BondGraph.inputs`).
``TF``, ``MTF``
    Two-port (modulated) transformer, one bond in (1) and one out (2): ``f2 = m f1``,
    ``e1 = m e2``. An MTF's modulus is a :class:`Modulus`, a function of the displacement vector.
``GY``
    Two-port gyrator, one bond in and one out: ``e1 = r f2``, ``e2 = r f1``.
``0``, ``1``
    Junctions: common effort and flows summing to zero (0), or common flow and efforts summing to
    zero (1), each bond counted + when it points into the junction.

Causality is stored per bond as the element at the *causal stroke* end: that element receives
the effort and imposes the flow.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gaitdyn.errors import ModelError

ONE_PORTS = ("I", "C", "R", "Se", "Sf")
TWO_PORTS = ("TF", "MTF", "GY")
JUNCTIONS = ("0", "1")
KINDS = ONE_PORTS + TWO_PORTS + JUNCTIONS


class BondGraphError(ModelError):
    """A bond graph that is malformed, causally conflicting or outside what the equations handle."""


class Modulus:
    """Base class of an MTF modulus ``m(q)`` with its time derivative ``dm/dt = dm/dq . qdot``."""

    def value(self, q):
        """The modulus at displacements ``q`` (shape ``(..., nq)``), shape ``(...)``."""
        raise NotImplementedError

    def rate(self, q, qdot):
        """The time derivative of the modulus along ``qdot``, shape ``(...)``."""
        raise NotImplementedError


@dataclass(frozen=True)
class TrigModulus(Modulus):
    """``m(q) = amplitude * cos(weights . q + phase)``: the entries of a planar chain's T_ik(q).

    Examples
    --------
    >>> m = TrigModulus(0.4, 0.0, (1.0, 0.0))
    >>> float(m.value(np.array([np.pi, 1.0]))), float(m.rate(np.array([np.pi / 2, 0.0]), np.array([2.0, 0.0])))
    (-0.4, -0.8)
    """

    amplitude: float
    phase: float
    weights: tuple

    def _angle(self, q):
        return np.asarray(q, dtype=float) @ np.asarray(self.weights, dtype=float) + self.phase

    def value(self, q):
        return self.amplitude * np.cos(self._angle(q))

    def rate(self, q, qdot):
        w = np.asarray(self.weights, dtype=float)
        return -self.amplitude * np.sin(self._angle(q)) * (np.asarray(qdot, dtype=float) @ w)


@dataclass(frozen=True)
class FunctionModulus(Modulus):
    """A modulus from two callables: ``fun(q)`` and its gradient ``grad(q)`` (shape ``(..., nq)``).

    Examples
    --------
    >>> m = FunctionModulus(lambda q: q[..., 0] ** 2, lambda q: np.stack([2 * q[..., 0]], -1))
    >>> float(m.value(np.array([3.0]))), float(m.rate(np.array([3.0]), np.array([0.5])))
    (9.0, 3.0)
    """

    fun: object
    grad: object

    def value(self, q):
        return self.fun(np.asarray(q, dtype=float))

    def rate(self, q, qdot):
        return np.sum(self.grad(np.asarray(q, dtype=float)) * np.asarray(qdot, dtype=float), axis=-1)


@dataclass
class Element:
    """One node of the graph: ``kind`` (one of :data:`KINDS`), ``name``, ``value`` and a label."""

    kind: str
    name: str
    value: object = None
    label: str = ""
    group: str = ""


@dataclass(frozen=True)
class Bond:
    """A power bond from ``tail`` to ``head`` (element names)."""

    tail: str
    head: str
    name: str


@dataclass
class BondGraph:
    """Elements and bonds, with :meth:`assign_causality` (SCAP).

    Examples
    --------
    A mass on a spring and a damper, pushed by a force: every storage element can take integral
    causality.

    >>> g = BondGraph()
    >>> for kind, name, value in [("Se", "F", None), ("1", "v", None), ("I", "m", 2.0),
    ...                           ("C", "k", 0.5), ("R", "b", 0.1)]:
    ...     _ = g.add(kind, name, value)
    >>> for a, b in [("F", "v"), ("v", "m"), ("v", "k"), ("v", "b")]:
    ...     _ = g.connect(a, b)
    >>> c = g.assign_causality()
    >>> c.integral, c.derivative
    (['m', 'k'], [])
    """

    elements: dict = field(default_factory=dict)
    bonds: list = field(default_factory=list)
    #: Names of the 1-junctions whose flows are the generalized velocities (set by a constructor).
    generalized: list = field(default_factory=list)

    def add(self, kind: str, name: str, value=None, *, label: str = "", group: str = "") -> str:
        """Add an element and return its name.

        Examples
        --------
        >>> BondGraph().add("I", "m1", 3.0)
        'm1'
        """
        if kind not in KINDS:
            raise BondGraphError(f"element {name!r}: kind must be one of {', '.join(KINDS)}, got {kind!r}")
        if name in self.elements:
            raise BondGraphError(f"element {name!r} already exists; give every element a unique name")
        if kind == "MTF" and not isinstance(value, Modulus):
            raise BondGraphError(f"MTF {name!r} needs a Modulus, got {type(value).__name__}")
        self.elements[name] = Element(kind, name, value, label, group)
        return name

    def connect(self, tail: str, head: str, name: str | None = None) -> int:
        """Add a bond with power from ``tail`` to ``head``; return its index.

        Examples
        --------
        >>> g = BondGraph()
        >>> _ = g.add("Se", "F"), g.add("1", "v")
        >>> g.connect("F", "v")
        0
        """
        for end in (tail, head):
            if end not in self.elements:
                raise BondGraphError(f"bond {tail!r} -> {head!r}: no element {end!r}; add it first")
        self.bonds.append(Bond(tail, head, name or f"b{len(self.bonds)}"))
        return len(self.bonds) - 1

    # -- structure ---------------------------------------------------------------------------

    def bonds_of(self, name: str) -> list[int]:
        """Indices of the bonds attached to element ``name``, in the order they were added."""
        return [i for i, b in enumerate(self.bonds) if name in (b.tail, b.head)]

    def of_kind(self, kind: str) -> list[str]:
        """Names of the elements of one kind, in the order they were added.

        Examples
        --------
        >>> g = BondGraph(); _ = g.add("I", "a", 1.0), g.add("I", "b", 1.0)
        >>> g.of_kind("I")
        ['a', 'b']
        """
        return [n for n, e in self.elements.items() if e.kind == kind]

    def counts(self) -> dict:
        """Number of elements of each kind, and of bonds (``"bonds"``).

        Examples
        --------
        >>> g = BondGraph(); _ = g.add("I", "a", 1.0), g.add("1", "j"), g.connect("j", "a")
        >>> g.counts()["I"], g.counts()["bonds"]
        (1, 1)
        """
        out = {k: 0 for k in KINDS}
        for e in self.elements.values():
            out[e.kind] += 1
        out["bonds"] = len(self.bonds)
        return out

    @property
    def inputs(self) -> list[str]:
        """The sources whose value is an input (``value is None``), in the order added."""
        return [n for n, e in self.elements.items() if e.kind in ("Se", "Sf") and e.value is None]

    def port_bond(self, name: str) -> int:
        """The single bond of a one-port element."""
        (b,) = self.bonds_of(name)
        return b

    def two_port_bonds(self, name: str) -> tuple[int, int]:
        """``(in, out)`` bond indices of a TF, MTF or GY."""
        bs = self.bonds_of(name)
        ins = [b for b in bs if self.bonds[b].head == name]
        outs = [b for b in bs if self.bonds[b].tail == name]
        return ins[0], outs[0]

    def validate(self) -> None:
        """Check port counts and bond directions; raise :class:`BondGraphError` with the culprit."""
        for name, e in self.elements.items():
            bs = self.bonds_of(name)
            if e.kind in ONE_PORTS:
                if len(bs) != 1:
                    raise BondGraphError(f"{e.kind} {name!r} must have exactly one bond, has {len(bs)}")
                bond = self.bonds[bs[0]]
                source = e.kind in ("Se", "Sf")
                if (bond.tail == name) != source:
                    want = "out of" if source else "into"
                    raise BondGraphError(f"the bond of {e.kind} {name!r} must point {want} it")
            elif e.kind in TWO_PORTS:
                n_in = sum(self.bonds[b].head == name for b in bs)
                if len(bs) != 2 or n_in != 1:
                    raise BondGraphError(f"{e.kind} {name!r} needs one bond in and one out")
            elif not bs:
                raise BondGraphError(f"junction {name!r} has no bonds")

    # -- causality (SCAP) --------------------------------------------------------------------

    def assign_causality(self, *, extra_flow_sources=()) -> Causality:
        """Sequential causal assignment procedure.

        1. Sources get their required causality, propagated through junctions and two-ports.
        2. Each I and C not yet causal gets integral causality (I receives effort, C receives
           flow), propagated. Storage elements forced by an earlier step into the other causality
           are in *derivative* causality: dependent energy storage.
        3. Each R, then any bond still free, gets an arbitrary causality, propagated.

        Parameters
        ----------
        extra_flow_sources : iterable of str, keyword-only
            Junction names treated as if a flow source sat on them (the generalized velocities of
            the Lagrangian reduction: they impose the flow of that 1-junction).

        Returns
        -------
        Causality

        Raises
        ------
        BondGraphError
            When a junction or two-port is over-determined (a causal conflict).

        Examples
        --------
        Two masses on one rigid rod (one 1-junction): the second is a dependent inertia.

        >>> g = BondGraph()
        >>> for kind, name, value in [("Se", "F", 1.0), ("1", "v", None), ("I", "m1", 1.0), ("I", "m2", 2.0)]:
        ...     _ = g.add(kind, name, value)
        >>> for a, b in [("F", "v"), ("v", "m1"), ("v", "m2")]:
        ...     _ = g.connect(a, b)
        >>> g.assign_causality().derivative
        ['m2']
        """
        self.validate()
        return _Scap(self, tuple(extra_flow_sources)).run()


@dataclass
class Causality:
    """What :meth:`BondGraph.assign_causality` returns.

    Attributes
    ----------
    stroke : list of str
        Per bond, the element at the causal-stroke end (it receives the effort, imposes the flow).
    integral, derivative : list of str
        Storage elements (I, C) in integral and in derivative causality.
    flow_sources : tuple of str
        The ``extra_flow_sources`` the assignment assumed.
    """

    stroke: list
    integral: list
    derivative: list
    flow_sources: tuple = ()


class _Scap:
    def __init__(self, graph: BondGraph, flow_sources: tuple):
        self.g = graph
        self.stroke: list = [None] * len(graph.bonds)
        self.flow_sources = flow_sources
        for j in flow_sources:
            if graph.elements.get(j) is None or graph.elements[j].kind != "1":
                raise BondGraphError(f"generalized flow {j!r} must be a 1-junction of the graph")
        self.ports = {n: graph.bonds_of(n) for n in graph.elements}

    def other(self, b: int, name: str) -> str:
        bond = self.g.bonds[b]
        return bond.head if bond.tail == name else bond.tail

    def set(self, b: int, at: str) -> None:
        """Put the stroke of bond ``b`` at element ``at``; propagate."""
        if self.stroke[b] is not None:
            if self.stroke[b] != at:
                bond = self.g.bonds[b]
                raise BondGraphError(f"causal conflict on bond {bond.name} ({bond.tail} -> {bond.head})")
            return
        self.stroke[b] = at
        bond = self.g.bonds[b]
        stack = [bond.tail, bond.head]
        while stack:
            name = stack.pop()
            for b2, at2 in self.implied(name):
                if self.stroke[b2] is None:
                    self.stroke[b2] = at2
                    stack.append(self.other(b2, name))
                    stack.append(name)
                elif self.stroke[b2] != at2:
                    bond = self.g.bonds[b2]
                    raise BondGraphError(
                        f"causal conflict at {name!r} on bond {bond.name} ({bond.tail} -> {bond.head})")

    def implied(self, name: str) -> list:
        """Strokes that the constraints of element ``name`` force, given the current ones."""
        kind = self.g.elements[name].kind
        bs = self.ports[name]
        known = [b for b in bs if self.stroke[b] is not None]
        free = [b for b in bs if self.stroke[b] is None]
        at_me = [b for b in known if self.stroke[b] == name]
        away = [b for b in known if self.stroke[b] != name]
        if kind == "1" and name in self.flow_sources:
            return [(b, name) for b in bs]  # the generalized flow imposes this junction's flow
        if kind in JUNCTIONS:
            # 0: exactly one bond with the stroke at the junction; 1: exactly one away from it.
            single, rest = (at_me, away) if kind == "0" else (away, at_me)
            if len(single) > 1:
                raise BondGraphError(f"causal conflict at {kind}-junction {name!r}: {len(single)} bonds "
                                     f"determine its {'effort' if kind == '0' else 'flow'}")
            if single:
                return [(b, self.other(b, name) if kind == "0" else name) for b in free]
            if len(free) == 1 and len(rest) == len(bs) - 1:
                return [(free[0], name if kind == "0" else self.other(free[0], name))]
            return []
        if kind in TWO_PORTS and len(known) == 1 and free:
            (b,), (bf,) = known, free
            mine = self.stroke[b] == name
            same = kind == "GY"
            return [(bf, name if mine == same else self.other(bf, name))]
        return []

    def run(self) -> Causality:
        g = self.g
        for j in self.flow_sources:
            for b in self.ports[j]:
                self.set(b, j)
        for name, e in g.elements.items():
            if e.kind in ("Se", "Sf"):
                b = self.ports[name][0]
                self.set(b, name if e.kind == "Sf" else self.other(b, name))
        for name, e in g.elements.items():
            if e.kind in ("I", "C"):
                b = self.ports[name][0]
                if self.stroke[b] is None:
                    self.set(b, name if e.kind == "I" else self.other(b, name))
        for name, e in g.elements.items():
            if e.kind == "R":
                b = self.ports[name][0]
                if self.stroke[b] is None:
                    self.set(b, self.other(b, name))  # resistance causality: flow in, effort out
        for b, s in enumerate(self.stroke):
            if s is None:
                self.set(b, g.bonds[b].head)
        integral, derivative = [], []
        for name, e in g.elements.items():
            if e.kind in ("I", "C"):
                at_me = self.stroke[self.ports[name][0]] == name
                (integral if at_me == (e.kind == "I") else derivative).append(name)
        return Causality(list(self.stroke), integral, derivative, self.flow_sources)
