"""Equations of a causal bond graph: explicit state equations, and the mass-matrix reduction.

Both classes read the causal strokes that :meth:`~gaitdyn.bondgraph.graph.BondGraph.assign_causality`
places and turn them into an ordered list of assignments (each bond's effort and flow computed by
the element at the right end of the bond), so the equations follow the graph, not a hand
derivation.

:class:`StateEquations`
    Every I and C in integral causality: the state is the energy variables, the momenta ``p`` of
    the I elements and the displacements ``q`` of the C elements, and ``dp/dt = e_I``,
    ``dq/dt = f_C``.

:class:`MassMatrixEquations`
    A rigid multibody chain has dependent inertias (derivative causality). The reduction puts a
    flow source on each generalized-velocity 1-junction (flows ``u``, displacements ``q`` with
    ``dq/dt = u``), after which every I element is in derivative causality and every bond flow is
    ``f = J(q) u``, with ``J`` a sum of products of MTF moduli. The I efforts are
    ``e_I = m df/dt = m (J du + Jdot u)``; power conservation of the junction structure,
    ``sum over ports of e f = 0`` for every ``u``, gives

    ``M(q) du = sum_Se J_Se^T e_Se - sum_I m J_I^T (Jdot_I u) - sum_R r J_R^T J_R u``,
    ``M(q) = sum_I m J_I^T J_I``

    (the kinetic co-energy ``T* = u^T M u / 2``). ``Jdot`` comes from the moduli's rates.
"""

from __future__ import annotations

import numpy as np

from gaitdyn.bondgraph.graph import BondGraph, BondGraphError, TrigModulus
from gaitdyn.errors import InputShapeError


def _junction_sign(graph: BondGraph, b: int, name: str) -> float:
    return 1.0 if graph.bonds[b].head == name else -1.0


def build_schedule(graph: BondGraph, causality) -> list:
    """Order the assignments of every bond's effort and flow.

    Each operation is ``(target, kind, data)`` with ``target`` ``("e", b)`` or ``("f", b)``:

    - ``("lin", [(coef, var), ...])``: a signed sum (junctions, constant TF);
    - ``("mod", (var, modulus_index, inverse))``: times (or divided by) an MTF modulus;
    - ``("gy", (var, r, inverse))``: a gyrator;
    - ``("gen", k)``: the k-th generalized flow;
    - ``("port", name)``: the constitutive law of a one-port.

    Raises
    ------
    BondGraphError
        For an algebraic loop (no order computes every variable).

    Examples
    --------
    >>> from gaitdyn.bondgraph.graph import BondGraph
    >>> g = BondGraph(); _ = g.add("Se", "F", 1.0), g.add("1", "v"), g.add("I", "m", 2.0)
    >>> _ = g.connect("F", "v"), g.connect("v", "m")
    >>> [op[0] for op in build_schedule(g, g.assign_causality())]
    [('e', 0), ('f', 1), ('f', 0), ('e', 1)]
    """
    stroke = causality.stroke
    gens = list(causality.flow_sources)
    mtfs = graph.of_kind("MTF")
    ops = {}

    for name, el in graph.elements.items():
        bs = graph.bonds_of(name)
        kind = el.kind
        if kind == "1" and name in gens:
            for b in bs:
                ops[("f", b)] = ("gen", gens.index(name))
        elif kind in ("0", "1"):
            var, dual = ("e", "f") if kind == "0" else ("f", "e")
            # the bond that determines the common variable: stroke at a 0, away from a 1
            (d,) = [b for b in bs if (stroke[b] == name) == (kind == "0")]
            for b in bs:
                if b != d:
                    ops[(var, b)] = ("lin", [(1.0, (var, d))])
            s_d = _junction_sign(graph, d, name)
            ops[(dual, d)] = ("lin", [(-s_d * _junction_sign(graph, b, name), (dual, b)) for b in bs if b != d])
        elif kind in ("TF", "MTF", "GY"):
            b1, b2 = graph.two_port_bonds(name)
            if kind == "GY":
                inverse = stroke[b1] == name  # receives both efforts: flows out
                src, tgt = ("e", "f") if inverse else ("f", "e")
                ops[(tgt, b1)] = ("gy", ((src, b2), float(el.value), inverse))
                ops[(tgt, b2)] = ("gy", ((src, b1), float(el.value), inverse))
                continue
            forward = stroke[b2] == name  # flow 1 -> 2 (f2 = m f1), effort 2 -> 1 (e1 = m e2)
            if kind == "TF":
                m = float(el.value)
                ops[("f", b2 if forward else b1)] = ("lin", [(m if forward else 1 / m, ("f", b1 if forward else b2))])
                ops[("e", b1 if forward else b2)] = ("lin", [(m if forward else 1 / m, ("e", b2 if forward else b1))])
            else:
                i = mtfs.index(name)
                ops[("f", b2 if forward else b1)] = ("mod", (("f", b1 if forward else b2), i, not forward))
                ops[("e", b1 if forward else b2)] = ("mod", (("e", b2 if forward else b1), i, not forward))
        else:  # one-port
            (b,) = bs
            at_me = stroke[b] == name
            produces = "f" if at_me else "e"
            ops[(produces, b)] = ("port", name)

    return _order(graph, ops, causality)


