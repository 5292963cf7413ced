"""Obstacle clearance, continuous in time: over each interval between consecutive nodes,
the region a link sweeps keeps the margin from every obstacle.

Between nodes m and m + 1 link i moves from segment [a_m, b_m] to [a_m', b_m']; the region it
sweeps is, to second order in the step, the convex hull of those four points (exactly, for a
translation or a rotation about an end). Apart from an obstacle, the hull's distance is the
least distance of the six segments joining the four points (its boundary is among them), so
one row per (interval, link) reads

    (min over the 6 segments and the convex pieces of sd - r - margin - buffer) / s,

with s = reach / 10, buffer = 1e-6 reach (:data:`planner.obstacles.CLEARANCE_BUFFER`)
and sd the signed segment distance of :mod:`planner.geometry.distance`. The segments at the
two nodes are among the six, so this also holds the links clear at every node. The row count
is (M - 1) n whatever the number of obstacles; the minimum is piecewise smooth, and its
Jacobian (the nearest pair's gradient, chained through the joint-position Jacobians at both
nodes) is exact wherever the nearest pair is unique. Pieces beyond an influence distance of
a tenth of the reach are not evaluated (the row reads min(distance, cutoff), continuous
and constant out there), so the cost grows with the obstacles near the arm, not with all.
What the hull misses (the bulge of a rotating link beyond the chord, of order
R dtheta^2 / 8) is caught by the certified check between samples
(:meth:`planner.obstacles.ObstacleSet.sweep`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...model.arm import PlanarArm
from ...model.kinematics import joint_positions, point_jacobians
from ...world.geometry import nearest_piece, segment_distance_gradient
from ...world.hull import HULL_PAIRS, hull_edges
from ...world.obstacles import CLEARANCE_BUFFER, ObstacleSet
from ..evaluation import Evaluation
from .base import Constraint, RowInfo

__all__ = ["INFLUENCE", "Clearance"]

#: Pieces farther than this fraction of the reach from a link's swept hull are not evaluated
#: (a step moves a link by much less; the dense re-check certifies the motion anyway).
INFLUENCE = 0.1

Array = NDArray[np.float64]


class Clearance(Constraint):
    name = "clearance"
    kind = "ineq"
    unit = "m"
    per = "link"

    def __init__(self, arm: PlanarArm, obstacles: ObstacleSet, margin: float, M: int) -> None:
        self.arm = arm
        self.obstacles = obstacles
        self.required = arm.link_radius + margin + CLEARANCE_BUFFER * arm.reach
        self.scale = 0.1 * arm.reach
        # Influence distance: pieces farther than this from a link's swept hull cannot make
        # its row active; the row reads min(distance, cutoff), continuous, constant beyond.
        self.cutoff = self.required + INFLUENCE * arm.reach
        self.M = M

    @property
    def rows(self) -> RowInfo:
        M, n = self.M, self.arm.n
        return RowInfo(
            np.repeat(np.arange(M - 1), n),
            np.tile(np.arange(n), M - 1),
            np.full((M - 1) * n, self.scale),
        )

    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        arm, n = self.arm, self.arm.n
        q = point.q
        M = len(q)
        P = joint_positions(arm, q)  # (M, n + 1, 2)
        _, a6, b6 = hull_edges(P[:-1], P[1:])  # (6 (M - 1) n, 2) each
        pieces = self.obstacles.pieces
        dist, piece = nearest_piece(a6, b6, pieces, self.cutoff)
        dist, piece = dist.reshape(M - 1, n, 6), piece.reshape(M - 1, n, 6)
        pair = np.argmin(dist, axis=2)  # the nearest of each row's six segments
        rows = (M - 1) * n
        flat = np.arange(rows) * 6 + pair.reshape(-1)
        best = piece.reshape(-1)[flat]
        near = best >= 0  # rows beyond the influence distance have a constant value
        value = np.full(rows, self.cutoff)
        ga = np.zeros((rows, 2))
        gb = np.zeros((rows, 2))
        if near.any():
            sd = segment_distance_gradient(a6[flat[near]], b6[flat[near]], pieces, best[near])
            value[near], ga[near], gb[near] = sd.value, sd.grad_a, sd.grad_b
        ga, gb = ga.reshape(M - 1, n, 2), gb.reshape(M - 1, n, 2)
        # Gradient with respect to each corner: a pair joins two distinct corners, so each
        # row's two end gradients land on different corners.
        g = np.zeros((M - 1, n, 4, 2))
        ia, ib = HULL_PAIRS[pair, 0], HULL_PAIRS[pair, 1]  # (M - 1, n)
        m_idx, l_idx = np.meshgrid(np.arange(M - 1), np.arange(n), indexing="ij")
        g[m_idx, l_idx, ia] = ga
        g[m_idx, l_idx, ib] = gb
        Jp = point_jacobians(arm, q)  # (M, n + 1, 2, n)
        d0 = np.einsum("mic,micj->mij", g[:, :, 0], Jp[:-1, :-1]) + np.einsum(
            "mic,micj->mij", g[:, :, 1], Jp[:-1, 1:]
        )  # wrt q_m
        d1 = np.einsum("mic,micj->mij", g[:, :, 2], Jp[1:, :-1]) + np.einsum(
            "mic,micj->mij", g[:, :, 3], Jp[1:, 1:]
        )  # wrt q_{m+1}
        dq_dz = self._maps.dq_dz
        jac = (d0 @ dq_dz[:-1] + d1 @ dq_dz[1:]).reshape(rows, -1) / self.scale
        return (value - self.required) / self.scale, jac
