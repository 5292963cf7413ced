r"""The Hessian of the NLP's Lagrangian in z, for second-order solvers.

    L(z) = sigma J(z) / objective_scale + lam_eq . c(z) + lam_in . g(z)

(the weighted sum of Hessians, whatever the multipliers' signs). The maps from z to the
motion are affine, so every Hessian is a sum over nodes of joint-space Hessians pulled back
through ``G_m = d(q, qd, qdd)_m / dz``.

Objective: its Gauss-Newton model (``objective="gauss-newton"``,
:meth:`TrajectoryProblem.gauss_newton`, positive semi-definite), or its exact Hessian
(``"exact"``; power, torque and energy objectives): with X the joint power (or torque) and
``J = sum w phi(X)``, ``d2J = sum w phi''(X) dX dX' + sum w phi'(X) d2X``, the second sum
through :func:`~planner.model.dynamics_hessian.weighted_torque_hessian`.

Constraints, exact for:

* tip rows (:class:`TipPosition`): ``W . d2tip`` with ``d2 tip / dq_a dq_b =
  -(tip - p_max(a,b))``, p_i the position of joint i;
* the corridor (:class:`PathDeviation`): ``1 - |e|^2 / tol^2`` with ``d2 |e|^2 / dp2 =
  2 (I - d foot / dp)``: ``I - t t'`` on a segment, ``n n' + (1 - R / rho) t t'`` on an arc,
  ``I`` where the nearest point is a corner or an end;
* forward steps (:class:`PathHeading`): ``u . T(s(p0)) / h`` with u = p1 - p0; with K the
  curvature vector, K' its arc-length derivative and s(p) the nearest arc length,
  ``d2/dp0 dp0 = -K ds' - ds K' + (u . K') ds ds' + (u . K) d2s`` and ``d2/dp1 dp0 = K ds'``
  (zero on straight segments);
* a polyline's segment-assigned corridor (:class:`SegmentCorridor`): ``1 - |e|^2 / tol^2``
  with e = tip - f, f the nearest point of the node's own segment: ``d2 |e|^2 / dp2 =
  2 (I - t t')`` where f is inside the segment, ``2 I`` where it is clipped to an end and at
  a corner node (f the corner itself);
* a polyline's forward steps (:class:`SegmentHeading`): ``(tip_{m+1} - tip_m) . t_m / h``
  with the segment's tangent fixed, linear in the tips: only the tips' own curvature;
* torque limits (:class:`TorqueBounds`): rows affine in tau, so ``-sum w sgn / scale d2tau``.

These are :data:`COVERED`. Linear blocks have none. The one nonlinear block left out
(:data:`APPROXIMATE`) is obstacle clearance (:class:`Clearance`): each row is a minimum over
six hull segments and many obstacle pieces of a signed segment distance whose formula
changes with the case (end point to end point, end point to edge, crossing, inside), so its
second derivatives would need each case's curvature chained through two nodes' joint
positions. A solver given this Hessian sees the clearance rows linearised.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ..model.dynamics_hessian import weighted_torque_hessian
from ..model.kinematics import joint_positions
from ..world.paths import ArcPath, PolylinePath, TipPath
from .constraints.boundary import TipPosition
from .constraints.clearance import Clearance
from .constraints.corridor import SegmentCorridor, SegmentHeading
from .constraints.limits import TorqueBounds
from .constraints.path import PathDeviation, PathHeading
from .evaluation import Evaluation
from .objectives import EnergyObjective, PowerObjective, TorqueObjective
from .problem import TrajectoryProblem

__all__ = ["APPROXIMATE", "COVERED", "LagrangianHessian", "lagrangian_hessian", "tip_hessian"]

Array = NDArray[np.float64]

#: Nonlinear constraint blocks whose curvature the Hessian holds exactly.
COVERED: tuple[type, ...] = (
    TipPosition,
    PathDeviation,
    PathHeading,
    SegmentCorridor,
    SegmentHeading,
    TorqueBounds,
)
#: Nonlinear blocks left out of the Hessian (a solver sees them linearised).
APPROXIMATE: tuple[type, ...] = (Clearance,)

#: (z, sigma, lam_eq, lam_in) -> (nz, nz).
LagrangianHessian = Callable[[Array, float, Array, Array], Array]


def lagrangian_hessian(
    problem: TrajectoryProblem,
    objective: Literal["gauss-newton", "exact"] = "gauss-newton",
) -> LagrangianHessian:
    """The Hessian of ``problem``'s Lagrangian (module docstring) in its current variables.

    The multipliers follow the problem's row order: per kind, the nonlinear blocks first,
    then the linear ones (which add nothing)."""
    if objective not in ("gauss-newton", "exact"):
        raise ValueError(f"objective must be 'gauss-newton' or 'exact', got {objective!r}")
    blocks: dict[str, list[tuple[object, int, int]]] = {"eq": [], "ineq": []}
    for kind, out in blocks.items():
        k = 0
        for c in problem.constraints:
            if c.kind == kind and not c.linear:
                r = len(c.rows.node)
                out.append((c, k, k + r))
                k += r

    def hessian(z: Array, sigma: float, lam_eq: Array, lam_in: Array) -> Array:
        ev = problem.evaluate(z)
        M, n = ev.q.shape
        node = np.zeros((M, 3, n, 3, n))  # joint-space Hessian at each node
        lam_tau = np.zeros((M, n))  # weights of d2 tau
        H = np.zeros((problem.nz, problem.nz))
        if sigma:
            s = sigma / problem.objective_scale
            if objective == "exact":
                _objective(problem, ev, s, lam_tau, H)
            else:
                H += s * problem.gauss_newton(ev)
        for lam, kind in ((lam_eq, "eq"), (lam_in, "ineq")):
            for c, a, b in blocks[kind]:
                w = np.asarray(lam[a:b], dtype=float)
                if np.any(w):
                    _constraint(c, ev, w, node, lam_tau, H)
        if np.any(lam_tau):
            T = weighted_torque_hessian(ev.dyn, lam_tau)
            for (i, j), X in (((0, 0), T.qq), ((0, 1), T.q_qd), ((0, 2), T.q_qdd)):
                node[:, i, :, j, :] += X
                if i != j:
                    node[:, j, :, i, :] += np.swapaxes(X, -1, -2)
            node[:, 1, :, 1, :] += T.qd_qd
        G = np.ascontiguousarray(np.moveaxis(ev.maps.jacobian, 0, 1)).reshape(M, 3 * n, -1)
        Y = node.reshape(M, 3 * n, 3 * n) @ G
        H += G.reshape(-1, problem.nz).T @ Y.reshape(-1, problem.nz)
        return 0.5 * (H + H.T)

    return hessian


def _objective(
    problem: TrajectoryProblem, ev: Evaluation, s: float, lam_tau: Array, H: Array
) -> None:
    """Adds ``s`` times the exact Hessian of the unscaled objective: its first-order part
    to H, the torque Hessian's weights to ``lam_tau``."""
    cost, w = problem.cost, problem.weights[:, None]
    tau, qd = ev.dyn.tau, ev.qd
    dtau = ev.dtau_dz
    nz = problem.nz
    if isinstance(cost, TorqueObjective):
        d1, d2, dX = 2.0 * w * tau, np.broadcast_to(2.0 * w, tau.shape), dtau
    elif isinstance(cost, PowerObjective | EnergyObjective):
        P = qd * tau
        if isinstance(cost, PowerObjective):
            d1, d2 = 2.0 * w * P, np.broadcast_to(2.0 * w, P.shape)
        else:
            e2 = cost.smoothing**2
            root = np.sqrt(P * P + e2)
            d1, d2 = w * P / root, w * e2 / root**3
        dqd = ev.maps.dqd_dz
        dX = tau[..., None] * dqd + qd[..., None] * dtau
        # d2 P_i = qd_i d2 tau_i + dqd_i dtau_i' + dtau_i dqd_i'
        X = (s * d1)[..., None] * dqd
        C = X.reshape(-1, nz).T @ dtau.reshape(-1, nz)
        H += C + C.T
        d1 = d1 * qd
    else:
        raise TypeError(f"no exact Hessian for the objective {cost.name!r}")
    R = (np.sqrt(d2)[..., None] * dX).reshape(-1, nz)
    H += s * (R.T @ R)
    lam_tau += s * d1


