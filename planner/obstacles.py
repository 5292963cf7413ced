"""Polygon obstacles in the arm's plane: validation, convex pieces, clearance of the links,
the exact collision test, and a certified check between samples.

Links are segments from joint to joint thickened by the arm's ``link_radius``: the clearance
of link i from an obstacle is the signed distance between its segment and the obstacle (the
least over its convex pieces) minus the radius, negative when they overlap.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from .arm import PlanarArm
from .basis import TrajectoryBasis
from .errors import ScenarioError
from .geometry import (
    ConvexPieces,
    convex_decomposition,
    nearest_piece,
    segment_distance,
    segments_intersect_polygon,
)
from .kinematics import joint_positions

__all__ = [
    "CLEARANCE_BUFFER",
    "HULL_PAIRS",
    "Contact",
    "Obstacle",
    "ObstacleSet",
    "SweepCheck",
    "hull_corners",
    "hull_edges",
    "make_obstacle",
    "parse_obstacles",
]

Array = NDArray[np.float64]

#: The planner keeps this fraction of the reach beyond the margin at its constraint nodes,
#: so the motion between nodes can be certified at the margin itself (and MuJoCo, whose
#: distances carry their own round-off, sees no contact where the plan touches).
CLEARANCE_BUFFER = 1e-6


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A simple polygon (V, 2) [m], stored counter-clockwise, and its convex pieces."""

    name: str
    vertices: Array
    pieces: tuple[Array, ...]

    @property
    def convex(self) -> bool:
        return len(self.pieces) == 1

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "vertices": self.vertices.tolist()}


def make_obstacle(vertices: Any, name: str = "", key: str = "obstacle") -> Obstacle:
    """An :class:`Obstacle` from a list of [x, y] vertices, validated: at least 3 finite
    vertices, no repeated consecutive vertex, non-zero area, no self-intersection. Errors
    name ``key`` (e.g. ``obstacles[2]``)."""
    try:
        v = np.array(vertices, dtype=float)
    except (TypeError, ValueError):
        raise ScenarioError(f"{key}.vertices must be a list of [x, y] points") from None
    if v.ndim != 2 or v.shape[1] != 2:
        raise ScenarioError(f"{key}.vertices must be a list of [x, y] points")
    if len(v) < 3:
        raise ScenarioError(f"{key}.vertices must have at least 3 points, got {len(v)}")
    if not np.all(np.isfinite(v)):
        i = int(np.argmax(~np.all(np.isfinite(v), axis=1)))
        raise ScenarioError(f"{key}.vertices[{i}] must be finite, got {v[i].tolist()}")
    if len(v) > 3 and np.array_equal(v[0], v[-1]):
        v = v[:-1]  # a closed ring written out: drop the repeated first point
    same = np.all(v == np.roll(v, -1, axis=0), axis=1)
    if same.any():
        i = int(np.argmax(same))
        raise ScenarioError(f"{key}.vertices[{i}] and [{(i + 1) % len(v)}] are the same point")
    poly = shapely.Polygon(v)
    extent = float(np.ptp(v, axis=0).max())
    if np.linalg.matrix_rank(v - v[0], tol=1e-12 * max(extent, 1e-300)) < 2:
        raise ScenarioError(f"{key} has zero area (its vertices are collinear)")
    if not poly.is_valid:
        reason = shapely.is_valid_reason(poly)
        raise ScenarioError(
            f"{key} is not a simple polygon: {reason}; the boundary must not cross or touch itself"
        )
    area2 = float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    if area2 < 0:
        v = v[::-1].copy()
    v.flags.writeable = False
    pieces = tuple(convex_decomposition(v))
    for p in pieces:
        p.flags.writeable = False
    return Obstacle(name or key, v, pieces)


