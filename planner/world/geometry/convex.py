"""Polygons split into convex pieces, held as padded arrays for vectorised distance work.

Decomposition (Hertel-Mehlhorn): a constrained Delaunay triangulation of the polygon
(shapely), then remove each internal diagonal whose two sides merge into a convex polygon.
The result has at most four times the minimum number of convex pieces.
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
    ``vertices`` (V, 2). A convex polygon is returned whole.

    Cost: the triangulation is O(V log V); each internal diagonal is then visited once, in a
    fixed order, and removed when the union of its two pieces stays convex, which only the
    angles at the diagonal's two ends decide (both pieces are convex): O(V) merges, each
    linear in the size of the pieces it joins."""
    v = counter_clockwise(np.asarray(vertices, dtype=float))
    if is_convex(v):
        return [v]
    index = {tuple(p): i for i, p in enumerate(v)}
    triangles: list[list[int]] = []
    for tri in shapely.constrained_delaunay_triangles(shapely.Polygon(v)).geoms:
        ids = [index[tuple(c)] for c in np.asarray(tri.exterior.coords)[:-1]]
        pts = v[ids]
        if counter_clockwise(pts) is not pts:
            ids = ids[::-1]
        triangles.append(ids)
    return [v[p] for p in _merge_pieces(v, triangles)]


def _edges(piece: list[int]) -> list[tuple[int, int]]:
    return [(piece[k], piece[(k + 1) % len(piece)]) for k in range(len(piece))]


def _merge_pieces(v: Array, triangles: list[list[int]]) -> list[list[int]]:
    """Hertel-Mehlhorn on counter-clockwise triangles of vertex ids."""
    pieces = dict(enumerate(triangles))
    owner = {e: i for i, p in pieces.items() for e in _edges(p)}  # directed edge -> piece
    diagonals = [(a, b) for p in triangles for a, b in _edges(p) if (b, a) in owner and a < b]
    scale = float(np.ptp(v, axis=0).max()) ** 2
    for a, b in diagonals:
        i, j = owner[(a, b)], owner[(b, a)]
        union = _join(pieces[i], pieces[j], a, b)
        if not (_convex_at(v, union, a, scale) and _convex_at(v, union, b, scale)):
            continue
        pieces[i] = union
        del pieces[j], owner[(a, b)], owner[(b, a)]
        for e in _edges(union):
            owner[e] = i
    return [pieces[k] for k in sorted(pieces)]


def _join(p: list[int], q: list[int], a: int, b: int) -> list[int]:
    """The cycle of vertex ids around counter-clockwise pieces p (with edge a -> b) and q
    (with edge b -> a), without that edge."""
    k, j = p.index(b), q.index(a)
    n, m = len(p), len(q)
    around_p = [p[(k + t) % n] for t in range(n)]  # from b round to a
    rest_q = [q[(j + 1 + t) % m] for t in range(m - 2)]  # after a, before b
    return around_p + rest_q


def _convex_at(v: Array, cycle: list[int], w: int, scale: float, tol: float = 1e-12) -> bool:
    """Whether the counter-clockwise ``cycle`` turns left (or goes straight) at vertex w."""
    k = cycle.index(w)
    prev, nxt = v[cycle[k - 1]], v[cycle[(k + 1) % len(cycle)]]
    d1, d2 = v[w] - prev, nxt - v[w]
    return bool(d1[0] * d2[1] - d1[1] * d2[0] >= -tol * scale)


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
        # Per piece, its own vertices only: (K_p, K_p) each, not (P, K, K) padded to the
        # largest piece (a 500-gon among 500 triangles would take a gigabyte).
        lowest = np.zeros((P, K))
        for j, (_, p) in enumerate(flat):
            lowest[j] = np.min(np.einsum("kc,jc->kj", normals[j], V[j, : len(p)]), axis=1)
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