def tip_hessian(P: Array, W: Array) -> Array:
    """(M, n, n) the Hessian in q of ``W_m . tip(q_m)``, from the joint positions ``P``
    (M, n + 1, 2) [m] (the tip last) and weights ``W`` (M, 2)."""
    n = P.shape[1] - 1
    S = -np.einsum("mc,mic->mi", W, P[:, -1:, :] - P[:, :-1, :])
    idx = np.maximum(np.arange(n)[:, None], np.arange(n)[None, :])
    return S[:, idx]


def _constraint(c: object, ev: Evaluation, w: Array, node: Array, lam_tau: Array, H: Array) -> None:
    if isinstance(c, TipPosition):
        W = np.zeros((len(ev.q), 2))
        W[c.node] = w / c.scale
        node[:, 0, :, 0, :] += tip_hessian(_joints(ev), W)
    elif isinstance(c, PathDeviation):
        _deviation(c, ev, w, node)
    elif isinstance(c, PathHeading):
        _heading(c, ev, w, node, H)
    elif isinstance(c, SegmentCorridor):
        _segment_corridor(c, ev, w, node)
    elif isinstance(c, SegmentHeading):
        # rows (tip_{m+1} - tip_m) . t_m / h, linear in the tips
        W = np.zeros((len(ev.q), 2))
        wt = (w / c.h)[:, None] * c.tangent
        W[1:] += wt
        W[:-1] -= wt
        node[:, 0, :, 0, :] += tip_hessian(_joints(ev), W)
    elif isinstance(c, TorqueBounds):
        # rows sgn (bound - tau[m, j]) / scale
        np.add.at(lam_tau, (c._node, c._joint), -w * c._sign / c._scale)


