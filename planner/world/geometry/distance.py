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


class _Segments(NamedTuple):
    """Segment ends and directions as (S, 1, 1) components."""

    ax: Array
    ay: Array
    bx: Array
    by: Array
    sx: Array
    sy: Array
    point: Array  # zero length
    L2s: Array  # squared length, 1 where zero


def _segments(a: Array, b: Array) -> _Segments:
    ax, ay = a[:, 0, None, None], a[:, 1, None, None]
    bx, by = b[:, 0, None, None], b[:, 1, None, None]
    sx, sy = bx - ax, by - ay
    L2 = sx * sx + sy * sy  # (S, 1, 1)
    point = L2 == 0
    return _Segments(ax, ay, bx, by, sx, sy, point, np.where(point, 1.0, L2))


class _Apart(NamedTuple):
    """The nearest feature pair: distance (S, P), which candidate (S, P) among the 3 K
    (a to edge k, b to edge k, vertex k to the segment), and the nearest points."""

    d_sep: Array
    k: Array
    us: Array
    fax: Array
    fay: Array
    fbx: Array
    fby: Array


def _apart(sg: _Segments, pc: _Pieces) -> _Apart:
    vx, vy, wx, wy = pc.vx, pc.vy, pc.wx, pc.wy
    ex, ey = wx - vx, wy - vy
    ee = ex * ex + ey * ey
    ee_safe = np.where(ee > 0, ee, 1.0)

    def point_edge(px, py):
        u = np.clip(((px - vx) * ex + (py - vy) * ey) / ee_safe, 0.0, 1.0)
        fx, fy = vx + u * ex, vy + u * ey
        return np.sqrt((px - fx) ** 2 + (py - fy) ** 2), fx, fy

    da, fax, fay = point_edge(sg.ax, sg.ay)
    db, fbx, fby = point_edge(sg.bx, sg.by)
    us = np.clip(((vx - sg.ax) * sg.sx + (vy - sg.ay) * sg.sy) / sg.L2s, 0.0, 1.0)
    cx, cy = sg.ax + us * sg.sx, sg.ay + us * sg.sy
    dv = np.sqrt((cx - vx) ** 2 + (cy - vy) ** 2)
    cand = np.concatenate([da, db, dv], axis=2)
    return _Apart(np.min(cand, axis=2), np.argmin(cand, axis=2), us, fax, fay, fbx, fby)


class _Overlap(NamedTuple):
    """Overlaps along the separating axes: the pieces' edge normals (least at edge e) and
    the segment's own normal (ns, plus and minus sides); depth = the least of them."""

    depth: Array
    e: Array
    pa: Array
    pb: Array
    ov_out: Array
    ov_in: Array
    ov_e: Array
    ov_seg: Array
    ov_plus: Array
    ov_minus: Array
    proj: Array
    tx: Array
    ty: Array
    L: Array


def _overlap(sg: _Segments, pc: _Pieces) -> _Overlap:
    nx, ny = pc.nx, pc.ny
    pa = sg.ax * nx + sg.ay * ny
    pb = sg.bx * nx + sg.by * ny
    ov_out = pc.off - np.minimum(pa, pb)
    ov_in = np.maximum(pa, pb) - pc.low
    ov_edge = np.where(pc.valid, np.minimum(ov_out, ov_in), np.inf)
    e = np.argmin(ov_edge, axis=2)
    ov_e = np.min(ov_edge, axis=2)
    L = np.sqrt(sg.L2s)
    tx, ty = sg.sx / L, sg.sy / L
    nsx, nsy = -ty, tx  # (S, 1, 1)
    proj = nsx * pc.vx + nsy * pc.vy  # (S, P, K)
    cs = (nsx * sg.ax + nsy * sg.ay)[..., 0]
    ov_plus = proj.max(axis=2) - cs
    ov_minus = cs - proj.min(axis=2)
    ov_seg = np.where(sg.point[..., 0], np.inf, np.minimum(ov_plus, ov_minus))
    depth = np.minimum(ov_e, ov_seg)
    return _Overlap(
        depth, e, pa, pb, ov_out, ov_in, ov_e, ov_seg, ov_plus, ov_minus, proj, tx, ty, L
    )


def _evaluate(a: Array, b: Array, pc: _Pieces, want_gradient: bool):
    """Core of both entry points: values (S, P) and, if wanted, gradients (S, P, 2)."""
    sg = _segments(a, b)
    ap = _apart(sg, pc)
    ov = _overlap(sg, pc)
    inside = ov.depth > 0
    value = np.where(inside, -ov.depth, ap.d_sep)
    if not want_gradient:
        return value, None, None
    g = _gradient_apart(sg, pc, ap)
    if inside.any():
        g = _gradient_inside(sg, pc, ov, inside, g)
    gax, gay, gbx, gby = g
    return value, np.stack([gax, gay], axis=-1), np.stack([gbx, gby], axis=-1)


