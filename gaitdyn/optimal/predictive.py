"""Predictive gait: minimum effort at a given speed, from a generic guess, no normative data.

The cost is ``mean_t sum_j (tau_j / (m g * 1 m))^2`` (squared joint torques) plus three
regularisers (:class:`Regularisation`): the torque rate
``mean_t sum_j (tau_j' / (m g * 1 m / 0.1 s))^2``, the contact-force rate of
:meth:`Collocation.force_rate` and the slip penalty of :meth:`Collocation.slipping`, under the
same collocation, symmetry, contact and joint-limit constraints as the tracking problem. The
initial guess is generic: sinusoidal hip angles of +-0.3 rad, knee flexion ``0.3 (1 - cos)``
peaking at 0.6 rad at 60 % of the half stride (on the leg that starts the half stride in stance:
the guess's timing is not a human one), the ankle at 0, the HAT upright, the pelvis at the height
that puts the lowest contact point on the ground and advancing so that the stance heel does not
slide (which sets the guess's duration); the duration is free in 0.3-0.8 s.

The regularisers are small beside the effort at the optimum (:data:`REGULARISATION`): with each
at weight 1 they made up 70 % of the objective at 1.3 m/s (effort 0.027, force rate 0.048, torque
rate 0.016, slip 0.003), and the optimum was theirs, not the effort's: a stance knee flexed 40°
(a crouch softens the loading the force rate charges), one vertical-force hump, and fore-aft
forces within 0.03 body weights (the smooth friction gives 0.2 body weights only to a foot
sliding at 1.3 cm/s, which the slip penalty at weight 1 charged 15 times the effort). With the
small weights the effort falls to 0.008 and the gait has a stance knee of 18°, two vertical
peaks, braking and propulsion of 0.13 / 0.15 body weights and a 63 % stance; a loaded contact
point slides by at most 3 mm over its stance.

The guess cannot be solved with those weights directly (IPOPT's iteration limit), so it is solved
with :data:`GUESS_REGULARISATION` (all 1) at :data:`START_SPEED` (1.3 m/s) on 40 nodes, for
:data:`REFERENCE_SUBJECT` (the 1.80 m, 72.6 kg male), and that gait is continued: in the weights
(:func:`regularisation_steps`, two steps); to the subject, in equal steps of every body parameter
(:func:`subject_steps`; a step IPOPT cannot solve is halved, up to :data:`SUBJECT_HALVINGS`
times); then in speed (:func:`continuation_speeds`, steps of at most :data:`SPEED_STEP`); each
solve started from the one before, and the last refined to 80 and then 100 nodes
(:func:`~gaitdyn.optimal.solving.solve_from`). The start, the reference subject's gait at the
small weights (:func:`reference_start`), can be solved once and shared by several gaits
(``start=``). Every solve after the first is warm-started, its barrier parameter kept small
(:meth:`~gaitdyn.optimal.collocation.Collocation.solve`). From the guess directly, the guess's
solve stopped short for every other subject tried (1.70 m, 65 kg; 1.75 m, 72.6 kg and 1.90 m, 85
kg males; 1.60 m, 55 kg, 1.65 m, 60 kg and 1.70 m, 65 kg females); by continuation a 1.65 m, 60 kg
female at 1.1 m/s takes four steps (72-103 iterations each), a 1.90 m, 85 kg male four quarter
steps (the first of two half steps failed and was halved).

Measured for the 1.80 m, 72.6 kg male (``pipelines/bench_optimal.py``): strides 1.07,
1.32, 1.47 m at 1.0, 1.3, 1.6 m/s, stance 66.5, 62.9, 60.4 % of the cycle, 34-40 s each; an ABA
forward simulation driven by the torques leaves the solution by 0.61°, 0.93°, 0.88° within 0.2 s
(on 80 nodes by 1.6° at 1.3 m/s: the swing ankle, nearly torque-free, swings from -47° to +20°
after toe-off). Refined to 110 nodes instead, the 1.3 m/s gait leaves it by 0.78°, but the 1.6 m/s
refinement then stops at an "acceptable" point. Other subjects: the 1.65 m, 60 kg female at
1.1 m/s 0.60°, a 1.70 m, 65 kg male at 1.2 m/s 0.83°, a 1.90 m, 85 kg male at 1.4 m/s 1.13°.

Examples
--------
>>> from gaitdyn.anthropometry import segment_parameters
>>> sol = solve_predictive(segment_parameters(1.80, 72.6, "male"), 1.3)  # doctest: +SKIP
>>> sol.stride_length > 1.0                                                # doctest: +SKIP
True
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from gaitdyn.errors import ConvergenceError, ModelError
from gaitdyn.optimal.collocation import Collocation, HalfStride
from gaitdyn.optimal.solution import WalkingSolution
from gaitdyn.optimal.solving import make_solution, pelvis_height, solve_from

#: Speed (m/s) at which the generic guess is solved; every other speed is reached from that solution.
START_SPEED = 1.3
#: Largest speed change (m/s) of one continuation step.
SPEED_STEP = 0.1


@dataclass(frozen=True)
class Regularisation:
    """Weights of the three regularisers beside the squared torques (see the module docstring).

    Attributes
    ----------
    torque_rate : float
        Of :meth:`~gaitdyn.optimal.collocation.Collocation.torque_rate`.
    force_rate : float
        Of :meth:`~gaitdyn.optimal.collocation.Collocation.force_rate`.
    slipping : float
        Of :meth:`~gaitdyn.optimal.collocation.Collocation.slipping`.

    Examples
    --------
    >>> print(REGULARISATION)
    torque rate 0.1, force rate 0.04, slipping 0.01
    """

    torque_rate: float
    force_rate: float
    slipping: float

    def __str__(self) -> str:
        return f"torque rate {self.torque_rate:.3g}, force rate {self.force_rate:.3g}, slipping {self.slipping:.3g}"


#: The weights the generic guess is solved with (from it, the gait's own weights stop at IPOPT's
#: iteration limit).
GUESS_REGULARISATION = Regularisation(1.0, 1.0, 1.0)
#: The predictive gait's weights: each regulariser a fraction of the effort term at the optimum.
REGULARISATION = Regularisation(0.1, 0.04, 0.01)
#: Largest factor by which one step of the weights' continuation changes a weight.
WEIGHT_FACTOR = 10.0
#: The subject the generic guess is solved for (height m, mass kg, sex): issue 14's. Another
#: subject's gait is reached from his (:func:`subject_steps`).
REFERENCE_SUBJECT = (1.80, 72.6, "male")
#: Largest fraction by which one step of the subject continuation changes a body parameter.
SUBJECT_STEP = 0.15
#: The body parameters of a segment that the subject continuation steps (fields of
#: :class:`~gaitdyn.anthropometry.scaling.Segment`).
SEGMENT_PARAMETERS = ("mass", "length", "com", "inertia", "ankle_from_heel", "ankle_height")
#: A subject step that IPOPT cannot solve is halved, at most this many times.
SUBJECT_HALVINGS = 3


def generic_guess(problem: HalfStride, speed: float):
    """A generic walking-like guess ``(s, sd, sdd, duration)`` on the nodes (see the module docstring).

    The right leg is the stance leg: the pelvis advances so that its heel does not slide, which
    sets the guess's duration (the half-stride advance divided by ``speed``).
    """
    n, tree = problem.n_nodes, problem.tree
    phase = np.linspace(0.0, 1.0, n)  # of the half stride
    s = np.zeros((n, problem.ns))
    for side, shift in (("r", 0.0), ("l", np.pi)):
        ph = np.pi * phase + shift
        s[:, tree.segment_index(f"hip_{side}")] = 0.3 * np.cos(ph)
        # knee extension (negative in flexion): -0.3 (1 - cos) peaks at -0.6 rad at 60 % of the half stride
        s[:, tree.segment_index(f"knee_{side}")] = -0.3 * (1 - np.cos(ph + 0.4 * np.pi))
    _, _, _, points = problem.evaluate(s, np.zeros_like(s), np.zeros_like(s))
    heel = points[:, 0]  # heel_r, x relative to the pelvis
    s[:, 0] = heel[0] - heel
    duration = float(s[-1, 0] / speed)
    s[:, 1] = pelvis_height(problem, s)
    t = phase * duration
    sd = np.gradient(s, t, axis=0)
    sdd = np.gradient(sd, t, axis=0)
    return s, sd, sdd, duration


def continuation_speeds(speed: float, start: float = START_SPEED, step: float = SPEED_STEP) -> list[float]:
    """The speeds (m/s) at which the coarse mesh is solved on the way from ``start`` to ``speed``.

    ``start`` first, then equal steps of at most ``step`` ending at ``speed``.

    Examples
    --------
    >>> [round(v, 3) for v in continuation_speeds(1.0)]
    [1.3, 1.2, 1.1, 1.0]
    >>> continuation_speeds(1.3), [round(v, 3) for v in continuation_speeds(1.35)]
    ([1.3], [1.3, 1.35])
    """
    n = int(np.ceil(abs(speed - start) / step - 1e-9))
    return [start, *np.linspace(start, speed, n + 1)[1:].tolist()]


def regularisation_steps(target: Regularisation, start: Regularisation = GUESS_REGULARISATION,
                         factor: float = WEIGHT_FACTOR) -> list[Regularisation]:
    """The weights with which the guess's gait is solved on the way from ``start`` to ``target``.

    ``start`` first, then steps equal in the logarithm of each weight, none changing a weight by
    more than ``factor``, ending at ``target``.

    Examples
    --------
    >>> [str(w) for w in regularisation_steps(Regularisation(0.1, 1.0, 0.1), factor=10.0)]
    ['torque rate 1, force rate 1, slipping 1', 'torque rate 0.1, force rate 1, slipping 0.1']
    >>> len(regularisation_steps(GUESS_REGULARISATION))
    1
    """
    a, b = (np.log(dataclasses.astuple(w)) for w in (start, target))
    n = int(np.ceil(np.abs(b - a).max() / np.log(factor) - 1e-9))
    return [start, *(Regularisation(*np.exp(a + (b - a) * k / n).tolist()) for k in range(1, n + 1))]


def _segment_values(seg) -> dict:
    """The body parameters of a segment that the subject continuation steps (numbers, or the
    inertias' tuple), by field name: those of :data:`SEGMENT_PARAMETERS` that it has."""
    return {k: getattr(seg, k) for k in SEGMENT_PARAMETERS if getattr(seg, k) is not None}


def _body_parameters(p) -> np.ndarray:
    """Every positive body parameter of a subject: height, mass and :func:`_segment_values`."""
    values = [p.height, p.mass]
    for seg in p.segments.values():
        for v in _segment_values(seg).values():
            values += list(np.atleast_1d(v))
    return np.array(values, float)


def _blend(a, b, t: float):
    """The subject ``(1 - t) a + t b``, parameter by parameter (``b``'s sex and table)."""
    def mix(x, y):
        if isinstance(x, tuple):
            return tuple(mix(u, w) for u, w in zip(x, y, strict=True))
        return (1.0 - t) * x + t * y

    segments = {name: dataclasses.replace(sa, **{k: mix(v, getattr(sb, k)) for k, v in _segment_values(sa).items()})
                for (name, sa), sb in zip(a.segments.items(), b.segments.values(), strict=True)}
    return dataclasses.replace(b, height=mix(a.height, b.height), mass=mix(a.mass, b.mass), segments=segments,
                               hip_half_width=mix(a.hip_half_width, b.hip_half_width))


def subject_steps(target, reference=None, step: float = SUBJECT_STEP) -> int:
    """How many equal steps of the body parameters take ``reference``'s gait to ``target``'s.

    None of them changes any parameter by more than a fraction ``step``; ``reference`` is
    :data:`REFERENCE_SUBJECT` from ``target``'s table by default. 0: ``target`` is the reference.

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> [subject_steps(segment_parameters(*s)) for s in ((1.80, 72.6, "male"), (1.75, 72.6, "male"),
    ...                                                 (1.65, 60.0, "female"))]
    [0, 1, 4]
    """
    if reference is None:
        reference = _reference(target.table)[0]
    change = np.abs(np.log(_body_parameters(target) / _body_parameters(reference))).max()
    return int(np.ceil(change / np.log1p(step) - 1e-9))


def _reference(table: str):
    """:data:`REFERENCE_SUBJECT` from ``table``, and how the console names him."""
    from gaitdyn.anthropometry import segment_parameters

    reference = segment_parameters(*REFERENCE_SUBJECT, table=table)
    return reference, f"the {reference.height:g} m, {reference.mass:g} kg {reference.sex}"


def _solve(half: HalfStride, v: float, weights: Regularisation, previous: WalkingSolution | None, fraction: float,
           body: str, named: str, verbose: bool) -> WalkingSolution:
    """One solve of the continuation: the gait of ``body`` (a URDF, ``fraction`` of the way from
    the reference subject, ``named``, to the subject) at ``v`` m/s on ``half``'s mesh with these
    weights, from ``previous`` or, without it, from the generic guess."""
    col = Collocation(half, v, (0.3, 0.8))
    objective = (col.time_mean((col.tau / half.weight) ** 2) + weights.torque_rate * col.torque_rate()
                 + weights.force_rate * col.force_rate() + weights.slipping * col.slipping())
    guess = None
    if previous is None:
        s, sd, sdd, duration = generic_guess(half, v)
        guess = (s, sd, sdd, float(np.clip(duration, 0.31, 0.79)))
    start = ("the generic guess" if previous is None
             else f"the {previous.speed:g} m/s gait on {previous.problem.n_nodes} nodes")
    who = ("" if fraction == 1.0 else f" of {named}" if fraction == 0.0
           else f" of a subject {100 * fraction:.0f} % of the way from {named}")
    where = f"predictive gait{who} at {v:g} m/s on {half.n_nodes} nodes ({weights}), from {start}"
    if verbose:
        print(where, flush=True)
    try:
        values, stats = solve_from(col, objective, guess, previous, verbose=verbose, warm=True)
    except ConvergenceError as exc:
        raise ConvergenceError(f"{where}: {exc}") from exc
    stats["regularisation"] = dataclasses.asdict(weights)
    stats["subject_fraction"] = fraction
    return make_solution("predictive", body, col, values, stats)


def reference_start(table: str = "de_leva", *, n_nodes: int = 40, regularisation: Regularisation = REGULARISATION,
                    verbose: bool = False) -> WalkingSolution:
    """Where every predictive gait starts: the generic guess solved for :data:`REFERENCE_SUBJECT`.

    Solved at :data:`START_SPEED` on ``n_nodes`` with :data:`GUESS_REGULARISATION`, and continued
    to ``regularisation`` (:func:`regularisation_steps`). :func:`solve_predictive` computes it
    unless given it (``start=``): gaits of several speeds or subjects can then share it (about
    20 s on two cores).

    Parameters
    ----------
    table : str
        The anthropometric table of the subjects it is to start (:func:`gaitdyn.anthropometry.segment_parameters`).
    n_nodes : int
        The first mesh of the gaits it is to start (``coarse[0]`` of :func:`solve_predictive`).
    regularisation : Regularisation
        Their weights.
    verbose : bool
        As in :func:`solve_predictive`.

    Returns
    -------
    WalkingSolution
        Its stats' ``subject_fraction`` is 0 (the reference subject's gait).

    Examples
    --------
    >>> from gaitdyn.anthropometry import segment_parameters
    >>> start = reference_start()                                                        # doctest: +SKIP
    >>> slow, fast = (solve_predictive(segment_parameters(1.80, 72.6, "male"), v, start=start)
    ...               for v in (1.0, 1.6))                                               # doctest: +SKIP
    """
    from gaitdyn.models import body7, load

    reference, named = _reference(table)
    body = body7(reference)
    half = HalfStride(load(body).model, n_nodes=n_nodes)
    sol = None
    for weights in regularisation_steps(regularisation):
        sol = _solve(half, START_SPEED, weights, sol, 0.0, body, named, verbose)
    return sol


def _check_start(start: WalkingSolution, body: str, n_nodes: int, regularisation: Regularisation) -> None:
    """Refuse a ``start`` that is not :func:`reference_start`'s gait for this continuation."""
    stats, weights = start.stats, dataclasses.asdict(regularisation)
    found = {"a predictive gait": start.kind == "predictive", "the reference subject's body": start.urdf == body,
             f"{n_nodes} nodes": start.problem.n_nodes == n_nodes,
             f"{START_SPEED:g} m/s": abs(start.speed - START_SPEED) < 1e-9,
             f"the weights ({regularisation})": np.allclose(  # the last step's exp(log(w)), to rounding
                 [stats.get("regularisation", {}).get(k, np.nan) for k in weights], list(weights.values()),
                 rtol=1e-12, atol=0.0)}
    wrong = [what for what, ok in found.items() if not ok]
    if wrong:
        raise ModelError(f"start is not this gait's start: it lacks {', '.join(wrong)}; "
                         f"give reference_start(n_nodes={n_nodes}, regularisation=...) of the same table and weights")


def solve_predictive(params, speed: float, *, n_nodes: int = 100, coarse: int | tuple[int, ...] | None = (40, 80),
                     regularisation: Regularisation = REGULARISATION, problem: HalfStride | None = None,
                     start: WalkingSolution | None = None, verbose: bool = False) -> WalkingSolution:
    """Solve the minimum-effort gait of a ``body7`` subject at ``speed`` m/s (see the module docstring).

    Parameters
    ----------
    params : SubjectParameters
        Any subject (one other than :data:`REFERENCE_SUBJECT` is reached by continuation from his gait).
    speed : float
        m/s.
    n_nodes : int
        Collocation nodes of the half stride.
    coarse : int or tuple of int, optional
        Mesh refinement: the generic guess and the continuations are solved on the first
        ``coarse`` mesh, the last of them then refined through the others to ``n_nodes`` (a
        ``coarse`` mesh not coarser than ``n_nodes`` is left out). ``None``: all on ``n_nodes``.
    regularisation : Regularisation
        Weights of the gait's regularisers (the generic guess is first solved with
        :data:`GUESS_REGULARISATION`, then continued to these).
    problem : HalfStride, optional
        A prebuilt problem of the same model for the final mesh (reuses its node function).
    start : WalkingSolution, optional
        :func:`reference_start` of the same table, first mesh and weights, which is then not solved again.
    verbose : bool
        Print a line naming each solve (speed, weights, nodes, what it starts from) and IPOPT's iterations.

    Returns
    -------
    WalkingSolution
        Its ``stats``: IPOPT's of the last solve, each holding the one before it under ``"coarse"``
        (its ``n_nodes``, ``speed``, ``regularisation`` and ``subject_fraction``, 0 for the
        reference subject and 1 for ``params``, say which it was).

    Raises
    ------
    ConvergenceError
        A solve of the continuation that IPOPT did not solve (named in the message).
    ModelError
        A ``start`` that is not this continuation's (its subject, mesh, speed or weights).
    """
    from gaitdyn.models import body7, load

    urdf = body7(params)
    final = problem if problem is not None else HalfStride(load(urdf).model, n_nodes=n_nodes)
    meshes = [HalfStride(final.model, n_nodes=int(m)) for m in np.atleast_1d(coarse if coarse is not None else [])
              if m < final.n_nodes] + [final]
    reference, named = _reference(params.table)
    n_steps = subject_steps(params, reference)

    def solve(half, v, weights, previous, fraction=1.0, body=urdf):
        return _solve(half, v, weights, previous, fraction, body, named, verbose)

    if start is None:
        start = reference_start(params.table, n_nodes=meshes[0].n_nodes, regularisation=regularisation,
                                verbose=verbose)
    else:
        _check_start(start, body7(reference), meshes[0].n_nodes, regularisation)
    sol, done = start, (0.0 if n_steps else 1.0)
    step = 1.0 / max(n_steps, 1)
    while done < 1.0:
        fraction = 1.0 if done + step > 1.0 - 1e-9 else done + step
        body = urdf if fraction == 1.0 else body7(_blend(reference, params, fraction))
        half = meshes[0] if fraction == 1.0 else HalfStride(load(body).model, n_nodes=meshes[0].n_nodes)
        try:
            sol = solve(half, START_SPEED, regularisation, sol, fraction, body)
        except ConvergenceError as exc:
            if step * n_steps * 2**SUBJECT_HALVINGS <= 1.0 + 1e-9:
                raise
            if verbose:
                print(f"{exc}; halving the subject step", flush=True)
            step /= 2
            continue
        done = fraction
    for v in continuation_speeds(speed)[1:]:
        sol = solve(meshes[0], v, regularisation, sol)
    for half in meshes[1:]:
        sol = solve(half, speed, regularisation, sol)
    return sol
