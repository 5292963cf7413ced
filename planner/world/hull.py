"""The region a link sweeps between two configurations, to second order in the step: the
convex hull of its two end positions (exact for a translation or a rotation about an end).

The hull's boundary lies on the six segments joining its four corners, so its distance from
an obstacle apart from it is the least distance of those six segments; an obstacle held wholly
inside the hull has a vertex inside it, which :func:`in_hull` detects.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["HULL_PAIRS", "hull_corners", "hull_edges", "in_hull"]

Array = NDArray[np.float64]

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


def in_hull(corners: Array, points: Array) -> NDArray[np.bool_]:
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
