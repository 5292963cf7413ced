"""Elementary polygon facts: orientation by signed area, and convexity."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["counter_clockwise", "is_convex", "signed_area2"]

Array = NDArray[np.float64]


def signed_area2(v: Array) -> float:
    """Twice the signed area of the polygon ``v`` (V, 2) [m^2] (shoelace formula): positive
    when its vertices run counter-clockwise."""
    return float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))


def counter_clockwise(v: Array) -> Array:
    """``v`` itself if counter-clockwise, else a reversed copy."""
    return v if signed_area2(v) > 0 else v[::-1].copy()


def is_convex(v: Array, tol: float = 1e-12) -> bool:
    """Whether the counter-clockwise polygon ``v`` (V, 2) is convex (collinear vertices
    allowed), with cross products compared against ``tol`` times the squared extent."""
    d = np.roll(v, -1, axis=0) - v
    cross = d[:, 0] * np.roll(d[:, 1], -1) - d[:, 1] * np.roll(d[:, 0], -1)
    scale = float(np.ptp(v, axis=0).max()) ** 2
    return bool(np.all(cross >= -tol * scale))
