"""The corridor of a polyline path with every node assigned to one segment.

A polyline's corridor (the points within ``tol`` of it) is not convex at a corner, and the
distance to the nearest segment switches there, which a solver handles badly. Here each node
belongs to one segment, in order: the tip at a node stays within ``tol`` of *its* segment
(inside that segment's capsule, a convex set), and each corner is passed at a designated
node, whose tip stays within ``tol`` of the corner point itself (inside both neighbouring
capsules). Two consecutive nodes then always share a capsule, so the chord between their
tips lies in the corridor; the motion between them is checked on the dense grid. The tip
steps forward along its segment between consecutive nodes (rows linear in the tips, the
segment's tangent fixed). Which node passes each corner is the formulation's one discrete
choice (:func:`corner_nodes` picks the node nearest a given time).

Rows, with ``f_m`` the point of node m's segment (or corner) nearest its tip:

* corridor: ``1 - |tip_m - f_m|^2 / tol^2 >= 0``, gradient ``-2 (tip_m - f_m) / tol^2``
  (the envelope theorem, wherever the nearest point is unique, ends included);
* heading: ``(tip_{m+1} - tip_m) . t_m / h >= 0`` with ``t_m`` the tangent of the segment
  the pair shares and h = L / (M - 1).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...world.paths import PolylinePath
from ..evaluation import Evaluation
from .base import Constraint, RowInfo, Violation
from .path import PathDeviation, disc_rows

__all__ = [
    "SegmentCorridor",
    "SegmentHeading",
    "corner_nodes",
    "default_corner_times",
    "node_segments",
]

Array = NDArray[np.float64]


def default_corner_times(path: PolylinePath, duration: float) -> Array:
    """(C,) times [s] at which the tip passes the path's C corners, in proportion to the arc
    length before each."""
    seg = np.linalg.norm(np.diff(path.points, axis=0), axis=1)
    return duration * np.cumsum(seg)[:-1] / seg.sum()


def corner_nodes(path: PolylinePath, times: Array, corner_times: Array) -> NDArray[np.int64]:
    """(C,) the node passing each of the path's C corners: the node nearest each time of
    ``corner_times`` [s], strictly increasing and never the first or last node."""
    nodes = np.clip(np.searchsorted(times, corner_times), 1, len(times) - 2)
    for i in range(1, len(nodes)):
        nodes[i] = max(nodes[i], nodes[i - 1] + 1)
    if len(nodes) and nodes[-1] > len(times) - 2:
        raise ValueError("too few nodes for the path's corners")
    return nodes.astype(np.int64)


def node_segments(M: int, corners: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray]:
    """(segment (M,), is_corner (M,)): node m's segment index (a corner node takes the
    segment after it) and whether it passes a corner."""
    seg = np.searchsorted(corners, np.arange(M), side="right").astype(np.int64)
    is_corner = np.zeros(M, dtype=bool)
    is_corner[corners] = True
    return seg, is_corner


class SegmentCorridor(Constraint):
    """The tip within ``tolerance`` [m] of its node's segment (or corner) at every node."""

    name = "path.deviation"
    kind = "ineq"
    unit = "m"

    def __init__(self, path: PolylinePath, tolerance: float, corners: NDArray[np.int64], M: int):
        self.path = path
        self.tol = float(tolerance)
        self.M = M
        self.seg, self.is_corner = node_segments(M, corners)
        pts = path.points
        self.a, self.b = pts[self.seg], pts[self.seg + 1]  # (M, 2) each
        # A corner node's point is the corner itself: the segment (a, a).
        self.b = np.where(self.is_corner[:, None], self.a, self.b)

    @property
    def rows(self) -> RowInfo:
        M = self.M
        return RowInfo(np.arange(M), np.full(M, -1), np.full(M, self.tol))

    def feet(self, tip: Array) -> Array:
        """(M, 2) the point of each node's segment nearest its tip [m]."""
        d = self.b - self.a
        dd = np.sum(d * d, axis=1)
        u = np.sum((tip - self.a) * d, axis=1) / np.where(dd > 0, dd, 1.0)
        return self.a + np.clip(u, 0.0, 1.0)[:, None] * d

    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        return disc_rows(point, self.feet(point.tip), self.tol, self._maps.dq_dz)

    def violation(self, values: Array, times: Array) -> Violation:
        return PathDeviation.violation(self, values, times)  # type: ignore[arg-type]


class SegmentHeading(Constraint):
    """The tip steps forward along the segment a pair of consecutive nodes shares."""

    name = "path.heading"
    kind = "ineq"
    unit = "m"

    def __init__(self, path: PolylinePath, corners: NDArray[np.int64], M: int) -> None:
        self.path = path
        self.M = M
        self.h = path.length / (M - 1)
        seg, _ = node_segments(M, corners)
        # The pair (m, m + 1) shares node m + 1's segment unless m + 1 passes a corner.
        pair = seg[1:].copy()
        pair[np.isin(np.arange(1, M), corners)] -= 1
        d = np.diff(path.points, axis=0)
        self.tangent = (d / np.linalg.norm(d, axis=1)[:, None])[pair]  # (M - 1, 2)

    @property
    def rows(self) -> RowInfo:
        M = self.M
        return RowInfo(np.arange(1, M), np.full(M - 1, -1), np.full(M - 1, self.h))

    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        dq_dz = self._maps.dq_dz
        tan = self.tangent
        step = point.tip[1:] - point.tip[:-1]
        values = np.sum(step * tan, axis=1) / self.h
        w1 = np.einsum("mc,mcn->mn", tan, point.tip_jac[1:])
        w0 = -np.einsum("mc,mcn->mn", tan, point.tip_jac[:-1])
        jac = np.einsum("mn,mnz->mz", w1, dq_dz[1:]) + np.einsum("mn,mnz->mz", w0, dq_dz[:-1])
        return values, jac / self.h
