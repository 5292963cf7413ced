r"""Analytic Lagrange dynamics of a :class:`~planner.arm.PlanarArm`, for any number of links,
vectorised over samples.

Derivation. With absolute angles ``phi = S q`` (S lower-triangular ones) the kinetic energy is
``K = 1/2 phidot' D(phi) phidot`` with ``D_jk = W_jk cos(phi_j - phi_k) + delta_jk I_j``
(W is :attr:`PlanarArm.coupling`) and the potential is ``V = g sum_k w_k sin(phi_k)``
(w is :attr:`PlanarArm.gravity_weights`). Lagrange's equations in phi give the generalised
force on each absolute angle

    Q = B alpha + I * alpha + A omega^2 + g w * cos(phi),

where ``omega = S qd``, ``alpha = S qdd``, ``B_jk = W_jk cos(phi_j - phi_k)`` and
``A_jk = W_jk sin(phi_j - phi_k)`` (antisymmetric). Joint torques do the same work, so
``tau = S' Q`` (``tau_i = sum_{j >= i} Q_j``) and ``M = S' D S``. This is the paper's eq. 4,
``tau = M qdd + C qd^2 + H [qd_a qd_b]_{a<b} + G``: with ``R = S' A S`` the Christoffel
symbols of the first kind are ``Gamma_iab = R_{i, max(a, b)}``, so ``C = R`` and the column
of H for the pair (a, b) is ``2 R[:, b]``.

The exact partial derivatives follow by differentiating Q:

    dQ/dphi   = diag(-A alpha + B omega^2 - g w * sin(phi)) + A diag(alpha) - B diag(omega^2)
    dQ/domega = 2 A diag(omega)

and ``dtau/dq = S' (dQ/dphi) S``, ``dtau/dqd = S' (dQ/domega) S``, ``dtau/dqdd = M``.

Evaluation. Since W is constant, products with A and B never need the (n, n) matrices: with
``c = cos(phi)``, ``s = sin(phi)``, ``B x = c*W(c*x) + s*W(s*x)`` and
``A x = s*W(c*x) - c*W(s*x)``, one matrix multiply per batch. Torques and vector-Jacobian
products (what an objective's gradient needs) cost O(N n^2) this way; the full derivative
tensors, (N, n, n) each, are built only when asked for.

Shapes: ``q``, ``qd``, ``qdd`` are ``(..., n)`` in [rad], [rad/s], [rad/s^2]; torques are
[N m], energies [J]. Every result keeps the inputs' leading shape.
"""

from __future__ import annotations

from functools import cached_property, lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .arm import PlanarArm
from .kinematics import com_positions, joint_array, lower_ones

__all__ = [
    "DynamicsDerivatives",
    "DynamicsEvaluation",
    "christoffel",
    "coriolis_centrifugal",
    "gravity_torque",
    "inverse_dynamics",
    "inverse_dynamics_derivatives",
    "kinetic_energy",
    "mass_matrix",
    "potential_energy",
    "velocity_pairs",
]

Array = NDArray[np.float64]


class DynamicsDerivatives(NamedTuple):
    """Torques and their exact partial derivatives at a batch of states.

    Attributes:
        tau: (..., n) joint torques [N m].
        dtau_dq: (..., n, n) ``d tau_i / d q_a`` [N m/rad].
        dtau_dqd: (..., n, n) ``d tau_i / d qd_a`` [N m s/rad].
        mass: (..., n, n) the mass matrix M = ``d tau / d qdd`` [kg m^2].
    """

    tau: Array
    dtau_dq: Array
    dtau_dqd: Array
    mass: Array


def _congruence(X: Array) -> Array:
    """``S' X S`` over the last two axes, as one 2-D matrix multiply over all samples (a
    stacked ``S' @ X @ S`` would loop over the small matrices in Python-sized steps): up to
    n = 16 with ``kron(S, S)`` on the flattened matrices (row-major
    ``vec(S' X S) = vec(X) (S (x) S)``), beyond that in two passes of ``@ S``."""
    n = X.shape[-1]
    S = lower_ones(n)
    if n <= 16:
        return (np.ascontiguousarray(X).reshape(-1, n * n) @ _kron_lower(n)).reshape(X.shape)
    Y = (np.ascontiguousarray(X).reshape(-1, n) @ S).reshape(X.shape)
    Yt = np.ascontiguousarray(Y.swapaxes(-1, -2))
    return (Yt.reshape(-1, n) @ S).reshape(X.shape).swapaxes(-1, -2)