def _joints(ev: Evaluation) -> Array:
    if "_joints" not in ev.results:
        ev.results["_joints"] = joint_positions(ev.arm, ev.q)
    return ev.results["_joints"]


def _deviation(c: PathDeviation, ev: Evaluation, w: Array, node: Array) -> None:
    sigma, foot, ds_dp = ev.path_nearest(c.path)
    e = ev.tip - foot
    k = -2.0 * w / c.tol**2  # rows 1 - |e|^2 / tol^2; d2|e|^2 = 2 Hp
    Hp = _foot_complement(c.path, ev.tip, sigma, ds_dp)
    J = ev.tip_jac
    node[:, 0, :, 0, :] += k[:, None, None] * np.einsum("mcn,mcd,mdk->mnk", J, Hp, J)
    node[:, 0, :, 0, :] += tip_hessian(_joints(ev), k[:, None] * e)


def _segment_corridor(c: SegmentCorridor, ev: Evaluation, w: Array, node: Array) -> None:
    e = ev.tip - c.feet(ev.tip)
    k = -2.0 * w / c.tol**2  # rows 1 - |e|^2 / tol^2; d2|e|^2 = 2 Hp
    d = c.b - c.a
    dd = np.sum(d * d, axis=1)
    u = np.sum((ev.tip - c.a) * d, axis=1) / np.where(dd > 0, dd, 1.0)
    # I - d foot / d tip: I - t t' where the foot is inside the segment, I at its ends and
    # at a corner node (whose segment is the corner point).
    inside = (dd > 0) & (u > 0.0) & (u < 1.0)
    t = d / np.sqrt(np.where(dd > 0, dd, 1.0))[:, None]
    Hp = np.eye(2) - np.where(inside[:, None, None], np.einsum("mc,md->mcd", t, t), 0.0)
    J = ev.tip_jac
    node[:, 0, :, 0, :] += k[:, None, None] * np.einsum("mcn,mcd,mdk->mnk", J, Hp, J)
    node[:, 0, :, 0, :] += tip_hessian(_joints(ev), k[:, None] * e)


