r"""Signed distance between segments and convex polygons, with its exact gradient.

For a segment S = [a, b] and a convex piece P:

* apart, the Euclidean distance, attained between an endpoint of S and an edge of P or a
  vertex of P and S (for two convex polygons the nearest pair always involves a vertex);
* overlapping, minus the penetration depth: the smallest translation that separates them,
  which by the separating-axis theorem is the least overlap of their projections on P's edge
  normals and on S's normal.

Both branches meet at 0 on contact, so the function is continuous, and piecewise smooth:
its gradient with respect to a and b is exact wherever the nearest feature pair (or the
separating axis) is unique. With ``u`` the parameter of the nearest point ``c = a + u (b - a)``
and ``n = (c - v) / d`` for a vertex v:

    d(vertex-segment) / da = (1 - u) n,   d / db = u n

For the segment's own axis, with ``t = (b - a) / L``, normal ``n_s`` and the extreme vertex
``v*``, ``f = n_s . (v* - a)`` has ``df/da = n_s ((w . t) / L - 1)`` and
``df/db = -(w . t) / L n_s`` where ``w = v* - a``.

Work is done on x and y components separately (cheaper than small vector axes), for every
(segment, piece, edge) at once; gradients are computed only for the pairs asked for.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .convex import ConvexPieces

__all__ = ["SegmentDistance", "nearest_piece", "segment_distance", "segment_distance_gradient"]

Array = NDArray[np.float64]


class SegmentDistance(NamedTuple):
    """Signed distances [m] and, when asked for, their gradients with respect to the
    segments' ends [m/m] (empty arrays otherwise)."""

    value: Array
    grad_a: Array
    grad_b: Array


class _Pieces(NamedTuple):
    """Piece arrays as x/y components, shaped to broadcast against (S, 1, 1) segments."""

    vx: Array
    vy: Array
    wx: Array
    wy: Array
    nx: Array
    ny: Array
    off: Array
    low: Array
    valid: Array


def _components(pieces: ConvexPieces, index: NDArray[np.int64] | None = None) -> _Pieces:
    """All pieces as (1, P, K) arrays, or piece ``index[s]`` for segment s as (S, 1, K)."""

    def take(x: Array) -> Array:
        return x[None] if index is None else x[index][:, None]

    V, W, N = pieces.vertices, pieces.ends, pieces.normals
    return _Pieces(
        take(V[..., 0]),
        take(V[..., 1]),
        take(W[..., 0]),
        take(W[..., 1]),
        take(N[..., 0]),
        take(N[..., 1]),
        take(pieces.offsets),
        take(pieces.lowest),
        take(pieces.edge_valid),
    )


