"""The NLP's variables and their affine maps to the joint motion at the nodes.

Variables. x holds the basis coefficients C (K, n), row-major. The linear equalities (start
state, rest, joint goal) are eliminated exactly: ``x = x_p + Z z`` with x_p their
minimum-norm solution and Z a basis of their null space, so the solver works on z and those
equalities hold to round-off whatever it does.

Nodes. The objective is integrated over the N samples; constraints hold at every node: the
samples plus any check points added where a denser grid found a violation between samples.

Maps. Joint motion at the nodes is affine in z: ``q = q_offset + dq_dz z`` (and likewise qd,
qdd), with ``dq_dz = (B0 (x) I_n) Z`` computed once per map.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ..motion.basis import TrajectoryBasis

__all__ = ["Layout", "LinearSystem", "VariableMap"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Layout:
    """Where each variable lives in x, and the nodes.

    Attributes:
        basis: the trajectory basis.
        n: joints.
        times: (M,) node times [s], increasing; the samples are among them.
        sample_index: (N,) index of each sample in ``times``.
    """

    basis: TrajectoryBasis
    n: int
    times: Array
    sample_index: NDArray[np.int64]

    @property
    def K(self) -> int:
        """Coefficients per joint."""
        return self.basis.K

    @property
    def M(self) -> int:
        """Nodes."""
        return len(self.times)

    @property
    def nx(self) -> int:
        """Length of x: K n coefficients."""
        return self.K * self.n

    def coefficient_index(self, k: int | slice, j: int) -> NDArray[np.int64]:
        """Indices in x of coefficient(s) k of joint j."""
        return np.arange(self.K)[k] * self.n + j


class LinearSystem(Protocol):
    """Rows ``A x = b`` in the full variable vector x, to be eliminated."""

    def system(self, layout: Layout) -> tuple[Array, Array]:
        """(A (R, nx), b (R,)) in physical units."""
        ...


class VariableMap:
    """The affine maps from z to x and to the motion at the nodes (module docstring).

    Args:
        layout: variables and nodes.
        x_p: (nx,) a particular solution of the eliminated equalities.
        Z: (nx, nz) a basis of their null space: ``x = x_p + Z z``.
        parent: for a rescaled map, the map it came from, with ``z_parent = transform z``.
        transform: (nz, nz) that rescaling.
    """

    def __init__(
        self,
        layout: Layout,
        x_p: Array,
        Z: Array,
        parent: VariableMap | None = None,
        transform: Array | None = None,
    ) -> None:
        self.layout = layout
        self.x_p, self.Z = x_p, Z
        self.parent, self.transform = parent, transform
        self.Z_pinv = np.linalg.pinv(Z) if Z.size else np.zeros((Z.shape[1], Z.shape[0]))
        nz = Z.shape[1]
        self.nz = nz
        K, n, M = layout.K, layout.n, layout.M
        nc = layout.nx
        B = layout.basis.matrices(layout.times)
        Zc = Z[:nc].reshape(K, n * nz)
        Cp = x_p[:nc].reshape(K, n)
        #: (3, M, n, nz) d(q, qd, qdd)/dz at the nodes; (3, M, n) their values at z = 0.
        self.jacobian = np.stack([(Bk @ Zc).reshape(M, n, nz) for Bk in B])
        self.offset = np.stack([Bk @ Cp for Bk in B])
        self.jacobian_flat = self.jacobian.reshape(3 * M * n, nz)

    @classmethod
    def eliminating(
        cls, layout: Layout, equalities: Sequence[LinearSystem]
    ) -> tuple[VariableMap, Array, Array]:
        """The map whose Z is an orthonormal null-space basis of the stacked equalities
        ``A x = b`` and x_p their minimum-norm solution; also returns (A, b)."""
        nx = layout.nx
        if equalities:
            systems = [e.system(layout) for e in equalities]
            A = np.vstack([s[0] for s in systems])
            b = np.concatenate([s[1] for s in systems])
        else:
            A, b = np.zeros((0, nx)), np.zeros(0)
        if len(A):
            U, S, Vt = np.linalg.svd(A)
            rank = int(np.sum(S[0] * 1e-12 < S)) if len(S) else 0
            x_p = Vt[:rank].T @ ((U[:, :rank].T @ b) / S[:rank])
            Z = Vt[rank:].T.copy()
        else:
            x_p, Z = np.zeros(nx), np.eye(nx)
        return cls(layout, x_p, Z), A, b

    def rescaled(self, transform: Array) -> VariableMap:
        """The same map in new variables y with ``z = transform y`` (square, invertible)."""
        return VariableMap(self.layout, self.x_p, self.Z @ transform, self, transform)

    @property
    def dq_dz(self) -> Array:
        """(M, n, nz) [rad per unit z]."""
        return self.jacobian[0]

    @property
    def dqd_dz(self) -> Array:
        return self.jacobian[1]

    @property
    def dqdd_dz(self) -> Array:
        return self.jacobian[2]

    @property
    def q_offset(self) -> Array:
        """(M, n) q at z = 0 [rad]."""
        return self.offset[0]

    @property
    def qd_offset(self) -> Array:
        return self.offset[1]

    @property
    def qdd_offset(self) -> Array:
        return self.offset[2]

    def x(self, z: Array) -> Array:
        return self.x_p + self.Z @ z

    def z_of(self, x: Array) -> Array:
        """The z whose x is nearest to ``x`` (its projection onto the equalities)."""
        return self.Z_pinv @ (np.asarray(x, dtype=float) - self.x_p)
