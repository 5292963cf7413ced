"""Polygons split into convex pieces, held as padded arrays for vectorised distance work.

Decomposition (Hertel-Mehlhorn): a constrained Delaunay triangulation of the polygon
(shapely), then greedily remove each internal diagonal whose two sides merge into a convex
polygon. The result has at most four times the minimum number of convex pieces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray

from .polygon import counter_clockwise, is_convex

__all__ = ["ConvexPieces", "convex_decomposition"]

Array = NDArray[np.float64]


def convex_decomposition(vertices: Array) -> list[Array]:
    """Convex pieces (each (K, 2), counter-clockwise) whose union is the simple polygon
    ``vertices`` (V, 2). A convex polygon is returned whole."""
    v = counter_clockwise(np.asarray(vertices, dtype=float))
    if is_convex(v):
        return [v]
    index = {tuple(p): i for i, p in enumerate(v)}
    pieces: list[list[int]] = []
    for tri in shapely.constrained_delaunay_triangles(shapely.Polygon(v)).geoms:
        ids = [index[tuple(c)] for c in np.asarray(tri.exterior.coords)[:-1]]
        pts = v[ids]
        if counter_clockwise(pts) is not pts:
            ids = ids[::-1]
        pieces.append(ids)
    merged = True
    while merged:
        merged = False
        for i in range(len(pieces)):
            for j in range(i + 1, len(pieces)):
                union = _merge(pieces[i], pieces[j])
                if union is not None and is_convex(v[union]):
                    pieces[i] = union
                    del pieces[j]
                    merged = True
                    break
            if merged:
                break
    return [v[p] for p in pieces]


def _merge(p: list[int], q: list[int]) -> list[int] | None:
    """The cycle of vertex ids around two counter-clockwise pieces that share an edge, or
    None if they share none."""
    n = len(p)
    for k in range(n):
        a, b = p[k], p[(k + 1) % n]
        if a in q and b in q:
            m = len(q)
            j = q.index(b)
            if q[(j + 1) % m] != a:
                continue
            # Walk p from b round to a, then q from a round to b (excluding shared ends).
            out = [p[(k + 1 + t) % n] for t in range(n)]  # starts at b, ends at a
            rest = [q[(j + 2 + t) % m] for t in range(m - 2)]  # after a, before b
            return out + rest
    return None


@dataclass(frozen=True, eq=False)
class ConvexPieces:
    """Every convex piece of every obstacle, padded to the same vertex count K.

    Attributes:
        vertices: (P, K, 2) counter-clockwise vertices [m]; shorter pieces repeat their last.
        ends: (P, K, 2) the other end of edge k, which starts at vertex k (a piece's closing
            edge runs from its last real vertex back to vertex 0; padding edges have zero
            length).
        edge_valid: (P, K) whether edge k is a real edge.
        normals: (P, K, 2) outward unit normals of the edges (zero where not valid).
        offsets: (P, K) ``n_k . v_k``: the piece lies in ``n_k . x <= offsets_k``.
        lowest: (P, K) ``min_v n_k . v``, the far side of the piece along each normal.
        obstacle: (P,) index of the obstacle each piece belongs to.
    """

    vertices: Array
    ends: Array
    edge_valid: NDArray[np.bool_]
    normals: Array
    offsets: Array
    lowest: Array
    obstacle: NDArray[np.int64]

    @classmethod
    def build(cls, pieces_per_obstacle: list[list[Array]]) -> ConvexPieces:
        flat = [(i, p) for i, pieces in enumerate(pieces_per_obstacle) for p in pieces]
        K = max((len(p) for _, p in flat), default=3)
        P = len(flat)
        V = np.zeros((P, K, 2))
        valid = np.zeros((P, K), dtype=bool)
        for j, (_, p) in enumerate(flat):
            V[j, : len(p)] = p
            V[j, len(p) :] = p[-1]
            valid[j, : len(p)] = True
        W = V.copy()
        for j, (_, p) in enumerate(flat):
            W[j, : len(p)] = np.roll(p, -1, axis=0)
        d = W - V
        length = np.linalg.norm(d, axis=2)
        valid &= length > 0
        normals = np.where(
            valid[..., None],
            np.stack([d[..., 1], -d[..., 0]], axis=2)
            / np.where(length > 0, length, 1.0)[..., None],
            0.0,
        )
        offsets = np.sum(normals * V, axis=2)
        lowest = np.min(np.einsum("pkc,pjc->pkj", normals, V), axis=2)
        return cls(
            V, W, valid, normals, offsets, lowest, np.array([i for i, _ in flat], dtype=np.int64)
        )

    @property
    def count(self) -> int:
        return len(self.obstacle)

    @property
    def centers(self) -> Array:
        """(P, 2) centres of the pieces' bounding circles (their vertex means) [m]."""
        return self.vertices.mean(axis=1) if self.count else np.zeros((0, 2))

    @property
    def radii(self) -> Array:
        """(P,) radii of the bounding circles [m]: every point of piece p lies within
        ``radii[p]`` of ``centers[p]``."""
        d = self.vertices - self.centers[:, None, :]
        return np.sqrt(np.sum(d * d, axis=2)).max(axis=1) if self.count else np.zeros(0)