def _deps(graph, target, op, causality):
    kind, data = op
    if kind == "lin":
        return [v for _, v in data]
    if kind in ("mod", "gy"):
        return [data[0]]
    if kind == "gen":
        return []
    name = data
    el = graph.elements[name]
    b = target[1]
    if el.kind == "I" and target[0] == "e":  # derivative causality: e = m df/dt
        return [("f", b)]
    if el.kind == "R":
        return [("f", b)] if target[0] == "e" else [("e", b)]
    return []


def _order(graph, ops, causality):
    missing = [(v, b) for b in range(len(graph.bonds)) for v in "ef" if (v, b) not in ops]
    if missing:
        raise BondGraphError(f"no element computes {missing[0][0]} of bond {graph.bonds[missing[0][1]].name}")
    done, order = set(), []
    pending = dict(ops)
    while pending:
        ready = [t for t, op in pending.items() if all(d in done for d in _deps(graph, t, op, causality))]
        if not ready:
            t = next(iter(pending))
            raise BondGraphError(f"algebraic loop: {t[0]} of bond {graph.bonds[t[1]].name} depends on itself")
        for t in sorted(ready, key=lambda t: (t[1], t[0])):
            order.append((t, *pending.pop(t)))
            done.add(t)
    return order


class _Moduli:
    """Evaluate every MTF modulus of a graph, the TrigModulus ones in one vectorised call."""

    def __init__(self, graph: BondGraph):
        self.mods = [graph.elements[n].value for n in graph.of_kind("MTF")]
        self.trig = np.array([i for i, m in enumerate(self.mods) if isinstance(m, TrigModulus)], dtype=int)
        self.other = [i for i, m in enumerate(self.mods) if not isinstance(m, TrigModulus)]
        if len(self.trig):
            t = [self.mods[i] for i in self.trig]
            self.amp = np.array([m.amplitude for m in t])
            self.phase = np.array([m.phase for m in t])
            self.w = np.array([m.weights for m in t], dtype=float).T  # (nq, n_trig)

    def __call__(self, q, qdot=None):
        B = q.shape[0]
        val = np.empty((B, len(self.mods)))
        rate = np.empty((B, len(self.mods))) if qdot is not None else None
        if len(self.trig):
            ang = q @ self.w + self.phase
            val[:, self.trig] = self.amp * np.cos(ang)
            if qdot is not None:
                rate[:, self.trig] = -self.amp * np.sin(ang) * (qdot @ self.w)
        for i in self.other:
            val[:, i] = self.mods[i].value(q)
            if qdot is not None:
                rate[:, i] = self.mods[i].rate(q, qdot)
        return val, rate


def _batch(x, n, what):
    a = np.asarray(x, dtype=float)
    single = a.ndim == 1
    a = np.atleast_2d(a)
    if a.ndim != 2 or a.shape[1] != n:
        raise InputShapeError(f"{what} must have shape ({n},) or (N, {n}), got {np.shape(x)}")
    if not np.all(np.isfinite(a)):
        raise InputShapeError(f"{what} has non-finite values")
    return a, single


def _batches(*specs):
    """``_batch`` for several ``(x, n, what)``, broadcast to one batch size; the first sets ``single``."""
    arrays, flags = zip(*(_batch(*spec) for spec in specs), strict=True)
    B = max(a.shape[0] for a in arrays)
    try:
        out = [np.broadcast_to(a, (B, a.shape[1])) for a in arrays]
    except ValueError:
        raise InputShapeError(f"batch sizes differ: {[a.shape[0] for a in arrays]}") from None
    return (*out, flags[0])


def _out(a, single):
    return a[0] if single else a