def _foot_complement(path: TipPath, tip: Array, sigma: Array, ds_dp: Array) -> Array:
    """(M, 2, 2) ``I - d foot / d tip``."""
    M = len(tip)
    eye = np.broadcast_to(np.eye(2), (M, 2, 2))
    inside = np.any(ds_dp != 0, axis=1)[:, None, None]
    if isinstance(path, ArcPath):
        r = tip - path.center
        rho = np.linalg.norm(r, axis=1)
        nrm = r / np.where(rho > 0, rho, 1.0)[:, None]
        tng = np.stack([-nrm[:, 1], nrm[:, 0]], axis=1)
        ratio = path.radius / np.where(rho > 0, rho, 1.0)
        Hp = np.einsum("mc,md->mcd", nrm, nrm) + (1 - ratio)[:, None, None] * np.einsum(
            "mc,md->mcd", tng, tng
        )
        return np.where(inside, Hp, eye)
    if isinstance(path, PolylinePath):
        t = path.tangent(sigma)
        return np.where(inside, eye - np.einsum("mc,md->mcd", t, t), eye)
    raise TypeError(f"no curvature for paths of type {type(path).__name__}")


def _heading(c: PathHeading, ev: Evaluation, w: Array, node: Array, H: Array) -> None:
    path = c.path
    sigma, _, ds_dp = ev.path_nearest(path)
    s0, g0 = sigma[:-1], ds_dp[:-1]
    wh = w / c.h
    T = path.tangent(s0)
    K = path.curvature(s0)
    u = ev.tip[1:] - ev.tip[:-1]
    uK = np.sum(u * K, axis=1)
    W = np.zeros((len(ev.q), 2))
    W[1:] += wh[:, None] * T
    W[:-1] += wh[:, None] * (uK[:, None] * g0 - T)
    node[:, 0, :, 0, :] += tip_hessian(_joints(ev), W)
    if isinstance(path, PolylinePath):
        return  # K = 0 on every segment
    if not isinstance(path, ArcPath):
        raise TypeError(f"no curvature for paths of type {type(path).__name__}")
    # d K / d s and d2 s / dp2 on the arc (zero where the nearest point is an end).
    r = ev.tip[:-1] - path.center
    rho2 = np.sum(r * r, axis=1)
    on = np.any(g0 != 0, axis=1)
    sgn = path._sign
    dK = -T / path.radius**2  # d/ds of K = -(cos a, sin a) / R, a = a0 + sgn s / R
    nrm_t = np.stack([-r[:, 1], r[:, 0]], axis=1)  # rho t
    d2s = (
        -sgn
        * path.radius
        * (np.einsum("mc,md->mcd", r, nrm_t) + np.einsum("mc,md->mcd", nrm_t, r))
        / np.where(rho2 > 0, rho2 * rho2, 1.0)[:, None, None]
    )
    d2s = np.where(on[:, None, None], d2s, 0.0)
    uK1 = np.sum(u * dK, axis=1)
    KG = np.einsum("mc,md->mcd", K, g0)
    H00 = -KG - np.swapaxes(KG, 1, 2) + uK1[:, None, None] * np.einsum("mc,md->mcd", g0, g0)
    H00 += uK[:, None, None] * d2s
    A = np.einsum("mcn,mnz->mcz", ev.tip_jac, ev.maps.dq_dz)  # (M, 2, nz) d tip / dz
    A0, A1 = A[:-1], A[1:]
    X00 = np.einsum("m,mcz,mcd,mdy->zy", wh, A0, H00, A0, optimize=True)
    X10 = np.einsum("m,mcz,mcd,mdy->zy", wh, A1, KG, A0, optimize=True)
    H += X00 + X10 + X10.T
