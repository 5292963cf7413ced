"""Polygon obstacles in the arm's plane: validation, convex pieces, clearance of the links and
of the hulls they sweep, and the exact collision test (the certified check between samples
built on these is :mod:`.certify`).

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

from ..errors import ScenarioError
from ..model.arm import PlanarArm
from ..model.kinematics import joint_positions
from ..ranges import LIMITS, check_range
from .geometry import (
    ConvexPieces,
    convex_decomposition,
    nearest_piece,
    segment_distance,
    segments_intersect_polygon,
)
from .geometry.polygon import signed_area2
from .hull import hull_edges, in_hull

__all__ = [
    "CLEARANCE_BUFFER",
    "Contact",
    "Obstacle",
    "ObstacleSet",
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
    most = LIMITS["obstacles.vertices"].high
    if len(v) > most:
        raise ScenarioError(
            f"{key}.vertices must have at most {most:g} points, got {len(v)} (simplify the outline)"
        )
    if not np.all(np.isfinite(v)):
        i = int(np.argmax(~np.all(np.isfinite(v), axis=1)))
        raise ScenarioError(f"{key}.vertices[{i}] must be finite, got {v[i].tolist()}")
    for i, p in enumerate(v):
        for c in range(2):
            check_range("obstacles.vertices[]", p[c], ScenarioError, f"{key}.vertices[{i}]")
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
    if signed_area2(v) < 0:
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
    """A link overlapping an obstacle at one time: its clearance below zero for the planner,
    or a contact MuJoCo's collision detection reports (validation)."""

    time: float
    link: int  # 0-based
    obstacle: int
    depth: float  # [m], > 0

    def describe(self, obstacles: Sequence[Obstacle]) -> str:
        return (
            f"link {self.link + 1} in {obstacles[self.obstacle].name} by "
            f"{self.depth:.3g} m at t = {self.time:.4g} s"
        )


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
        inside = in_hull(corners, verts)  # (I, n)
        return np.where(inside, -np.inf, c)