def _evaluate(a: Array, b: Array, pc: _Pieces, want_gradient: bool):
    """Core of both entry points: values (S, P) and, if wanted, gradients (S, P, 2)."""
    ax, ay = a[:, 0, None, None], a[:, 1, None, None]
    bx, by = b[:, 0, None, None], b[:, 1, None, None]
    vx, vy, wx, wy = pc.vx, pc.vy, pc.wx, pc.wy
    ex, ey = wx - vx, wy - vy
    ee = ex * ex + ey * ey
    ee_safe = np.where(ee > 0, ee, 1.0)

    def point_edge(px, py):
        u = np.clip(((px - vx) * ex + (py - vy) * ey) / ee_safe, 0.0, 1.0)
        fx, fy = vx + u * ex, vy + u * ey
        return np.sqrt((px - fx) ** 2 + (py - fy) ** 2), fx, fy

    da, fax, fay = point_edge(ax, ay)
    db, fbx, fby = point_edge(bx, by)
    sx, sy = bx - ax, by - ay
    L2 = sx * sx + sy * sy  # (S, 1, 1)
    point = L2 == 0
    L2s = np.where(point, 1.0, L2)
    us = np.clip(((vx - ax) * sx + (vy - ay) * sy) / L2s, 0.0, 1.0)
    cx, cy = ax + us * sx, ay + us * sy
    dv = np.sqrt((cx - vx) ** 2 + (cy - vy) ** 2)
    # Nearest feature pair among 3 K candidates.
    cand = np.concatenate([da, db, dv], axis=2)
    k = np.argmin(cand, axis=2)
    d_sep = np.min(cand, axis=2)
    # Overlap along each separating axis.
    nx, ny = pc.nx, pc.ny
    pa = ax * nx + ay * ny
    pb = bx * nx + by * ny
    ov_out = pc.off - np.minimum(pa, pb)
    ov_in = np.maximum(pa, pb) - pc.low
    ov_edge = np.where(pc.valid, np.minimum(ov_out, ov_in), np.inf)
    e = np.argmin(ov_edge, axis=2)
    ov_e = np.min(ov_edge, axis=2)
    L = np.sqrt(L2s)
    tx, ty = sx / L, sy / L
    nsx, nsy = -ty, tx  # (S, 1, 1)
    proj = nsx * vx + nsy * vy  # (S, P, K)
    cs = (nsx * ax + nsy * ay)[..., 0]
    ov_plus = proj.max(axis=2) - cs
    ov_minus = cs - proj.min(axis=2)
    ov_seg = np.where(point[..., 0], np.inf, np.minimum(ov_plus, ov_minus))
    depth = np.minimum(ov_e, ov_seg)
    inside = depth > 0
    value = np.where(inside, -depth, d_sep)
    if not want_gradient:
        return value, None, None

    S, P = value.shape
    K = vx.shape[-1]

    def pick(x: Array, idx: Array) -> Array:
        full = np.broadcast_to(x, (S, P, x.shape[-1]))
        return np.take_along_axis(full, idx[..., None], axis=2)[..., 0]

    kk, which = k % K, k // K  # which: 0 a-edge, 1 b-edge, 2 vertex-segment
    safe = np.where(d_sep > 0, d_sep, 1.0)
    Ax, Ay, Bx, By = ax[..., 0], ay[..., 0], bx[..., 0], by[..., 0]
    Sx, Sy = sx[..., 0], sy[..., 0]
    u_k = pick(us, kk)
    vkx, vky = pick(vx, kk), pick(vy, kk)
    nvx = (Ax + u_k * Sx - vkx) / safe
    nvy = (Ay + u_k * Sy - vky) / safe
    gax = np.where(
        which == 0, (Ax - pick(fax, kk)) / safe, np.where(which == 2, (1 - u_k) * nvx, 0.0)
    )
    gay = np.where(
        which == 0, (Ay - pick(fay, kk)) / safe, np.where(which == 2, (1 - u_k) * nvy, 0.0)
    )
    gbx = np.where(which == 1, (Bx - pick(fbx, kk)) / safe, np.where(which == 2, u_k * nvx, 0.0))
    gby = np.where(which == 1, (By - pick(fby, kk)) / safe, np.where(which == 2, u_k * nvy, 0.0))
    if inside.any():
        # Edge axis: value = min(pa, pb) - offset (pushed out along +n) or
        # lowest - max(pa, pb) (pushed out along -n).
        nex, ney = pick(nx, e), pick(ny, e)
        pa_e, pb_e = pick(pa, e), pick(pb, e)
        use_out = pick(ov_out, e) <= pick(ov_in, e)
        a_low = pa_e <= pb_e
        ca_e = np.where(use_out & a_low, 1.0, np.where(~use_out & ~a_low, -1.0, 0.0))
        cb_e = np.where(use_out & ~a_low, 1.0, np.where(~use_out & a_low, -1.0, 0.0))
        # Segment axis: value = -f(v_max) or f(v_min), f(v) = n_s . (v - a).
        plus = ov_plus <= ov_minus
        istar = np.where(plus, proj.argmax(axis=2), proj.argmin(axis=2))
        wx_, wy_ = pick(vx, istar) - Ax, pick(vy, istar) - Ay
        Ls = L[..., 0]
        wt = (wx_ * tx[..., 0] + wy_ * ty[..., 0]) / Ls
        sign = np.where(plus, -1.0, 1.0)
        NSx, NSy = nsx[..., 0], nsy[..., 0]
        seg_wins = ov_seg < ov_e
        sel = lambda s_val, e_val: np.where(seg_wins, s_val, e_val)  # noqa: E731
        gax = np.where(inside, sel(sign * NSx * (wt - 1), ca_e * nex), gax)
        gay = np.where(inside, sel(sign * NSy * (wt - 1), ca_e * ney), gay)
        gbx = np.where(inside, sel(-sign * wt * NSx, cb_e * nex), gbx)
        gby = np.where(inside, sel(-sign * wt * NSy, cb_e * ney), gby)
    return value, np.stack([gax, gay], axis=-1), np.stack([gbx, gby], axis=-1)


