"""Exact collision tests by ray casting (the paper's section 3.1, vectorised).

Conventions for boundary cases, chosen so every case is decided one way every time:

* :func:`points_in_polygon` uses the half-open crossing rule (an edge counts for a
  horizontal ray from the point when exactly one of its ends lies strictly above the
  point's y). Interior points are inside and exterior points outside exactly; a point on
  the boundary is inside on left and bottom edges and outside on right and top ones, the
  same way for every point and polygon.
* :func:`segments_intersect_polygon` is closed: a segment that touches the polygon's
  boundary (at a vertex, along a collinear edge, or with an endpoint on an edge) intersects
  it, so a link resting on an obstacle counts as a contact.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["points_in_polygon", "segments_intersect_polygon"]

Array = NDArray[np.float64]


#: Point-edge pairs per block of work (the temporaries stay a few megabytes).
_BLOCK = 2**18


def _blocks(count: int, per_item: int) -> list[slice]:
    step = max(1, _BLOCK // max(per_item, 1))
    return [slice(i, i + step) for i in range(0, count, step)]


def points_in_polygon(points: ArrayLike, vertices: ArrayLike) -> NDArray[np.bool_]:
    """(...) whether each point (..., 2) is inside the simple polygon ``vertices`` (V, 2)
    (either orientation), by counting crossings of a ray towards +x."""
    p = np.asarray(points, dtype=float)
    v = np.asarray(vertices, dtype=float)
    flat = p.reshape(-1, 2)
    if len(flat) * len(v) > _BLOCK:
        out = np.concatenate([_points_in(flat[b], v) for b in _blocks(len(flat), len(v))])
        return out.reshape(p.shape[:-1])
    return _points_in(p, v)


def _points_in(p: Array, v: Array) -> NDArray[np.bool_]:
    w = np.roll(v, -1, axis=0)
    px, py = p[..., 0, None], p[..., 1, None]
    crosses = (v[:, 1] > py) != (w[:, 1] > py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = v[:, 0] + (py - v[:, 1]) * (w[:, 0] - v[:, 0]) / (w[:, 1] - v[:, 1])
    return (np.count_nonzero(crosses & (px < x_at), axis=-1) % 2) == 1


def _orient(ax, ay, bx, by, cx, cy):
    """Sign of the cross product (b - a) x (c - a): +1 left turn, -1 right, 0 collinear."""
    return np.sign((bx - ax) * (cy - ay) - (by - ay) * (cx - ax))


def _on_segment(ax, ay, bx, by, cx, cy):
    """For collinear a, b, c: whether c lies within the bounding box of segment ab."""
    return (
        (np.minimum(ax, bx) <= cx)
        & (cx <= np.maximum(ax, bx))
        & (np.minimum(ay, by) <= cy)
        & (cy <= np.maximum(ay, by))
    )


def segments_intersect_polygon(
    a: ArrayLike, b: ArrayLike, vertices: ArrayLike
) -> NDArray[np.bool_]:
    """(...) whether each closed segment from ``a`` to ``b`` (..., 2) meets the closed
    polygon ``vertices`` (V, 2): an endpoint inside it, or the segment meeting an edge."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    v = np.asarray(vertices, dtype=float)
    fa, fb = a.reshape(-1, 2), b.reshape(-1, 2)
    if len(fa) * len(v) > _BLOCK:
        blocks = _blocks(len(fa), len(v))
        out = np.concatenate([_segments_meet(fa[k], fb[k], v) for k in blocks])
        return out.reshape(a.shape[:-1])
    return _segments_meet(a, b, v)


def _segments_meet(a: Array, b: Array, v: Array) -> NDArray[np.bool_]:
    w = np.roll(v, -1, axis=0)
    ax, ay, bx, by = a[..., 0, None], a[..., 1, None], b[..., 0, None], b[..., 1, None]
    cx, cy, dx, dy = v[:, 0], v[:, 1], w[:, 0], w[:, 1]
    o1 = _orient(ax, ay, bx, by, cx, cy)
    o2 = _orient(ax, ay, bx, by, dx, dy)
    o3 = _orient(cx, cy, dx, dy, ax, ay)
    o4 = _orient(cx, cy, dx, dy, bx, by)
    proper = (o1 * o2 < 0) & (o3 * o4 < 0)
    touching = (
        ((o1 == 0) & _on_segment(ax, ay, bx, by, cx, cy))
        | ((o2 == 0) & _on_segment(ax, ay, bx, by, dx, dy))
        | ((o3 == 0) & _on_segment(cx, cy, dx, dy, ax, ay))
        | ((o4 == 0) & _on_segment(cx, cy, dx, dy, bx, by))
    )
    return np.any(proper | touching, axis=-1) | points_in_polygon(a, v)
