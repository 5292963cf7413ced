"""Boundary conditions: the start state, rest at the end, the joint or tip goal."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...model.arm import PlanarArm
from ..evaluation import Evaluation
from ..layout import Layout
from .base import Constraint, LinearEquality, RowInfo

__all__ = ["JointState", "TipAngle", "TipPosition"]

Array = NDArray[np.float64]


class JointState(LinearEquality):
    """``q^(order)(t) = value`` for every joint at time ``t`` (0 or T): order 0 fixes the
    angles, 1 the velocities, 2 the accelerations."""

    def __init__(self, name: str, t: float, order: int, value: Array) -> None:
        self.name = name
        self.t = t
        self.order = order
        self.value = np.asarray(value, dtype=float)
        self.unit = ("rad", "rad/s", "rad/s^2")[order]

    def system(self, layout: Layout) -> tuple[Array, Array]:
        row = layout.basis.matrices([self.t])[self.order][0]  # (K,)
        n = layout.n
        A = np.zeros((n, layout.nx))
        for j in range(n):
            A[j, layout.coefficient_index(slice(None), j)] = row
        return A, np.broadcast_to(self.value, (n,)).astype(float)


class TipAngle(LinearEquality):
    """The last link's absolute angle ``q_1 + ... + q_n`` at the end equals ``angle``."""

    name = "goal.angle"
    unit = "rad"

    def __init__(self, angle: float, duration: float) -> None:
        self.angle = float(angle)
        self.duration = duration

    def system(self, layout: Layout) -> tuple[Array, Array]:
        row = layout.basis.matrices([self.duration]).B0[0]
        A = np.zeros((1, layout.nx))
        for j in range(layout.n):
            A[0, layout.coefficient_index(slice(None), j)] = row
        return A, np.array([self.angle])


class TipPosition(Constraint):
    """The tip at ``target`` (2,) [m] at one node (the goal at the end, or a path's start
    when the start configuration is free). Rows: the two coordinates, scaled by the reach."""

    kind = "eq"
    unit = "m"

    def __init__(self, name: str, arm: PlanarArm, target: Array, node: int) -> None:
        self.name = name
        self.target = np.asarray(target, dtype=float)
        self.node = node
        self.scale = arm.reach

    @property
    def rows(self) -> RowInfo:
        return RowInfo(np.full(2, self.node), np.full(2, -1), np.full(2, self.scale))

    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        m = self.node
        tip, J = point.tip_at(m)
        return (tip - self.target) / self.scale, J @ self._maps.dq_dz[m] / self.scale

    def violation(self, values, times):  # type: ignore[override]
        # Report the distance to the target, not a single coordinate.
        v = super().violation(values, times)
        dist = float(np.hypot(*values)) * self.scale
        return type(v)(v.name, dist, v.unit, v.time, None, float(np.hypot(*values)))
