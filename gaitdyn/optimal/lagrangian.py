"""The exact Hessian of a collocation problem's Lagrangian, assembled from one node's derivatives.

CasADi's own Hessian of the expanded problem differentiates the whole graph at once: on the
tracking problem's 160 nodes that took 16.5 s of the 24.5 s spent building the solver, before
IPOPT's first iteration (one node's Hessian takes 0.05 s to build, and the assembly below 0.6 s).
The Lagrangian ``L(x) = lam_f f(x, Y) + lam_g^T g(x, Y)`` depends on the node function's outputs
``Y_k = y(z_k)`` at each node (``z_k`` the node's states, rates and accelerations), and the rest of
the problem (costs on the outputs, the collocation equations, symmetry, bounds) is cheap. With
``Phi(x, Y)`` that Lagrangian with the outputs taken as variables of their own and
``J = dY/dx`` (block diagonal: each output depends on its own node only), the chain rule gives

``d2L/dx2 = Phi_xx + Phi_xY J + J^T Phi_Yx + J^T Phi_YY J + sum_k d2/dz_k2 (Phi_Yk . y(z_k))``,

where every term is either ``Phi``'s own (a small graph) or one node function's Jacobian and
Hessian, evaluated at every node through :meth:`casadi.Function.map`. It is the same matrix, to
rounding, that CasADi would build: ``tests/test_optimal_lagrangian.py`` compares the two.

Examples
--------
>>> import casadi as ca
>>> opti = ca.Opti()
>>> Z = opti.variable(2, 3)                  # two values per node, three nodes, node-major
>>> z = ca.SX.sym("z", 2)
>>> node = ca.Function("node", [z], [ca.vertcat(z[0] * z[1], ca.sin(z[0]))])
>>> Y = node.map(3)(Z)
>>> opti.minimize(ca.sumsqr(Y[0, :]) + ca.sum2(Y[1, :]))
>>> opti.subject_to(Y[0, 0] == 1)
>>> hess = lagrangian_hessian(opti, Z, node, Y)
>>> lam_f = ca.MX.sym("lam_f")
>>> auto = ca.Function("auto", [opti.x, lam_f, opti.lam_g],
...                    [ca.triu(ca.hessian(lam_f * opti.f + ca.dot(opti.lam_g, opti.g), opti.x)[0])])
>>> x, lam = [0.3, -1.2, 0.7, 2.0, -0.4, 0.9], [0.5]
>>> bool(ca.norm_inf(ca.densify(hess(x, [], 1.5, lam) - auto(x, 1.5, lam))) < 1e-12)
True
"""

from __future__ import annotations

import casadi as ca
import numpy as np


def lagrangian_hessian(opti: ca.Opti, Z: ca.MX, node: ca.Function, Y: ca.MX) -> ca.Function:
    """IPOPT's ``hess_lag`` for an :class:`casadi.Opti` problem whose outputs ``Y`` come from ``node``.

    Parameters
    ----------
    opti : casadi.Opti
        The problem, its objective and every constraint set. ``Z`` must be its first variable, so
        that node ``k``'s values are the ``k``-th block of ``opti.x``.
    Z : casadi.MX, shape (nz, N)
        The node values, one column per node: ``node``'s input at node ``k`` is ``Z[:, k]``.
    node : casadi.Function
        SX function ``z (nz) -> y (ny)``, one input and one output.
    Y : casadi.MX, shape (ny, N)
        ``node.map(N)(Z)``, the outputs that ``opti``'s objective and constraints use. Any other use
        of ``node`` in them is differentiated with the rest of the problem: the Hessian stays exact,
        its construction as slow as CasADi's own.

    Returns
    -------
    casadi.Function
        ``(x, p, lam_f, lam_g) -> triu(d2/dx2 (lam_f f + lam_g^T g))``, the signature of
        :func:`casadi.nlpsol`'s ``hess_lag`` option.
    """
    nz, n = Z.shape
    ny = Y.shape[0]
    nx = opti.x.shape[0]
    where = np.asarray(ca.Function("where", [opti.x], [ca.vec(Z)])(np.arange(nx))).ravel()
    if not np.array_equal(where, np.arange(nz * n)):
        raise ValueError("Z must be the Opti problem's first variable")
    lam_f = ca.MX.sym("lam_f")
    x, p, lam_g = opti.x, opti.p, opti.lam_g
    # Phi: the Lagrangian with the node outputs as variables of their own, expanded to SX
    y = ca.MX.sym("y", ny, n)
    f, g = ca.graph_substitute([opti.f, opti.g], [Y], [y])
    phi = ca.Function("phi", [x, ca.vec(y), p, lam_f, lam_g], [lam_f * f + ca.dot(lam_g, g)]).expand()
    xs, ys = ca.SX.sym("x", nx), ca.SX.sym("y", ny * n)
    ps, lfs, lgs = ca.SX.sym("p", p.shape[0]), ca.SX.sym("lam_f"), ca.SX.sym("lam_g", lam_g.shape[0])
    value = phi(xs, ys, ps, lfs, lgs)
    grad_y = ca.gradient(value, ys)
    h_all = ca.hessian(value, ca.vertcat(xs, ys))[0]
    parts = ca.Function("phi_derivatives", [xs, ys, ps, lfs, lgs],
                        [h_all[:nx, :nx], h_all[nx:, :nx], h_all[nx:, nx:], grad_y])
    # one node's Jacobian and its outputs' Hessian weighted by w, at every node
    zs, ws = ca.SX.sym("z", nz), ca.SX.sym("w", ny)
    out = node(zs)
    node_jac = ca.Function("node_jacobian", [zs], [ca.jacobian(out, zs)]).map(n)
    node_hess = ca.Function("node_hessian", [zs, ws], [ca.hessian(ca.dot(ws, out), zs)[0]]).map(n)
    h_xx, h_yx, h_yy, g_y = parts(x, ca.vec(Y), p, lam_f, lam_g)
    rest = ca.MX(ny * n, nx - nz * n)
    jac = ca.horzcat(ca.diagcat(*ca.horzsplit(node_jac(Z), nz)), rest)  # dY/dx, (ny N, nx)
    second = ca.diagcat(*ca.horzsplit(node_hess(Z, ca.reshape(g_y, ny, n)), nz), ca.MX(nx - nz * n, nx - nz * n))
    cross = ca.mtimes(jac.T, h_yx)
    hess = h_xx + cross + cross.T + ca.mtimes([jac.T, h_yy, jac]) + second
    return ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [ca.triu(hess)],
                       ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
