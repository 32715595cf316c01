"""Dynamic consistency of a solved gait, checked with Pinocchio (independent of the CasADi equations).

- :func:`rnea_check`: Pinocchio's RNEA on the nodes' ``q, v, a`` with the contact forces as
  external forces gives the joint torques of the solution and a zero root wrench;
- :func:`forward_simulation`: Pinocchio's ABA, driven by the solution's joint torques (linear
  between nodes) with the contact model evaluated on Pinocchio's own frame kinematics, integrated
  from the first node (LSODA, which switches to a stiff method in contact; tight tolerances);
- :func:`consistency`: both, as ``gaitdyn simulate`` reports them.

Examples
--------
>>> err = rnea_check(solution)        # doctest: +SKIP
>>> err["tau_max_abs_Nm"] < 1e-6       # doctest: +SKIP
True
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicHermiteSpline

from gaitdyn.optimal.casadi_dynamics import to_pinocchio
from gaitdyn.optimal.solution import WalkingSolution


def _fext(model, data, frames, forces):
    """External forces (joint frames) of world point forces at the frames (kinematics already updated)."""
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    for name, f in zip(frames, forces, strict=True):
        fid = model.getFrameId(name)
        jid = model.frames[fid].parentJoint
        p = data.oMf[fid].translation
        F = np.array([f[0], f[1], 0.0])
        world = pin.Force(F, np.cross(p, F))
        fext[jid] = fext[jid] + data.oMi[jid].actInv(world)
    return fext


def rnea_check(sol: WalkingSolution) -> dict:
    """Largest deviations of Pinocchio's RNEA from the solution at its collocation nodes.

    Returns
    -------
    dict
        ``tau_max_abs_Nm``: joint torques, max |RNEA - solution| (N m); ``root_max_abs``: the
        root's force (N) and moment (N m) that RNEA needs beyond the contact forces (0 means
        no residual load).
    """
    model = sol.problem.model
    data = model.createData()
    n = sol.nodes
    q, v, a = to_pinocchio(n.s, n.sd, n.sdd)
    tau_err, root = 0.0, 0.0
    for k in range(len(q)):
        pin.framesForwardKinematics(model, data, q[k])
        tau = pin.rnea(model, data, q[k], v[k], a[k], _fext(model, data, n.frames, n.point_forces[k]))
        tau_err = max(tau_err, float(np.abs(tau[3:] - n.tau[k]).max()))
        root = max(root, float(np.abs(tau[:3]).max()))
    return {"tau_max_abs_Nm": tau_err, "root_max_abs": root}


def forward_simulation(sol: WalkingSolution, duration: float = 0.2, *, rtol: float = 1e-8) -> dict:
    """ABA simulation driven by the solution's torques; deviation of the angles from the solution.

    Returns
    -------
    dict
        ``time`` (s), ``s`` (simulated minimal coordinates), ``max_angle_error_deg`` over the
        root and joint angles, ``max_position_error_m`` of the root.
    """
    model = sol.problem.model
    data = model.createData()
    contact = sol.problem.contact
    n = sol.nodes
    frames = n.frames
    fids = [model.getFrameId(f) for f in frames]
    ns = sol.problem.ns

    def rhs(t, x):
        s, sd = x[:ns], x[ns:]
        q, v, _ = to_pinocchio(s[None], sd[None])
        q, v = q[0], v[0]
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        forces = []
        for fid in fids:
            p = data.oMf[fid].translation[:2]
            pd = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear[:2]
            forces.append(contact.force_numeric(p, pd))
        tau = np.zeros(model.nv)
        tau[3:] = [np.interp(t, n.time, n.tau[:, j]) for j in range(n.tau.shape[1])]
        acc = pin.aba(model, data, q, v, tau, _fext(model, data, frames, forces))
        c, sn = np.cos(s[2]), np.sin(s[2])
        ax, ay = acc[0] - sd[2] * v[1], acc[1] + sd[2] * v[0]
        sdd = np.concatenate([[c * ax - sn * ay, sn * ax + c * ay], acc[2:]])
        return np.concatenate([sd, sdd])

    t_eval = np.linspace(0.0, duration, 201)
    out = solve_ivp(rhs, (0.0, duration), np.concatenate([n.s[0], n.sd[0]]), method="LSODA", rtol=rtol,
                    atol=rtol, t_eval=t_eval, max_step=2e-3)
    s_sim = out.y[:ns].T
    s_sol = CubicHermiteSpline(n.time, n.s, n.sd, axis=0)(out.t)
    angle_err = float(np.rad2deg(np.abs(s_sim[:, 2:] - s_sol[:, 2:]).max()))
    return {"time": out.t, "s": s_sim, "max_angle_error_deg": angle_err,
            "max_position_error_m": float(np.abs(s_sim[:, :2] - s_sol[:, :2]).max())}


#: How long the ABA simulation of :func:`consistency` runs from the first node, s.
ABA_SECONDS = 0.2
#: The largest angle deviation, over :data:`ABA_SECONDS`, of a solution :func:`consistency` calls
#: dynamically consistent, deg (the default meshes stay under it: about 0.6-0.9 deg predictive for
#: the reference male, 0.8 tracking; 40 nodes alone leave the tracking gait by 16 deg).
ABA_TOLERANCE_DEG = 1.0
#: The largest RNEA residual (joint torques, N m; root force, N, and moment, N m) at the nodes of a
#: solution :func:`consistency` calls consistent: IPOPT's constraint tolerance leaves 1e-13 to 1e-8.
RNEA_TOLERANCE = 1e-6


def consistency(sol: WalkingSolution) -> dict:
    """Both checks of a solution, as ``gaitdyn simulate`` reports them and writes them to ``summary.json``.

    Returns
    -------
    dict
        ``rnea_torque_max_abs_Nm`` and ``rnea_root_max_abs`` (:func:`rnea_check`: the solution's
        equations at its nodes), ``aba_seconds``, ``aba_max_angle_error_deg`` and
        ``aba_max_position_error_m`` (:func:`forward_simulation`: whether its torques, applied to
        Pinocchio's model between the nodes, reproduce its motion), and ``consistent``: whether
        RNEA stays within :data:`RNEA_TOLERANCE` and the angles within :data:`ABA_TOLERANCE_DEG`.

    Examples
    --------
    >>> check = consistency(solution)  # doctest: +SKIP
    >>> check["aba_max_angle_error_deg"] < ABA_TOLERANCE_DEG  # doctest: +SKIP
    True
    """
    rnea = rnea_check(sol)
    sim = forward_simulation(sol, ABA_SECONDS)
    consistent = max(rnea.values()) <= RNEA_TOLERANCE and sim["max_angle_error_deg"] <= ABA_TOLERANCE_DEG
    return {"rnea_torque_max_abs_Nm": rnea["tau_max_abs_Nm"], "rnea_root_max_abs": rnea["root_max_abs"],
            "aba_seconds": ABA_SECONDS, "aba_max_angle_error_deg": sim["max_angle_error_deg"],
            "aba_max_position_error_m": sim["max_position_error_m"],
            "consistent": bool(consistent)}
