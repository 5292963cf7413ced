"""Joint limits at every node: position, velocity, acceleration (linear in the
coefficients) and torque (nonlinear, through the dynamics)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..evaluation import Evaluation
from ..layout import VariableMap
from .base import Constraint, LinearConstraint, RowInfo

__all__ = ["JointBounds", "TorqueBounds"]

Array = NDArray[np.float64]


def _bound_rows(lower: Array | None, upper: Array | None, n: int, M: int):
    """Rows ``upper - x >= 0`` and ``x - lower >= 0`` for every node and each joint with a
    finite bound: (node, joint, sign, bound, scale) arrays, sign +1 for upper bounds."""
    nodes, joints, signs, bounds, scales = [], [], [], [], []
    for j in range(n):
        for sign, b in (
            (1.0, None if upper is None else upper[j]),
            (-1.0, None if lower is None else lower[j]),
        ):
            if b is None or not np.isfinite(b):
                continue
            scale = abs(b) if b != 0 else 1.0
            if lower is not None and upper is not None and np.isfinite(lower[j] + upper[j]):
                scale = max(scale, 0.5 * (upper[j] - lower[j]))
            nodes.append(np.arange(M))
            joints.append(np.full(M, j))
            signs.append(np.full(M, sign))
            bounds.append(np.full(M, b))
            scales.append(np.full(M, scale))
    if not nodes:
        e = np.zeros(0)
        return e.astype(int), e.astype(int), e, e, e
    return (
        np.concatenate(nodes),
        np.concatenate(joints),
        np.concatenate(signs),
        np.concatenate(bounds),
        np.concatenate(scales),
    )


class JointBounds(LinearConstraint):
    """``lower <= q^(order) <= upper`` at every node, for order 0 (q), 1 (qd) or 2 (qdd).

    Velocity, acceleration and torque limits are symmetric (``|x| <= max``); position
    limits may not be."""

    kind = "ineq"

    def __init__(
        self, name: str, order: int, lower: Array | None, upper: Array | None, n: int, M: int
    ) -> None:
        self.name = name
        self.order = order
        self.unit = ("rad", "rad/s", "rad/s^2")[order]
        self._node, self._joint, self._sign, self._bound, self._scale = _bound_rows(
            lower, upper, n, M
        )

    @property
    def rows(self) -> RowInfo:
        return RowInfo(self._node, self._joint, self._scale)

    def affine(self, maps: VariableMap) -> tuple[Array, Array]:
        G = (maps.dq_dz, maps.dqd_dz, maps.dqdd_dz)[self.order]
        p = (maps.q_offset, maps.qd_offset, maps.qdd_offset)[self.order]
        m, j, sgn = self._node, self._joint, self._sign
        # sign * (bound - x) >= 0
        A = -(sgn / self._scale)[:, None] * G[m, j]
        b = sgn * (self._bound - p[m, j]) / self._scale
        return A, b


class TorqueBounds(Constraint):
    """``|tau_j| <= tau_max_j`` at every node (N m), rows scaled by the limit."""

    kind = "ineq"
    unit = "N m"
    name = "limits.tau"

    def __init__(self, tau_max: Array, n: int, M: int) -> None:
        self._node, self._joint, self._sign, self._bound, self._scale = _bound_rows(
            -np.asarray(tau_max), np.asarray(tau_max), n, M
        )

    @property
    def rows(self) -> RowInfo:
        return RowInfo(self._node, self._joint, self._scale)

    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        m, j, sgn = self._node, self._joint, self._sign
        tau = point.dyn.tau[m, j]
        dtau = point.dtau_dz  # (M, n, nz)
        values = sgn * (self._bound - tau) / self._scale
        jac = -(sgn / self._scale)[:, None] * dtau[m, j]
        return values, jac