#: Elements per temporary array the value-only paths work in (half a megabyte of float64).
_BLOCK = 2**16


def _chunk(per_item: int) -> int:
    """Items per block so that per_item values each stay within _BLOCK."""
    return max(1, _BLOCK // max(per_item, 1))


def segment_distance(
    a: ArrayLike, b: ArrayLike, pieces: ConvexPieces, gradient: bool = True
) -> SegmentDistance:
    """Signed distance (S, P) between each segment [a_s, b_s] (a, b: (S, 2) [m]) and each
    convex piece, with gradients (S, P, 2) when ``gradient``. A segment of zero length is a
    point (it has no axis of its own)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    step = _chunk(pieces.count * pieces.vertices.shape[1])
    if not gradient and len(a) > step:
        # Values alone, in blocks of segments, so the temporaries stay a few megabytes.
        value = np.concatenate(
            [
                _evaluate(a[i : i + step], b[i : i + step], _components(pieces), False)[0]
                for i in range(0, len(a), step)
            ]
        )
        return SegmentDistance(value, np.zeros((0, 2)), np.zeros((0, 2)))
    value, ga, gb = _evaluate(a, b, _components(pieces), gradient)
    empty = np.zeros((0, 2))
    return SegmentDistance(value, ga if ga is not None else empty, gb if gb is not None else empty)


def segment_distance_gradient(
    a: ArrayLike, b: ArrayLike, pieces: ConvexPieces, piece: ArrayLike
) -> SegmentDistance:
    """Signed distance between segment s and piece ``piece[s]`` only, with gradients:
    values (S,), gradients (S, 2) each."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    idx = np.asarray(piece, dtype=np.int64)
    value, ga, gb = _evaluate(a, b, _components(pieces, idx), True)
    return SegmentDistance(value[:, 0], ga[:, 0], gb[:, 0])  # type: ignore[index]


def nearest_piece(
    a: ArrayLike, b: ArrayLike, pieces: ConvexPieces, cutoff: float = np.inf
) -> tuple[Array, NDArray[np.int64]]:
    """For each segment (a, b: (S, 2) [m]) the least signed distance to any piece, capped at
    ``cutoff`` [m], and that piece's index (-1 where capped).

    Only pairs that can come within the cutoff are computed exactly: a pair is skipped when
    the distance from the piece's bounding circle to the segment, a lower bound of their
    distance, is already at least the cutoff. ``min(true distance, cutoff)`` is continuous,
    so an influence distance of this kind leaves a constraint exact where it can be active.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    S = len(a)
    value = np.full(S, float(cutoff))
    which = np.full(S, -1, dtype=np.int64)
    if pieces.count == 0 or S == 0:
        return value, which
    if np.isinf(cutoff):
        seg, piece = np.repeat(np.arange(S), pieces.count), np.tile(np.arange(pieces.count), S)
    else:
        c, r = pieces.centers, pieces.radii  # (P, 2), (P,)
        d = b - a
        dd = np.sum(d * d, axis=1)
        u = np.clip(
            np.einsum("spc,sc->sp", c[None] - a[:, None], d) / np.where(dd > 0, dd, 1.0)[:, None],
            0.0,
            1.0,
        )
        foot = a[:, None] + u[..., None] * d[:, None]
        lower = np.sqrt(np.sum((c[None] - foot) ** 2, axis=2)) - r[None]
        seg, piece = np.nonzero(lower < cutoff)
    if len(seg) == 0:
        return value, which
    step = _chunk(pieces.vertices.shape[1])
    sd = np.concatenate(
        [
            _evaluate(
                a[seg[i : i + step]],
                b[seg[i : i + step]],
                _components(pieces, piece[i : i + step]),
                False,
            )[0][:, 0]
            for i in range(0, len(seg), step)
        ]
    )
    # Least per segment: sort the candidates by (segment, distance), keep each segment's first.
    order = np.lexsort((sd, seg))
    seg, piece, sd = seg[order], piece[order], sd[order]
    first = np.r_[True, seg[1:] != seg[:-1]]
    keep = first & (sd < cutoff)
    value[seg[keep]] = sd[keep]
    which[seg[keep]] = piece[keep]
    return value, which