def parse_obstacles(raw: Any) -> tuple[Obstacle, ...]:
    """Obstacles from the scenario's ``[[obstacles]]`` array of tables."""
    if not isinstance(raw, list):
        raise ScenarioError("obstacles must be an array of tables ([[obstacles]])")
    out = []
    for i, item in enumerate(raw):
        key = f"obstacles[{i}]"
        if not isinstance(item, dict):
            raise ScenarioError(f"{key} must be a table with vertices")
        unknown = sorted(set(item) - {"vertices", "name"})
        if unknown:
            raise ScenarioError(
                f"unknown key '{unknown[0]}' in [{key}]; known keys: vertices, name"
            )
        if "vertices" not in item:
            raise ScenarioError(f"{key}.vertices is required")
        name = item.get("name", "")
        if not isinstance(name, str):
            raise ScenarioError(f"{key}.name must be a string")
        out.append(make_obstacle(item["vertices"], name or key, key))
    return tuple(out)


@dataclass(frozen=True)
class Contact:
    """A link overlapping an obstacle (its clearance below zero) at one time."""

    time: float
    link: int  # 0-based
    obstacle: int
    depth: float  # [m], > 0

    def describe(self, obstacles: Sequence[Obstacle]) -> str:
        return (
            f"link {self.link + 1} in {obstacles[self.obstacle].name} by "
            f"{self.depth:.3g} m at t = {self.time:.4g} s"
        )


@dataclass(frozen=True)
class SweepCheck:
    """The clearance of a whole motion, certified between the evaluated times.

    Attributes:
        minimum: the least clearance [m] of any link from any obstacle over the motion: a
            lower bound between evaluated times from the links' speed bounds, exact at them.
        time, link, obstacle: where the least evaluated clearance is.
        crossings: times [s] at which the exact test finds a link segment meeting an
            obstacle polygon (dense grid and refined points).
        low: times [s] of local minima where the clearance falls below the requirement.
        evaluations: configurations evaluated (dense grid plus bisection).
    """

    minimum: float
    time: float
    link: int
    obstacle: int
    crossings: tuple[float, ...]
    low: tuple[float, ...]
    evaluations: int