def _pick(x: Array, idx: Array) -> Array:
    """x (.., .., K), broadcast to idx's (S, P), at index idx along its last axis."""
    full = np.broadcast_to(x, (*idx.shape, x.shape[-1]))
    return np.take_along_axis(full, idx[..., None], axis=2)[..., 0]


def _gradient_apart(sg: _Segments, pc: _Pieces, ap: _Apart) -> tuple[Array, ...]:
    """(d/dax, d/day, d/dbx, d/dby) of the separation distance, each (S, P)."""
    K = pc.vx.shape[-1]
    kk, which = ap.k % K, ap.k // K  # which: 0 a-edge, 1 b-edge, 2 vertex-segment
    safe = np.where(ap.d_sep > 0, ap.d_sep, 1.0)
    Ax, Ay, Bx, By = sg.ax[..., 0], sg.ay[..., 0], sg.bx[..., 0], sg.by[..., 0]
    Sx, Sy = sg.sx[..., 0], sg.sy[..., 0]
    u_k = _pick(ap.us, kk)
    vkx, vky = _pick(pc.vx, kk), _pick(pc.vy, kk)
    nvx = (Ax + u_k * Sx - vkx) / safe
    nvy = (Ay + u_k * Sy - vky) / safe
    gax = np.where(
        which == 0, (Ax - _pick(ap.fax, kk)) / safe, np.where(which == 2, (1 - u_k) * nvx, 0.0)
    )
    gay = np.where(
        which == 0, (Ay - _pick(ap.fay, kk)) / safe, np.where(which == 2, (1 - u_k) * nvy, 0.0)
    )
    gbx = np.where(
        which == 1, (Bx - _pick(ap.fbx, kk)) / safe, np.where(which == 2, u_k * nvx, 0.0)
    )
    gby = np.where(
        which == 1, (By - _pick(ap.fby, kk)) / safe, np.where(which == 2, u_k * nvy, 0.0)
    )
    return gax, gay, gbx, gby


def _gradient_inside(
    sg: _Segments, pc: _Pieces, ov: _Overlap, inside: Array, g: tuple[Array, ...]
) -> tuple[Array, ...]:
    """The gradients ``g`` with those of the penetration depth where ``inside``."""
    gax, gay, gbx, gby = g
    e = ov.e
    # Edge axis: value = min(pa, pb) - offset (pushed out along +n) or
    # lowest - max(pa, pb) (pushed out along -n).
    nex, ney = _pick(pc.nx, e), _pick(pc.ny, e)
    pa_e, pb_e = _pick(ov.pa, e), _pick(ov.pb, e)
    use_out = _pick(ov.ov_out, e) <= _pick(ov.ov_in, e)
    a_low = pa_e <= pb_e
    ca_e = np.where(use_out & a_low, 1.0, np.where(~use_out & ~a_low, -1.0, 0.0))
    cb_e = np.where(use_out & ~a_low, 1.0, np.where(~use_out & a_low, -1.0, 0.0))
    # Segment axis: value = -f(v_max) or f(v_min), f(v) = n_s . (v - a).
    Ax, Ay = sg.ax[..., 0], sg.ay[..., 0]
    tx, ty = ov.tx[..., 0], ov.ty[..., 0]
    plus = ov.ov_plus <= ov.ov_minus
    istar = np.where(plus, ov.proj.argmax(axis=2), ov.proj.argmin(axis=2))
    wx_, wy_ = _pick(pc.vx, istar) - Ax, _pick(pc.vy, istar) - Ay
    wt = (wx_ * tx + wy_ * ty) / ov.L[..., 0]
    sign = np.where(plus, -1.0, 1.0)
    NSx, NSy = -ty, tx
    seg_wins = ov.ov_seg < ov.ov_e

    def sel(s_val: Array, e_val: Array) -> Array:
        return np.where(seg_wins, s_val, e_val)

    gax = np.where(inside, sel(sign * NSx * (wt - 1), ca_e * nex), gax)
    gay = np.where(inside, sel(sign * NSy * (wt - 1), ca_e * ney), gay)
    gbx = np.where(inside, sel(-sign * wt * NSx, cb_e * nex), gbx)
    gby = np.where(inside, sel(-sign * wt * NSy, cb_e * ney), gby)
    return gax, gay, gbx, gby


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
    Segments are worked in blocks, so the temporaries stay a few megabytes however many
    segments and pieces there are.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    S = len(a)
    value = np.full(S, float(cutoff))
    which = np.full(S, -1, dtype=np.int64)
    if pieces.count == 0 or S == 0:
        return value, which
    step = _chunk(pieces.count)
    for start in range(0, S, step):
        block = slice(start, start + step)
        value[block], which[block] = _nearest_block(a[block], b[block], pieces, cutoff)
    return value, which


def _nearest_block(
    a: Array, b: Array, pieces: ConvexPieces, cutoff: float
) -> tuple[Array, NDArray[np.int64]]:
    S = len(a)
    value = np.full(S, float(cutoff))
    which = np.full(S, -1, dtype=np.int64)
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
