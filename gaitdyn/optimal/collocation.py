"""Direct collocation of a symmetric half stride of a planar walker with smooth contact (IPOPT).

The problem
    One half stride, from a right heel strike's neighbourhood to the corresponding left one, on
    ``N`` nodes over a free duration ``T`` (bounded). The variables at each node are the minimal
    world coordinates ``s``, their rates ``sd`` and accelerations ``sdd`` (see
    :mod:`gaitdyn.optimal.casadi_dynamics`). Trapezoidal collocation links them (``s' = sd``,
    ``sd' = sdd``), and the dynamics are *implicit*: at every node the inverse-dynamics residual
    of the root, ``ID(s, sd, sdd) - J^T F_contact`` in its three root coordinates, must vanish
    (no residual force or moment: every load comes from the ground), and the joint torques are the
    remaining entries of the same expression (Puchaud et al. 2023 found this faster and more robust
    than explicit forward dynamics). Left-right symmetry closes the half stride: the last node is
    the first one with the legs swapped and the pelvis advanced by ``speed * T`` (positions, rates
    and accelerations, so the torques are continuous across the boundary). Joint angles stay
    within the model's limits (Pinocchio's ``lowerPositionLimit`` / ``upperPositionLimit``) and the
root segment within :data:`ROOT_TILT` of upright.

The solver is IPOPT with MUMPS through :class:`casadi.Opti`, the whole graph expanded to SX, with
the adaptive barrier parameter chosen by Mehrotra's probing heuristic. The Hessian of the
Lagrangian is assembled from one node's derivatives (:mod:`gaitdyn.optimal.lagrangian`): the
same matrix as CasADi's own, which took 16.5 s to build on 160 nodes, against 0.6 s.

IPOPT's default oracle (the quality function) took 253-365 iterations on the tracking problem,
most of each iteration's time, and the count and the local optimum reached changed with the BLAS
thread count; probing takes 119 with either thread count, to the same point
(``pipelines/bench_optimal.py``). The monotone strategy takes 107, to an optimum whose fore-aft
force crosses zero three times in stance.

Examples
--------
>>> from gaitdyn.anthropometry import segment_parameters
>>> from gaitdyn.models import body7, load
>>> p = HalfStride(load(body7(segment_parameters(1.80, 72.6, "male"))).model, n_nodes=11)
>>> p.mirror.shape, p.ns
((9, 9), 9)
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np

from gaitdyn.errors import ConvergenceError, ModelError
from gaitdyn.optimal.casadi_dynamics import PlanarTree
from gaitdyn.optimal.contact import CONTACT_POINTS, ContactModel, contact_frames
from gaitdyn.optimal.lagrangian import lagrangian_hessian

#: Largest tilt of the root segment from upright, rad.
ROOT_TILT = np.radians(30.0)

#: Distance (s) from a bound within which an optimum's half-stride duration counts as on it: the
#: predictive gait at 0.5 and 0.4 m/s ended 2e-6 and 2e-5 s from its 0.8 s bound (an interior
#: point's distance from an active bound), at 0.6 m/s 0.064 s.
ON_BOUND = 1e-3

#: IPOPT's initial barrier parameter for a warm-started solve (:meth:`Collocation.solve`).
WARM_BARRIER = 1e-5


def _swap_side(name: str) -> str:
    for a, b in (("_r", "_l"), ("_l", "_r")):
        if name.endswith(a):
            return name[: -len(a)] + b
    raise ModelError(f"joint {name!r} has no _r/_l side suffix: the walker must be left-right symmetric")


class HalfStride:
    """The collocation problem's structure: node functions, mirror map and joint bounds.

    Parameters
    ----------
    model : pinocchio.Model
        ``body7`` (its frames ``heel_s`` and ``mth_s`` carry the contact points).
    contact : ContactModel, optional
        Default: :meth:`ContactModel.for_body_weight` of the model's weight.
    n_nodes : int
        Collocation nodes of the half stride, both ends included.

    Attributes
    ----------
    node : casadi.Function
        ``(s, sd, sdd) -> (root_residual (3), tau (n_joints), forces (2 * points), points (2 * points),
        slip)``: N, N m, N (Fx, Fy per contact frame), m (x, y per contact frame) and
        ``sum Fy xd^2`` (N m^2/s^2) of the contact points.
    stacked : casadi.Function
        The same as one input ``z = (s, sd, sdd)`` and one output, the five stacked; ``sizes`` their lengths.
    mirror : numpy.ndarray, shape (ns, ns)
        Permutation that swaps the left and right joints of ``s``.
    """

    def __init__(self, model, contact: ContactModel | None = None, *, n_nodes: int = 40):
        if n_nodes < 5:
            raise ModelError(f"n_nodes must be at least 5, got {n_nodes}")
        self.model = model
        self.tree = PlanarTree(model)
        self.ns = self.tree.ns
        self.n_nodes = n_nodes
        self.mass = float(sum(model.inertias[j].mass for j in range(1, model.njoints)))
        self.weight = self.mass * float(np.linalg.norm(self.tree.gravity))
        self.contact = contact or ContactModel.for_body_weight(self.weight)
        self.frames = contact_frames()
        names = self.tree.joint_names
        self.mirror = np.eye(self.ns)
        perm = [0, 1, 2] + [3 + names.index(_swap_side(n)) for n in names]
        self.mirror = self.mirror[perm]
        self.lower = np.array(model.lowerPositionLimit[4:])
        self.upper = np.array(model.upperPositionLimit[4:])
        self.node, self.stacked, self.sizes = self._node_functions()

    def _node_functions(self) -> tuple[ca.Function, ca.Function, list[int]]:
        s, sd, sdd = ca.SX.sym("s", self.ns), ca.SX.sym("sd", self.ns), ca.SX.sym("sdd", self.ns)
        gen = ca.SX.zeros(self.ns)
        forces, points, slips = [], [], []
        for frame in self.frames:
            p = self.tree.point(frame)(s)
            jac = ca.jacobian(p, s)
            pd = jac @ sd
            fx, fy = self.contact.force(p, pd)
            f = ca.vertcat(fx, fy)
            gen += jac.T @ f
            forces.append(f)
            points.append(p)
            slips.append(fy * pd[0] ** 2)
        tau = self.tree.inverse_dynamics(s, sd, sdd) - gen
        outputs = [tau[:3], tau[3:], ca.vertcat(*forces), ca.vertcat(*points), ca.sum1(ca.vertcat(*slips))]
        node = ca.Function("node", [s, sd, sdd], outputs, ["s", "sd", "sdd"],
                           ["residual", "tau", "forces", "points", "slip"])
        stacked = ca.Function("node_stacked", [ca.vertcat(s, sd, sdd)], [ca.vertcat(*outputs)], ["z"], ["y"])
        return node, stacked, [o.shape[0] for o in outputs]

    def evaluate(self, s, sd, sdd):
        """The node function on arrays of nodes (rows), as numpy arrays with nodes on the first axis."""
        out = self.node.map(len(s))(np.asarray(s).T, np.asarray(sd).T, np.asarray(sdd).T)
        return tuple(np.asarray(o).T for o in out[:4])


class Collocation:
    """An :class:`casadi.Opti` problem over one half stride of :class:`HalfStride` (see module doc).

    Parameters
    ----------
    problem : HalfStride
    speed : float
        Average forward speed, m/s (pelvis advance over the half stride divided by ``T``).
    duration_bounds : (float, float)
        Bounds of the half-stride duration ``T``, s.

    Attributes
    ----------
    Z : casadi.MX, shape (3 ns, N)
        The first decision variable: ``(s, sd, sdd)`` of every node (columns); ``S``, ``SD``,
        ``SDD`` (shape (ns, N)) its three parts, ``T`` the duration.
    Y : casadi.MX
        :attr:`HalfStride.stacked` at every node (columns), and its parts ``residual``, ``tau``,
        ``forces``, ``points`` and ``slip``.
    """

    def __init__(self, problem: HalfStride, speed: float, duration_bounds: tuple[float, float]):
        if not (np.isfinite(speed) and 0.2 <= speed <= 3.0):
            raise ModelError(f"walking speed must be 0.2-3.0 m/s, got {speed!r}")
        self.problem = problem
        self.speed = float(speed)
        ns, n = problem.ns, problem.n_nodes
        opti = ca.Opti()
        self.opti = opti
        # one variable for the nodes' (s, sd, sdd), node by node: :func:`lagrangian_hessian` needs them first
        self.Z = opti.variable(3 * ns, n)
        self.S, self.SD, self.SDD = self.Z[:ns, :], self.Z[ns:2 * ns, :], self.Z[2 * ns:, :]
        self.T = opti.variable()
        self.h = self.T / (n - 1)
        self.Y = problem.stacked.map(n)(self.Z)
        self.residual, self.tau, self.forces, self.points, self.slip = ca.vertsplit(
            self.Y, list(np.cumsum([0, *problem.sizes])))
        S, SD, SDD, h = self.S, self.SD, self.SDD, self.h
        # the last node is the first one mirrored: its residual and bounds would repeat node 0's
        # constraints (linearly dependent, which IPOPT's step computation cannot take)
        opti.subject_to(ca.vec(self.residual[:, :-1]) / problem.weight == 0)
        opti.subject_to(ca.vec(S[:, 1:] - S[:, :-1] - h / 2 * (SD[:, 1:] + SD[:, :-1])) == 0)
        opti.subject_to(ca.vec(SD[:, 1:] - SD[:, :-1] - h / 2 * (SDD[:, 1:] + SDD[:, :-1])) == 0)
        advance = ca.DM.zeros(ns)
        advance[0] = 1.0
        M = ca.DM(problem.mirror)
        opti.subject_to(S[:, -1] - M @ S[:, 0] - advance * self.speed * self.T == 0)
        opti.subject_to(SD[:, -1] - M @ SD[:, 0] == 0)
        opti.subject_to(SDD[:, -1] - M @ SDD[:, 0] == 0)
        opti.subject_to(S[0, 0] == 0)
        lo, hi = ca.DM(problem.lower), ca.DM(problem.upper)
        opti.subject_to(opti.bounded(ca.repmat(lo, 1, n - 1), S[3:, :-1], ca.repmat(hi, 1, n - 1)))
        self.duration_bounds = (float(duration_bounds[0]), float(duration_bounds[1]))
        opti.subject_to(opti.bounded(self.duration_bounds[0], self.T, self.duration_bounds[1]))
        # the root segment (the HAT) stays within 30 deg of upright: without it a predictive solve
        # can end upside down, "floating" on the discretisation error of a large rotation
        opti.subject_to(opti.bounded(-ROOT_TILT, S[2, :-1], ROOT_TILT))

    def time_mean(self, values):
        """Trapezoidal time average over the half stride of the column sums of a (rows, N) expression."""
        n = self.problem.n_nodes
        w = np.full(n, 1.0 / (n - 1))
        w[[0, -1]] *= 0.5
        return ca.sum1(values) @ ca.DM(w)

    def vertical_force(self, side: str):
        """The vertical ground reaction of one foot at every node (1, N), N: the sum over its contact points."""
        rows = [2 * i + 1 for i, f in enumerate(self.problem.frames) if f.endswith(f"_{side}")]
        return ca.sum1(self.forces[rows, :])

    def torque_rate(self, weights=None):
        """Mean squared rate of the joint torques, in units of (m g * 1 m / 0.1 s)^2 (a regulariser).

        ``weights``: one per joint (the order of :attr:`PlanarTree.joint_names`), multiplying each
        joint's squared rate; default all 1.
        """
        rate = (self.tau[:, 1:] - self.tau[:, :-1]) / self.h / (self.problem.weight / 0.1)
        if weights is not None:
            rate = rate * ca.DM(np.sqrt(np.asarray(weights, float)))
        return ca.sum1(ca.sum2(rate**2)) / (self.problem.n_nodes - 1)

    def force_rate(self):
        """Mean squared rate of the contact forces, in units of (20 body weights per second)^2.

        The regulariser that keeps the stiff contact from chattering from node to node (the
        trapezoidal rule damps no node-to-node oscillation); 20 BW/s is a heel strike's loading rate.
        """
        d = (self.forces[:, 1:] - self.forces[:, :-1]) / self.h / (20.0 * self.problem.weight)
        return ca.sum1(ca.sum2(d**2)) / (self.problem.n_nodes - 1)

    def slipping(self):
        """Mean over time of ``sum_p Fy_p xd_p^2``, in units of body weight x (2 cm/s)^2.

        The penalty on a loaded contact point's sliding: the smooth friction lets a foot creep
        (at ``v_slip`` for ``|Fx| = 0.76 mu Fy``), which an optimiser would otherwise use.
        """
        return self.time_mean(self.slip / self.problem.weight / 0.02**2)

    def brake_on_heels(self) -> None:
        """Constrain the fore-aft ground force on each heel point to braking (``Fx <= 0``) at every node.

        With the smooth friction ``Fx = -mu Fy tanh(xd / v_slip)`` this keeps a loaded heel from
        sliding backwards (``xd >= 0`` wherever ``Fy`` is not negligible); a heel off the ground
        carries no force and is free. A heel that lands with its forward velocity spent and slides
        back as it loads is pushed forward by the ground: a propulsive blip at touchdown, before the
        braking phase, which normal walking does not show (the heel lands moving forward and is braked).
        """
        heels = [2 * i for i, f in enumerate(self.problem.frames) if f.startswith(f"{CONTACT_POINTS[0]}_")]
        self.opti.subject_to(ca.vec(self.forces[heels, :-1]) / self.problem.weight <= 0)

    def set_guess(self, s, sd, sdd, duration):
        """Initial guess: arrays of shape (N, ns) and the duration (s)."""
        self.opti.set_initial(self.Z, np.vstack([np.asarray(s).T, np.asarray(sd).T, np.asarray(sdd).T]))
        self.opti.set_initial(self.T, duration)

    def solve(self, objective, *, verbose: bool = False, max_iter: int = 1000, warm: bool = False):
        """Minimise ``objective`` with IPOPT (MUMPS); returns (values dict, stats dict).

        ``warm``: the guess is a solution of a neighbouring problem (a coarser mesh, a nearby
        speed). The barrier parameter then starts at :data:`WARM_BARRIER` and only decreases
        (IPOPT's monotone strategy): the adaptive rule raises it to about 0.1 in the first
        iterations, which pushes the iterate off the warm start (measured on the predictive gait
        at 1.0 m/s, refined from 40 to 80 nodes: the iteration limit, against 79 iterations).

        Raises
        ------
        ConvergenceError
            When IPOPT stops without an optimal point (an "acceptable" one is refused too), or
            when the optimum's duration lies on one of its bounds (within :data:`ON_BOUND`): its
            cadence is then the bound's, not the problem's.
        """
        opti = self.opti
        opti.minimize(objective)
        opts = {"expand": True, "print_time": verbose,
                "ipopt": {"print_level": 5 if verbose else 0, "sb": "yes", "max_iter": max_iter, "tol": 1e-8,
                          "constr_viol_tol": 1e-10, "linear_solver": "mumps", "nlp_scaling_method": "gradient-based",
                          **({"mu_strategy": "monotone", "mu_init": WARM_BARRIER} if warm else
                             {"mu_strategy": "adaptive", "mu_oracle": "probing"})}}
        opts["hess_lag"] = lagrangian_hessian(opti, self.Z, self.problem.stacked, self.Y)
        opti.solver("ipopt", opts)
        t0 = time.perf_counter()
        try:
            sol = opti.solve()
        except RuntimeError as exc:
            stats = opti.stats()
            raise ConvergenceError(f"IPOPT did not converge: {stats.get('return_status', exc)} after "
                                   f"{stats.get('iter_count', '?')} iterations") from exc
        wall = time.perf_counter() - t0
        stats = sol.stats()
        if stats["return_status"] != "Solve_Succeeded":  # an "acceptable" point may violate the dynamics
            raise ConvergenceError(f"IPOPT stopped at a point that is only {stats['return_status']} after "
                                   f"{stats['iter_count']} iterations: not a solution")
        values = {k: np.asarray(sol.value(getattr(self, k))) for k in ("S", "SD", "SDD", "T")}
        lo, hi = self.duration_bounds
        if min(abs(float(values["T"]) - lo), abs(float(values["T"]) - hi)) < ON_BOUND:
            raise ConvergenceError(f"the optimum's half-stride duration is {float(values['T']):.3f} s, on its bound "
                                   f"({lo:.3f}-{hi:.3f} s allowed): the cadence would be the bound's, not the "
                                   f"optimum's (at {self.speed:g} m/s)")
        return values, {"iterations": int(stats["iter_count"]), "solve_time_s": wall,
                        "status": stats["return_status"], "objective": float(sol.value(objective)), "speed": self.speed}