class ObstacleSet:
    """The obstacles of a scene, with their convex pieces packed for vectorised work."""

    def __init__(self, obstacles: Sequence[Obstacle]) -> None:
        self.obstacles = tuple(obstacles)

    def __len__(self) -> int:
        return len(self.obstacles)

    @cached_property
    def pieces(self) -> ConvexPieces:
        return ConvexPieces.build([list(o.pieces) for o in self.obstacles])

    def _segments(self, arm: PlanarArm, q: ArrayLike) -> tuple[Array, Array, tuple[int, ...]]:
        P = joint_positions(arm, q)
        lead = P.shape[:-2]
        n = arm.n
        return P[..., :-1, :].reshape(-1, 2), P[..., 1:, :].reshape(-1, 2), (*lead, n)

    def clearance(self, arm: PlanarArm, q: ArrayLike) -> Array:
        """(..., n, O) clearance [m] of each link from each obstacle at configurations q
        (..., n): signed segment distance minus the link radius."""
        a, b, shape = self._segments(arm, q)
        sd = segment_distance(a, b, self.pieces, gradient=False).value  # (S, P)
        count = len(self.obstacles)
        per = np.full((len(a), count), np.inf)
        np.minimum.at(per.T, self.pieces.obstacle, sd.T)
        return per.reshape(*shape, count) - arm.link_radius

    def nearest_clearance(self, arm: PlanarArm, q: ArrayLike, cutoff: float = np.inf) -> Array:
        """(..., n) clearance [m] of each link from the nearest obstacle, capped at
        ``cutoff`` (pieces that cannot come within it are skipped: cheap in clutter)."""
        a, b, shape = self._segments(arm, q)
        d, which = nearest_piece(a, b, self.pieces, cutoff + arm.link_radius)
        # Capped entries read the cutoff exactly (not cutoff + r - r, which rounds below it).
        return np.where(which < 0, cutoff, d - arm.link_radius).reshape(shape)

    def crossings(self, arm: PlanarArm, q: ArrayLike) -> NDArray[np.bool_]:
        """(..., n, O) the exact test: whether each link segment meets each polygon."""
        a, b, shape = self._segments(arm, q)
        hits = np.stack(
            [segments_intersect_polygon(a, b, o.vertices) for o in self.obstacles], axis=-1
        )
        return hits.reshape(*shape, len(self.obstacles))

    def contacts(self, arm: PlanarArm, q: ArrayLike, times: ArrayLike) -> list[Contact]:
        """Every (time, link, obstacle) where the clearance is below zero."""
        c = self.clearance(arm, q)
        t = np.asarray(times, dtype=float)
        idx = np.argwhere(c < 0)
        return [Contact(float(t[i]), int(j), int(k), float(-c[i, j, k])) for i, j, k in idx]

    def hull_clearance(self, arm: PlanarArm, qa: Array, qb: Array, cutoff: float = np.inf) -> Array:
        """(I, n) clearance [m] of the convex hull of each link's positions at qa and qb
        (I, n): the least signed distance of the six segments joining the four corners,
        minus the radius, capped at ``cutoff``; -inf where an obstacle vertex lies inside the
        hull (the six segments would miss an obstacle held wholly inside it)."""
        corners, a6, b6 = hull_edges(joint_positions(arm, qa), joint_positions(arm, qb))
        d, which = nearest_piece(a6, b6, self.pieces, cutoff + arm.link_radius)
        d = np.where(which < 0, cutoff, d - arm.link_radius)
        c = d.reshape(*corners.shape[:2], -1).min(axis=2)
        verts = np.concatenate([o.vertices for o in self.obstacles])  # (V, 2)
        inside = _in_hull(corners, verts)  # (I, n)
        return np.where(inside, -np.inf, c)

    def sweep(
        self,
        arm: PlanarArm,
        basis: TrajectoryBasis,
        coefficients: Array,
        times: Array,
        required: float,
        max_depth: int = 30,
    ) -> SweepCheck:
        """Certify that the clearance stays >= ``required`` [m] over the whole motion.

        Over an interval [t_a, t_b] of length h, each link lies within
        ``dev = h^2 / 8 * Abar`` of the segment interpolated linearly between its two end
        positions, where Abar bounds the acceleration of any point of the link
        (``sum_{k <= i} l_k (|phiddot_k| + phidot_k^2)``, from the B-spline's exact velocity
        and acceleration bounds); and the interpolated segment stays in the convex hull of
        the end positions. So the interval's clearance is at least the hull's clearance
        minus dev. Intervals where that falls short are bisected (dev shrinks fourfold)
        until it does not, a real shortfall is found at an evaluated time, or ``max_depth``
        halvings.
        """
        V = np.abs(basis.velocity_control_points(coefficients)).max(axis=0)  # (n,)
        A = np.abs(basis.acceleration_control_points(coefficients)).max(axis=0)
        phid, phidd = np.cumsum(V), np.cumsum(A)  # bounds on |phidot_k|, |phiddot_k|
        accel = np.cumsum(arm.lengths * (phidd + phid**2))  # (n,) per link
        t = np.asarray(times, dtype=float)
        q, _, _ = basis.evaluate(coefficients, t)
        c = self.clearance(arm, q)  # (N, n, O)
        evaluated_t, evaluated_c = [t], [c]
        crossings = list(t[self.crossings(arm, q).any(axis=(1, 2))])
        ta, tb, qa, qb = t[:-1], t[1:], q[:-1], q[1:]
        ends_ok = c.min(axis=(1, 2)) >= required
        oka, okb = ends_ok[:-1], ends_ok[1:]
        low_bound = np.inf  # least certified bound over intervals whose ends both pass
        for _ in range(max_depth):
            live = oka & okb
            ta, tb, qa, qb = ta[live], tb[live], qa[live], qb[live]
            if not len(ta):
                break
            dev = (tb - ta)[:, None] ** 2 / 8 * accel
            # Hulls farther than this from every obstacle certify whatever their distance.
            cut = required + float(dev.max()) + 0.01 * arm.reach
            bound = self.hull_clearance(arm, qa, qb, cut) - dev
            bad = np.any(bound < required, axis=1)
            if (~bad).any():
                low_bound = min(low_bound, float(bound[~bad].min()))
            if not bad.any():
                break
            ta, tb, qa, qb = ta[bad], tb[bad], qa[bad], qb[bad]
            tm = 0.5 * (ta + tb)
            qm, _, _ = basis.evaluate(coefficients, tm)
            cm = self.clearance(arm, qm)
            evaluated_t.append(tm)
            evaluated_c.append(cm)
            crossings.extend(tm[self.crossings(arm, qm).any(axis=(1, 2))])
            okm = cm.min(axis=(1, 2)) >= required
            yes = np.ones(len(tm), dtype=bool)
            # Left halves [t_a, t_m], then right halves [t_m, t_b].
            ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
            qa, qb = np.concatenate([qa, qm]), np.concatenate([qm, qb])
            oka, okb = np.concatenate([yes, okm]), np.concatenate([okm, yes])
        else:
            live = oka & okb
            if live.any():
                bound = (
                    self.hull_clearance(arm, qa[live], qb[live])
                    - (tb[live] - ta[live])[:, None] ** 2 / 8 * accel
                )
                low_bound = min(low_bound, float(bound.min()))
        all_t = np.concatenate(evaluated_t)
        all_c = np.concatenate(evaluated_c)  # (E, n, O)
        flat = all_c.reshape(len(all_t), -1)
        e = int(np.argmin(flat.min(axis=1)))
        j, k = np.unravel_index(int(np.argmin(flat[e])), all_c.shape[1:])
        minimum = min(low_bound, float(all_c.min()))
        order = np.argsort(all_t)
        per_t = all_c.min(axis=(1, 2))[order]
        ts = all_t[order]
        short = per_t < required
        left = np.r_[np.inf, per_t[:-1]]
        right = np.r_[per_t[1:], np.inf]
        lows = list(ts[short & (per_t <= left) & (per_t <= right)][:12])
        if minimum < required and not lows:
            lows = [float(ts[int(np.argmin(per_t))])]
        return SweepCheck(
            minimum,
            float(all_t[e]),
            int(j),
            int(k),
            tuple(sorted(float(x) for x in crossings)),
            tuple(float(x) for x in lows),
            len(all_t),
        )


