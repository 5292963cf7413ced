"""Rest-to-rest joint profiles for initial guesses: the minimum-jerk blend, a motion through a
via point, and timing along a joint-space polyline.

All start and end at rest with zero acceleration; all are quintics in time (or piecewise
linear in joint space with quintic timing), so both trajectory bases hold the first two
exactly.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["along_path", "minimum_jerk", "minimum_jerk_blend", "with_via"]

Array = NDArray[np.float64]


def minimum_jerk_blend(s: ArrayLike) -> Array:
    """The minimum-jerk blend ``10 s^3 - 15 s^4 + 6 s^5`` of normalised time ``s`` in [0, 1]:
    0 to 1 with zero slope and curvature at both ends."""
    s = np.asarray(s, dtype=float)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def minimum_jerk(q0: Array, q1: Array, duration: float, count: int = 61) -> tuple[Array, Array]:
    """Rest-to-rest minimum-jerk joint motion ``q0 + (q1 - q0) blend(t / T)``:
    (t (count,) [s], q (count, n) [rad])."""
    t = np.linspace(0.0, duration, count)
    blend = minimum_jerk_blend(t / duration)
    return t, np.asarray(q0) + blend[:, None] * (np.asarray(q1) - np.asarray(q0))


def with_via(
    q0: Array, q1: Array, via: Array, duration: float, count: int = 61
) -> tuple[Array, Array]:
    """Rest-to-rest motion from q0 to q1 passing ``via`` (..., n) at mid-time: the
    minimum-jerk motion plus the bump ``16 s^2 (1 - s)^2`` (zero slope at both ends, 1 at
    s = 1/2) times the offset of ``via`` from the straight motion's midpoint. A quintic, so
    both bases hold it exactly. Returns (t (count,), q (..., count, n))."""
    t, q = minimum_jerk(q0, q1, duration, count)
    s = (t / duration)[:, None]
    mid = 0.5 * (np.asarray(q0) + np.asarray(q1))
    bump = 16 * s**2 * (1 - s) ** 2
    return t, q + bump * (np.asarray(via)[..., None, :] - mid)


def along_path(path: Array, duration: float, count: int = 61) -> tuple[Array, Array]:
    """Rest-to-rest motion along a joint-space polyline (k, n) [rad]: arc length in joint
    space with minimum-jerk timing. Returns (t (count,) [s], q (count, n) [rad])."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.r_[0.0, np.cumsum(seg)]
    t = np.linspace(0.0, duration, count)
    arc = cum[-1] * minimum_jerk_blend(t / duration)
    q = np.stack([np.interp(arc, cum, path[:, j]) for j in range(path.shape[1])], axis=1)
    return t, q