class _Equations:
    def __init__(self, graph: BondGraph, causality):
        self.graph = graph
        self.causality = causality
        self.schedule = build_schedule(graph, causality)
        self.moduli = _Moduli(graph)
        self.inputs = graph.inputs
        self.sources = [n for n, e in graph.elements.items() if e.kind in ("Se", "Sf")]

    def _source_values(self, inputs, B):
        n_in = len(self.inputs)
        if n_in:
            if inputs is None:
                raise InputShapeError(f"the graph has {n_in} inputs ({', '.join(self.inputs)}); pass them")
            inp, _ = _batch(inputs, n_in, "inputs")
            inp = np.broadcast_to(inp, (B, n_in))
        vals = {}
        for name in self.sources:
            v = self.graph.elements[name].value
            vals[name] = inp[:, self.inputs.index(name)] if v is None else np.full(B, float(v))
        return vals

    def _run(self, values, port, mod_val):
        """Execute the schedule numerically for the targets not yet in ``values``."""
        for target, kind, data in self.schedule:
            if target in values:
                continue
            if kind == "lin":
                values[target] = sum(c * values[v] for c, v in data)
            elif kind == "mod":
                src, i, inverse = data
                values[target] = values[src] / mod_val[:, i] if inverse else values[src] * mod_val[:, i]
            elif kind == "gy":
                src, r, inverse = data
                values[target] = values[src] / r if inverse else values[src] * r
            else:
                values[target] = port(target, kind, data, values)
        return values

    def junction_powers(self, efforts, flows, *, include=None):
        """Sum of the powers into each junction (``+`` for bonds pointing in): zero when consistent.

        ``efforts`` and ``flows`` have shape ``(N, n_bonds)``; ``include`` (a set of bond indices)
        leaves other bonds out. Returns ``{junction: (N,) array}``.
        """
        out = {}
        for name, el in self.graph.elements.items():
            if el.kind in ("0", "1"):
                bs = [b for b in self.graph.bonds_of(name) if include is None or b in include]
                out[name] = sum(_junction_sign(self.graph, b, name) * efforts[:, b] * flows[:, b] for b in bs)
        return out


class StateEquations(_Equations):
    """Explicit state equations of a bond graph with every I and C in integral causality.

    The state ``x`` is ``[p of each I, q of each C]`` in the order the elements were added; MTF
    moduli are functions of ``x``.

    Examples
    --------
    Mass-spring-damper ``m = 2``, ``k = 1 / c = 2``, ``b = 0.1``, force input ``F``:

    >>> from gaitdyn.bondgraph.graph import BondGraph
    >>> g = BondGraph()
    >>> for kind, name, value in [("Se", "F", None), ("1", "v", None), ("I", "m", 2.0),
    ...                           ("C", "k", 0.5), ("R", "b", 0.1)]:
    ...     _ = g.add(kind, name, value)
    >>> for a, b in [("F", "v"), ("v", "m"), ("v", "k"), ("v", "b")]:
    ...     _ = g.connect(a, b)
    >>> eq = StateEquations(g)
    >>> eq.derivative([4.0, 0.25], [1.0]).round(6).tolist()   # v = 2, spring force 0.5
    [0.3, 2.0]
    """

    def __init__(self, graph: BondGraph):
        causality = graph.assign_causality()
        if causality.derivative:
            raise BondGraphError(
                f"{', '.join(causality.derivative)} in derivative causality: use MassMatrixEquations")
        super().__init__(graph, causality)
        self.states = [n for n in graph.elements if graph.elements[n].kind in ("I", "C")]

    def bond_variables(self, x, inputs=None):
        """Efforts and flows of every bond, each shape ``(N, n_bonds)`` (or ``(n_bonds,)``)."""
        x, single = _batch(x, len(self.states), "x")
        B = x.shape[0]
        src = self._source_values(inputs, B)
        mod_val, _ = self.moduli(x)
        g = self.graph

        def port(target, kind, name, values):
            el = g.elements[name]
            if el.kind in ("Se", "Sf"):
                return src[name]
            if el.kind in ("I", "C"):
                s = x[:, self.states.index(name)]
                return s / el.value
            r = float(el.value)
            return r * values[("f", target[1])] if target[0] == "e" else values[("e", target[1])] / r

        v = self._run({}, port, mod_val)
        nb = len(g.bonds)
        e = np.stack([v[("e", b)] for b in range(nb)], -1)
        f = np.stack([v[("f", b)] for b in range(nb)], -1)
        return _out(e, single), _out(f, single)

    def derivative(self, x, inputs=None):
        """``dx/dt``: the I efforts and C flows.

        Examples
        --------
        See the class example.
        """
        e, f = self.bond_variables(np.atleast_2d(x), inputs)
        cols = [(e if self.graph.elements[n].kind == "I" else f)[:, self.graph.port_bond(n)] for n in self.states]
        return _out(np.stack(cols, -1), np.ndim(x) == 1)