#: The six segments between a link's four hull corners (a, b at one time; a', b' at the
#: next), as corner indices 0 = a, 1 = b, 2 = a', 3 = b'.
HULL_PAIRS = np.array([[0, 1], [2, 3], [0, 2], [1, 3], [0, 3], [1, 2]])


def hull_corners(Pa: Array, Pb: Array) -> Array:
    """(I, n, 4, 2) the corners (a, b, a', b') of each link between joint positions Pa and
    Pb (I, n + 1, 2)."""
    return np.stack([Pa[:, :-1], Pa[:, 1:], Pb[:, :-1], Pb[:, 1:]], axis=2)


def hull_edges(Pa: Array, Pb: Array) -> tuple[Array, Array, Array]:
    """Each link's hull between joint positions Pa and Pb (I, n + 1, 2): its corners
    (I, n, 4, 2) and the six segments of :data:`HULL_PAIRS` joining them, as start and end
    points (I * n * 6, 2) each, in (interval, link, pair) order."""
    corners = hull_corners(Pa, Pb)
    ends = corners[:, :, HULL_PAIRS]  # (I, n, 6, 2, 2)
    return corners, ends[..., 0, :].reshape(-1, 2), ends[..., 1, :].reshape(-1, 2)


def _in_hull(corners: Array, points: Array) -> NDArray[np.bool_]:
    """(I, n) whether any of ``points`` (V, 2) lies in the convex hull of the four corners
    (I, n, 4, 2): inside one of the four triangles they form (Caratheodory). Worked in blocks
    of intervals so the temporaries stay small."""
    count, n = corners.shape[:2]
    out = np.zeros((count, n), dtype=bool)
    step = max(1, 2**18 // max(1, n * len(points)))
    for start in range(0, count, step):
        block = corners[start : start + step]
        hit = np.zeros(block.shape[:2], dtype=bool)
        for tri in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
            p0, p1, p2 = (block[:, :, i, None, :] for i in tri)  # (B, n, 1, 2)
            d1, d2 = p1 - p0, p2 - p0
            det = d1[..., 0] * d2[..., 1] - d1[..., 1] * d2[..., 0]
            r = points - p0  # (B, n, V, 2)
            with np.errstate(divide="ignore", invalid="ignore"):
                u = (r[..., 0] * d2[..., 1] - r[..., 1] * d2[..., 0]) / det
                v = (d1[..., 0] * r[..., 1] - d1[..., 1] * r[..., 0]) / det
            hit |= np.any((det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1), axis=2)
        out[start : start + step] = hit
    return out