@lru_cache(maxsize=16)
def _kron_lower(n: int) -> Array:
    K = np.kron(lower_ones(n), lower_ones(n))
    K.flags.writeable = False
    return K


class DynamicsEvaluation:
    """The dynamics at one batch of states, sharing work between the torque, its
    vector-Jacobian products and its full derivative tensors (computed on first use).

    Args:
        arm: the arm.
        q, qd, qdd: (..., n) joint positions [rad], velocities [rad/s], accelerations
            [rad/s^2], all the same shape.
    """

    def __init__(self, arm: PlanarArm, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> None:
        S = lower_ones(arm.n)
        self.arm = arm
        phi = joint_array(arm, q) @ S.T
        self.omega = joint_array(arm, qd, "qd") @ S.T
        self.alpha = joint_array(arm, qdd, "qdd") @ S.T
        if not phi.shape == self.omega.shape == self.alpha.shape:
            raise ValueError(
                f"q, qd and qdd must have the same shape, got {phi.shape}, "
                f"{self.omega.shape} and {self.alpha.shape}"
            )
        c, s = np.cos(phi), np.sin(phi)
        self.c, self.s = c, s
        w2 = self.omega * self.omega
        self.w2 = w2
        # u1 + i u2 = exp(i phi) (alpha + i omega^2); then B alpha + A omega^2 = c Wu1 + s Wu2
        # and -A alpha + B omega^2 = c Wu2 - s Wu1.
        self.u1 = c * self.alpha - s * w2
        self.u2 = s * self.alpha + c * w2
        W = arm.coupling
        Wu1, Wu2 = self.u1 @ W, self.u2 @ W
        gw = arm.gravity * arm.gravity_weights
        self.Q = c * Wu1 + s * Wu2 + arm.inertias * self.alpha + gw * c
        self._diag = c * Wu2 - s * Wu1 - gw * s  # diagonal of dQ/dphi

    @cached_property
    def tau(self) -> Array:
        """(..., n) joint torques [N m]."""
        return self.Q @ lower_ones(self.arm.n)

    def vjp(self, lam: ArrayLike) -> tuple[Array, Array, Array]:
        """Vector-Jacobian products of the torque: for weights ``lam`` (..., n) [1/(N m)],
        the gradients of ``sum(lam * tau)`` with respect to q, qd and qdd, each (..., n).

        With ``mu = S lam``: ``d/dq = (mu*diag + (mu'A)*alpha - (mu'B)*omega^2) S``,
        ``d/dqd = (2 (mu'A) * omega) S`` and ``d/dqdd = (mu'B + I*mu) S``.
        """
        S = lower_ones(self.arm.n)
        mu = np.asarray(lam, dtype=float) @ S.T
        c, s, W = self.c, self.s, self.arm.coupling
        Wc, Ws = (mu * c) @ W, (mu * s) @ W
        muA = c * Ws - s * Wc
        muB = c * Wc + s * Ws
        g_q = (mu * self._diag + muA * self.alpha - muB * self.w2) @ S
        g_qd = (2.0 * muA * self.omega) @ S
        g_qdd = (muB + self.arm.inertias * mu) @ S
        return g_q, g_qd, g_qdd

    @cached_property
    def derivatives(self) -> DynamicsDerivatives:
        """The full derivative tensors, (..., n, n) each."""
        n = self.arm.n
        c, s, om = self.c, self.s, self.omega
        J, K = _outer_indices(n)
        # Row-major flattened (n, n) matrices, built from contiguous (..., n^2) operands:
        #   dQ/dphi - diag = s (x) u1 - c (x) u2
        #   dQ/domega      = s (x) 2c omega - c (x) 2s omega
        #   D - diag(I)    = s (x) s + c (x) c,        each times W element-wise.
        R1 = np.stack([self.u1, 2.0 * c * om, s])[..., K]
        R2 = np.stack([-self.u2, -2.0 * s * om, c])[..., K]
        X = s[..., J] * R1
        X += c[..., J] * R2
        X *= self.arm.coupling.reshape(-1)
        X[0][..., :: n + 1] += self._diag
        X[2][..., :: n + 1] += self.arm.inertias
        dq, dqd, mass = _congruence(X.reshape(*X.shape[:-1], n, n))
        return DynamicsDerivatives(self.tau, dq, dqd, mass)


@lru_cache(maxsize=64)
def _outer_indices(n: int) -> tuple[Array, Array]:
    """Row and column index of each entry of a row-major flattened (n, n) matrix."""
    J, K = np.repeat(np.arange(n), n), np.tile(np.arange(n), n)
    J.flags.writeable = False
    K.flags.writeable = False
    return J, K


def _pair_matrices(arm: PlanarArm, q: ArrayLike) -> tuple[Array, Array]:
    """(B, A), each (..., n, n): ``W_jk cos(phi_j - phi_k)`` and ``W_jk sin(phi_j - phi_k)``."""
    phi = joint_array(arm, q) @ lower_ones(arm.n).T
    c, s = np.cos(phi), np.sin(phi)
    cj, ck, sj, sk = c[..., :, None], c[..., None, :], s[..., :, None], s[..., None, :]
    return arm.coupling * (cj * ck + sj * sk), arm.coupling * (sj * ck - cj * sk)


def mass_matrix(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., n, n) the joint-space mass matrix M(q) [kg m^2], symmetric positive definite."""
    B, _ = _pair_matrices(arm, q)
    return _congruence(B + np.diag(arm.inertias))


def gravity_torque(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., n) G(q) = dV/dq [N m], the torque that holds the arm still against gravity."""
    S = lower_ones(arm.n)
    return (arm.gravity * arm.gravity_weights * np.cos(joint_array(arm, q) @ S.T)) @ S


def christoffel(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., n, n, n) Christoffel symbols of the first kind,
    ``Gamma_iab = 1/2 (dM_ia/dq_b + dM_ib/dq_a - dM_ab/dq_i)`` [kg m^2/rad], so that the
    velocity torques are ``sum_ab Gamma_iab qd_a qd_b``. Here ``Gamma_iab = R_{i,max(a,b)}``
    with ``R = S' A S`` (module docstring)."""
    R = _congruence(_pair_matrices(arm, q)[1])
    n = arm.n
    idx = np.maximum(np.arange(n)[:, None], np.arange(n)[None, :])
    return R[..., :, idx]


def coriolis_centrifugal(arm: PlanarArm, q: ArrayLike) -> tuple[Array, Array]:
    """The paper's eq.-4 velocity terms.

    Returns:
        C: (..., n, n) centrifugal matrix multiplying ``qd^2`` (element-wise squares).
        H: (..., n, n(n-1)/2) Coriolis matrix multiplying :func:`velocity_pairs`, the
            products ``qd_a qd_b`` for a < b in lexicographic order ((1,2), (1,3), (2,3)
            for n = 3).
    """
    R = _congruence(_pair_matrices(arm, q)[1])
    _, b = np.triu_indices(arm.n, k=1)
    return R, 2.0 * R[..., :, b]


def velocity_pairs(qd: ArrayLike) -> Array:
    """(..., n(n-1)/2) products ``qd_a qd_b`` for a < b, lexicographic (see
    :func:`coriolis_centrifugal`)."""
    v = np.asarray(qd, dtype=float)
    a, b = np.triu_indices(v.shape[-1], k=1)
    return v[..., a] * v[..., b]


def inverse_dynamics(arm: PlanarArm, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
    """(..., n) joint torques tau = M qdd + C qd^2 + H [qd_a qd_b] + G [N m]."""
    return DynamicsEvaluation(arm, q, qd, qdd).tau


def inverse_dynamics_derivatives(
    arm: PlanarArm, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike
) -> DynamicsDerivatives:
    """Torques with their exact derivatives with respect to q and qd, and the mass matrix
    (the derivative with respect to qdd), sharing all intermediate work."""
    return DynamicsEvaluation(arm, q, qd, qdd).derivatives


def kinetic_energy(arm: PlanarArm, q: ArrayLike, qd: ArrayLike) -> Array:
    """(...) kinetic energy ``1/2 qd' M(q) qd`` [J]."""
    B, _ = _pair_matrices(arm, q)
    omega = joint_array(arm, qd, "qd") @ lower_ones(arm.n).T
    return 0.5 * (
        np.einsum("...j,...jk,...k->...", omega, B, omega)
        + np.sum(arm.inertias * omega * omega, axis=-1)
    )


def potential_energy(arm: PlanarArm, q: ArrayLike) -> Array:
    """(...) gravitational potential energy ``g sum_i m_i y_ci`` [J], zero at y = 0."""
    return arm.gravity * np.sum(arm.masses * com_positions(arm, q)[..., 1], axis=-1)
