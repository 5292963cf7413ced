"""Path-following constraints: the tip within a tolerance of the path at every node, and
stepping forward along the path between consecutive nodes.

With ``f_m`` the point of the path nearest to ``tip_m`` (arc length ``s_m``):

* deviation: ``(tol^2 - |tip_m - f_m|^2) / tol^2 >= 0``. By the envelope theorem the
  gradient of the squared distance is ``2 (tip_m - f_m)`` wherever the nearest point is
  unique, corners and ends included;
* heading: ``(tip_{m+1} - tip_m) . gamma'(s_m) / h >= 0`` with h = L / (M - 1), so the tip
  never moves backwards along the local tangent. On curved pieces the tangent turns with
  ``s_m``, which follows ``tip_m`` by ``d s / d p`` (:meth:`Path.nearest`).

The ends are separate equality blocks (:class:`~planner.constraints.boundary.TipPosition`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...world.paths import TipPath
from ..evaluation import Evaluation
from .base import Constraint, RowInfo, Violation

__all__ = ["PathDeviation", "PathHeading", "disc_rows"]

Array = NDArray[np.float64]


def disc_rows(point: Evaluation, foot: Array, tol: float, dq_dz: Array) -> tuple[Array, Array]:
    """Rows ``1 - |tip_m - foot_m|^2 / tol^2 >= 0`` (M,) keeping each node's tip within
    ``tol`` [m] of its foot (M, 2) [m], and their Jacobian (M, nz) through ``dq_dz``
    (M, n, nz); the foot's own motion drops out (the envelope theorem, where the foot is
    the nearest point of a set to the tip)."""
    e = point.tip - foot  # (M, 2)
    t2 = tol**2
    values = 1.0 - np.sum(e * e, axis=1) / t2
    eJ = np.einsum("mc,mcn->mn", e, point.tip_jac)
    jac = np.einsum("mn,mnz->mz", eJ, dq_dz)
    return values, (-2.0 / t2) * jac


class PathDeviation(Constraint):
    name = "path.deviation"
    kind = "ineq"
    unit = "m"

    def __init__(self, path: TipPath, tolerance: float, M: int) -> None:
        self.path = path
        self.tol = float(tolerance)
        self.M = M

    @property
    def rows(self) -> RowInfo:
        M = self.M
        return RowInfo(np.arange(M), np.full(M, -1), np.full(M, self.tol))

    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        _, foot, _ = point.path_nearest(self.path)
        return disc_rows(point, foot, self.tol, self._maps.dq_dz)

    def violation(self, values: Array, times: Array) -> Violation:
        # Report the tip's distance beyond the tolerance [m], not the scaled square.
        dist = self.tol * np.sqrt(np.maximum(1.0 - values, 0.0))
        excess = np.where(np.isnan(values), np.inf, np.maximum(dist - self.tol, 0.0))
        r = int(np.argmax(excess))
        return Violation(
            self.name,
            float(excess[r]),
            self.unit,
            float(times[r]),
            None,
            float(excess[r] / self.tol),
        )


class PathHeading(Constraint):
    name = "path.heading"
    kind = "ineq"
    unit = "m"

    def __init__(self, path: TipPath, M: int) -> None:
        self.path = path
        self.M = M
        self.h = path.length / (M - 1)

    @property
    def rows(self) -> RowInfo:
        M = self.M
        return RowInfo(np.arange(1, M), np.full(M - 1, -1), np.full(M - 1, self.h))

    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        dq_dz = self._maps.dq_dz
        sigma, _, ds_dp = point.path_nearest(self.path)
        s0, g0 = sigma[:-1], ds_dp[:-1]
        tan = self.path.tangent(s0)  # (M-1, 2)
        step = point.tip[1:] - point.tip[:-1]
        values = np.sum(step * tan, axis=1) / self.h
        J0, J1 = point.tip_jac[:-1], point.tip_jac[1:]
        # d(step . t) = t . (J1 dq1 - J0 dq0) + (step . gamma''(s0)) (ds/dp)' J0 dq0
        bend = np.sum(step * self.path.curvature(s0), axis=1)[:, None] * g0
        w0 = np.einsum("mc,mcn->mn", bend - tan, J0)
        w1 = np.einsum("mc,mcn->mn", tan, J1)
        jac = np.einsum("mn,mnz->mz", w1, dq_dz[1:]) + np.einsum("mn,mnz->mz", w0, dq_dz[:-1])
        return values, jac / self.h
