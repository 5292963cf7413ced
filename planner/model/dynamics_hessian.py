r"""Second derivatives of weighted joint torques, in closed form.

For weights ``lam`` (..., n) the scalar ``f = lam . tau(q, qd, qdd)`` has, with
``mu = S lam`` and the absolute-angle form of :mod:`.dynamics`
(``tau = S' Q``, ``Q = B alpha + I alpha + A omega^2 + g w cos(phi)``),

    f = sum_jk mu_j W_jk (cos(phi_j - phi_k) alpha_k + sin(phi_j - phi_k) omega_k^2)
        + sum_j mu_j (I_j alpha_j + g w_j cos(phi_j)).

Each pair term depends on phi only through ``phi_j - phi_k``; with

    P_jk = mu_j W_jk (cos d_jk alpha_k + sin d_jk omega_k^2)
    A_jk = mu_j W_jk sin d_jk,      C_jk = 2 mu_j W_jk cos d_jk omega_k

its second derivatives in (phi, omega, alpha) are

    f_phi,phi     = P + P' - diag(P 1 + P' 1) - diag(g mu w cos(phi))
    f_phi,omega   = C - diag(1' C)
    f_phi,alpha   = diag(1' A) - A
    f_omega,omega = 2 diag(1' A)

and f is linear in alpha (f_alpha,alpha = f_omega,alpha = 0). Since phi = S q (likewise
omega, alpha) every block maps to joint space by the congruence ``S' X S``.

Shapes: ``lam`` (..., n) [1/(N m)] with the leading shape of the evaluation; every block is
(..., n, n), the first index for the first variable named.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .dynamics import DynamicsEvaluation, _congruence
from .kinematics import lower_ones

__all__ = ["TorqueHessian", "weighted_torque_hessian"]

Array = NDArray[np.float64]


class TorqueHessian(NamedTuple):
    """Second derivatives of ``lam . tau`` at each state, (..., n, n) each.

    Attributes:
        qq: d^2 / dq_a dq_b. q_qd: d^2 / dq_a dqd_b. q_qdd: d^2 / dq_a dqdd_b.
        qd_qd: d^2 / dqd_a dqd_b. (The qd-qdd and qdd-qdd blocks are zero.)
    """

    qq: Array
    q_qd: Array
    q_qdd: Array
    qd_qd: Array


def weighted_torque_hessian(dyn: DynamicsEvaluation, lam: ArrayLike) -> TorqueHessian:
    """The Hessian blocks of ``lam . tau`` at the states of ``dyn`` (module docstring)."""
    arm = dyn.arm
    mu = np.asarray(lam, dtype=float) @ lower_ones(arm.n).T
    c, s = dyn.c, dyn.s
    cj, ck, sj, sk = c[..., :, None], c[..., None, :], s[..., :, None], s[..., None, :]
    cos_d = cj * ck + sj * sk  # cos(phi_j - phi_k)
    sin_d = sj * ck - cj * sk  # sin(phi_j - phi_k)
    muW = mu[..., :, None] * arm.coupling
    A = muW * sin_d
    P = muW * cos_d * dyn.alpha[..., None, :] + A * dyn.w2[..., None, :]
    C = 2.0 * muW * cos_d * dyn.omega[..., None, :]
    grav = arm.gravity * arm.gravity_weights * mu * c
    colA = A.sum(axis=-2)
    pp = P + np.swapaxes(P, -1, -2)
    _add_diagonal(pp, -(P.sum(axis=-1) + P.sum(axis=-2) + grav))
    po = C.copy()
    _add_diagonal(po, -C.sum(axis=-2))
    pa = -A
    _add_diagonal(pa, colA)
    oo = np.zeros_like(A)
    _add_diagonal(oo, 2.0 * colA)
    qq, q_qd, q_qdd, qd_qd = _congruence(np.stack([pp, po, pa, oo]))
    return TorqueHessian(qq, q_qd, q_qdd, qd_qd)


def _add_diagonal(X: Array, d: Array) -> None:
    """``X[..., i, i] += d[..., i]`` in place."""
    np.einsum("...ii->...i", X)[...] += d