class MassMatrixEquations(_Equations):
    """``M(q) du/dt = h(q, u, inputs)``, ``dq/dt = u``, from a graph whose inertias are dependent.

    Parameters
    ----------
    graph : BondGraph
        Its ``generalized`` list names the 1-junctions whose flows are the generalized velocities
        ``u`` (their displacements ``q`` are the MTF moduli's argument).

    Attributes
    ----------
    natural : Causality
        SCAP on the graph alone: shows the dependent inertias (``natural.derivative``).
    causality : Causality
        SCAP with the generalized flows imposed: every I element in derivative causality.

    Examples
    --------
    A pendulum as a bond graph: the CoM velocities ``(vx, vy) = (l cos th, l sin th) u``.

    >>> from gaitdyn.bondgraph.graph import BondGraph, TrigModulus
    >>> g = BondGraph()
    >>> _ = g.add("1", "w"); g.generalized = ["w"]
    >>> for c, phase in (("x", 0.0), ("y", -np.pi / 2)):
    ...     _ = g.add("MTF", f"T{c}", TrigModulus(1.0, phase, (1.0,)))
    ...     _ = g.add("1", f"v{c}"), g.add("I", f"m{c}", 2.0)
    ...     _ = g.connect("w", f"T{c}"), g.connect(f"T{c}", f"v{c}"), g.connect(f"v{c}", f"m{c}")
    >>> _ = g.add("Se", "g", -2.0 * 10.0); _ = g.connect("g", "vy")
    >>> eq = MassMatrixEquations(g)
    >>> float(eq.mass_matrix([0.3])[0, 0]), round(float(eq.accelerations([0.0], [0.0])[0]), 6) + 0.0
    (2.0, 0.0)
    >>> round(float(eq.accelerations([np.pi / 2], [0.0])[0]), 4)   # horizontal: -g / l
    -10.0
    """

    def __init__(self, graph: BondGraph):
        if not graph.generalized:
            raise BondGraphError("graph.generalized is empty: name the generalized-velocity 1-junctions")
        self.natural = graph.assign_causality()
        causality = graph.assign_causality(extra_flow_sources=graph.generalized)
        for name, el in graph.elements.items():
            if el.kind in ("C", "Sf", "GY"):
                raise BondGraphError(f"{el.kind} {name!r}: the mass-matrix reduction handles I, R, Se, TF, MTF "
                                     "and junctions only")
        if causality.integral:
            raise BondGraphError(f"{', '.join(causality.integral)} keep integral causality with the generalized "
                                 "flows imposed: the generalized velocities do not determine them")
        super().__init__(graph, causality)
        self.nu = len(graph.generalized)
        self._compile_flows()
        self.I = graph.of_kind("I")
        self.R = graph.of_kind("R")
        self.Se = graph.of_kind("Se")
        self._mass = np.array([float(graph.elements[n].value) for n in self.I])
        self._bI = np.array([graph.port_bond(n) for n in self.I], dtype=int)
        self._bR = np.array([graph.port_bond(n) for n in self.R], dtype=int)
        self._bSe = np.array([graph.port_bond(n) for n in self.Se], dtype=int)
        self._r = np.array([float(graph.elements[n].value) for n in self.R])

    # -- flows: f = J(q) u, compiled to products of moduli ----------------------------------

    def _compile_flows(self):
        polys = {}
        for target, kind, data in self.schedule:
            if target[0] != "f":
                continue
            if kind == "gen":
                polys[target] = {(data, ()): 1.0}
            elif kind == "lin":
                acc = {}
                for c, v in data:
                    for key, val in polys[v].items():
                        acc[key] = acc.get(key, 0.0) + c * val
                polys[target] = acc
            elif kind == "mod":
                src, i, inverse = data
                if inverse:
                    raise BondGraphError(f"MTF {self.graph.of_kind('MTF')[i]!r} would divide by its modulus; "
                                         "orient it so the generalized flows drive it from bond 1 to bond 2")
                polys[target] = {(k, tuple(sorted(mono + (i,)))): c for (k, mono), c in polys[src].items()}
            else:
                raise BondGraphError(f"flow of bond {self.graph.bonds[target[1]].name} is not kinematic")
        monos = sorted({mono for p in polys.values() for (_, mono) in p}, key=lambda m: (len(m), m))
        self._monos = monos
        deg = max((len(m) for m in monos), default=0)
        n_mod = len(self.moduli.mods)
        # pad with index n_mod, which evaluates to modulus 1 and rate 0
        self._mono_idx = np.array([m + (n_mod,) * (deg - len(m)) for m in monos], dtype=int).reshape(len(monos), deg)
        nb = len(self.graph.bonds)
        C = np.zeros((nb, self.nu, len(monos)))
        index = {m: j for j, m in enumerate(monos)}
        for (_, b), p in polys.items():
            for (k, mono), c in p.items():
                C[b, k, index[mono]] += c
        self._C = C

    def _monomials(self, q, u):
        val, rate = self.moduli(q, u)
        B = q.shape[0]
        val = np.concatenate([val, np.ones((B, 1))], 1)[:, self._mono_idx]  # (B, n_mono, deg)
        rate = np.concatenate([rate, np.zeros((B, 1))], 1)[:, self._mono_idx]
        P = np.prod(val, axis=2)
        dP = np.zeros_like(P)
        for j in range(val.shape[2]):
            dP += rate[:, :, j] * np.prod(np.delete(val, j, axis=2), axis=2)
        return P, dP

    def _flows(self, q, u, rows=None):
        C = self._C if rows is None else self._C[rows]
        P, dP = self._monomials(q, u)
        J = np.einsum("rkn,bn->brk", C, P)
        a = np.einsum("rkn,bn,bk->br", C, dP, u)
        return J, a

    def jacobians(self, q, u):
        """``J`` (shape ``(N, n_bonds, nu)``) and ``a = Jdot u`` (``(N, n_bonds)``): every bond's
        flow is ``J u`` and its rate ``J du + a``.

        Examples
        --------
        >>> from gaitdyn.bondgraph.chains import leg3_graph
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> chain = leg3_graph(segment_parameters(1.741, 73.0))
        >>> J, a = chain.equations.jacobians(np.zeros(3), np.zeros(3))
        >>> J.shape == (len(chain.graph.bonds), 3)
        True
        """
        q, u, single = _batches((q, self.nu, "q"), (u, self.nu, "u"))
        J, a = self._flows(q, u)
        return _out(J, single), _out(a, single)

    # -- the equations -----------------------------------------------------------------------

    def mass_matrix(self, q):
        """``M(q) = sum_I m J_I^T J_I``, shape ``(N, nu, nu)`` or ``(nu, nu)``.

        Examples
        --------
        See the class example.
        """
        q, single = _batch(q, self.nu, "q")
        J, _ = self._flows(q, np.zeros_like(q), self._bI)
        return _out(np.einsum("brk,r,brl->bkl", J, self._mass, J), single)

    def _terms(self, q, u, inputs):
        rows = np.concatenate([self._bI, self._bSe, self._bR]).astype(int)
        J, a = self._flows(q, u, rows)
        nI, nS = len(self._bI), len(self._bSe)
        JI, JS, JR = J[:, :nI], J[:, nI:nI + nS], J[:, nI + nS:]
        src = self._source_values(inputs, q.shape[0])
        eS = np.stack([src[n] for n in self.Se], -1) if self.Se else np.zeros((q.shape[0], 0))
        M = np.einsum("brk,r,brl->bkl", JI, self._mass, JI)
        h = np.einsum("brk,br->bk", JS, eS) - np.einsum("brk,r,br->bk", JI, self._mass, a[:, :nI])
        if len(self._bR):
            h -= np.einsum("brk,r,brl,bl->bk", JR, self._r, JR, u)
        return M, h

    def bias(self, q, u, inputs=None):
        """``h(q, u, inputs)``, the right-hand side of ``M du = h`` (sources, convective terms, R).

        Examples
        --------
        >>> from gaitdyn.bondgraph.chains import leg3_graph
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> chain = leg3_graph(segment_parameters(1.741, 73.0))
        >>> h = chain.equations.bias(np.zeros(3), np.zeros(3), np.zeros(3))   # hanging, at rest
        >>> (h.round(4) + 0.0).tolist()   # only the foot's weight, in front of the ankle, has a moment
        [0.0, 0.0, -0.5101]
        """
        q, u, single = _batches((q, self.nu, "q"), (u, self.nu, "u"))
        return _out(self._terms(q, u, inputs)[1], single)

    def accelerations(self, q, u, inputs=None):
        """``du/dt = M(q)^-1 h(q, u, inputs)``, batched over the first axis.

        Examples
        --------
        See the class example.
        """
        q, u, single = _batches((q, self.nu, "q"), (u, self.nu, "u"))
        M, h = self._terms(q, u, inputs)
        return _out(np.linalg.solve(M, h[..., None])[..., 0], single)

    def rhs(self, t, x, inputs=None):
        """``d[q, u]/dt`` for :func:`scipy.integrate.solve_ivp` (``inputs`` constant or ``inputs(t)``).

        Examples
        --------
        >>> from gaitdyn.bondgraph.chains import leg3_graph
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> eq = leg3_graph(segment_parameters(1.741, 73.0)).equations
        >>> eq.rhs(0.0, [0, 0, 0, 1.0, 0, 0], np.zeros(3))[:3].tolist()   # dq/dt = u
        [1.0, 0.0, 0.0]
        """
        x = np.asarray(x, dtype=float)
        q, u = x[: self.nu], x[self.nu:]
        inp = inputs(t) if callable(inputs) else inputs
        return np.concatenate([u, self.accelerations(q, u, inp)])

    # -- bookkeeping -------------------------------------------------------------------------

    def bond_variables(self, q, u, du, inputs=None):
        """Efforts and flows of every bond at ``(q, u, du)``, and the generalized residuals.

        Returns
        -------
        efforts, flows : ndarray, shape (N, n_bonds)
        residual : ndarray, shape (N, nu)
            The effort the imposed generalized flows would have to supply at each generalized
            junction: zero when ``du`` solves the equations.

        Examples
        --------
        >>> from gaitdyn.bondgraph.chains import leg3_graph
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> eq = leg3_graph(segment_parameters(1.741, 73.0)).equations
        >>> q, u, tau = np.array([0.3, 0.1, -0.2]), np.array([1.0, -2.0, 0.5]), np.zeros(3)
        >>> e, f, r = eq.bond_variables(q, u, eq.accelerations(q, u, tau), tau)
        >>> bool(np.abs(r).max() < 1e-9)
        True
        """
        q, u, du, single = _batches((q, self.nu, "q"), (u, self.nu, "u"), (du, self.nu, "du"))
        J, a = self._flows(q, u)
        flows = np.einsum("brk,bk->br", J, u)
        rates = np.einsum("brk,bk->br", J, du) + a
        src = self._source_values(inputs, q.shape[0])
        mod_val, _ = self.moduli(q)
        g = self.graph

        def port(target, kind, name, values):
            el = g.elements[name]
            b = target[1]
            if el.kind == "Se":
                return src[name]
            if el.kind == "I":
                return float(el.value) * rates[:, b]
            return float(el.value) * values[("f", b)]  # R, flow in

        values = {("f", b): flows[:, b] for b in range(len(g.bonds))}
        values = self._run(values, port, mod_val)
        efforts = np.stack([values[("e", b)] for b in range(len(g.bonds))], -1)
        residual = np.stack([sum(_junction_sign(g, b, j) * efforts[:, b] for b in g.bonds_of(j))
                             for j in g.generalized], -1)
        return _out(efforts, single), _out(flows, single), _out(residual, single)

    def momenta(self, q, u):
        """Energy variables ``p = m f`` of the I elements, shape ``(N, n_I)``.

        Examples
        --------
        >>> from gaitdyn.bondgraph.chains import leg3_graph
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> eq = leg3_graph(segment_parameters(1.741, 73.0)).equations
        >>> eq.momenta(np.zeros(3), np.zeros(3)).shape
        (9,)
        """
        q, u, single = _batches((q, self.nu, "q"), (u, self.nu, "u"))
        J, _ = self._flows(q, u, self._bI)
        return _out(self._mass * np.einsum("brk,bk->br", J, u), single)

    def stored_energy(self, q, u):
        """Energy in the I elements, ``sum p^2 / (2 m)``: the kinetic energy, shape ``(N,)``.

        Examples
        --------
        >>> from gaitdyn.bondgraph.chains import leg3_graph
        >>> from gaitdyn.anthropometry import segment_parameters
        >>> eq = leg3_graph(segment_parameters(1.741, 73.0)).equations
        >>> float(eq.stored_energy(np.zeros(3), np.zeros(3)))
        0.0
        """
        p = self.momenta(q, u)
        return np.sum(p**2 / (2 * self._mass), axis=-1)
