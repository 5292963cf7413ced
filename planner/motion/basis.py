"""Trajectory bases: each joint angle as a linear combination of fixed functions of time.

Both bases are clamped B-splines of degree 5 on normalised time ``s = t / T`` (which keeps the
matrices well conditioned whatever the duration):

* ``quintic`` -- the paper's eq. 5, one fifth-order polynomial per joint over the whole
  motion. With 6 control points and no interior knots a clamped B-spline *is* a polynomial
  of degree 5 (the Bernstein form), so the quintic basis is the B-spline with K = 6; its
  coefficients convert exactly to the paper's ``a t^5 + b t^4 + ... + f`` with
  :meth:`TrajectoryBasis.monomial_coefficients`.
* ``bspline`` -- K >= 6 control points per joint, uniform interior knots: more freedom for
  paths and cluttered scenes, still C4-smooth.

Coefficients are an array ``C`` of shape (K, n) [rad]: ``q(t) = B0(t) @ C``,
``qd(t) = B1(t) @ C`` [rad/s], ``qdd(t) = B2(t) @ C`` [rad/s^2], with the basis matrices
computed once per set of times. The B-spline's convex-hull property gives exact bounds:
``|qd_j(t)| <= max_i |V_ij|`` for the velocity control points V of
:meth:`TrajectoryBasis.velocity_control_points`. The matrices are SciPy's ``BSpline``
values, computed here by the same arithmetic (equal bit for bit, tested), which keeps
scipy.interpolate (0.2 s to import) out of planning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from math import comb
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["DEGREE", "BasisMatrices", "TrajectoryBasis"]

Array = NDArray[np.float64]
DEGREE = 5


def _knots(K: int) -> Array:
    """The clamped knot vector on [0, 1]: p + 1 zeros, K - p - 1 uniform interior knots,
    p + 1 ones."""
    p = DEGREE
    interior = np.linspace(0.0, 1.0, K - p + 1)[1:-1]
    knots = np.concatenate([np.zeros(p + 1), interior, np.ones(p + 1)])
    knots.flags.writeable = False
    return knots


@lru_cache(maxsize=32)
def _matrices(kind: str, duration: float, K: int, times: bytes) -> BasisMatrices:
    t = np.frombuffer(times, dtype=float)
    s = t / duration
    knots = _knots(K)
    coefficients = np.r_[np.eye(K), np.zeros((DEGREE + 1, K))]  # padded to len(knots)
    first = _derivative(knots, coefficients, DEGREE)
    second = _derivative(*first)
    out = BasisMatrices(
        _evaluate(knots, coefficients, DEGREE, s),
        _evaluate(*first, s) / duration,
        _evaluate(*second, s) / duration**2,
    )
    for a in out:
        a.flags.writeable = False
    return out


# The basis matrices are SciPy's (``BSpline(knots, eye(K), 5)`` and its ``derivative(1)``
# and ``derivative(2)``), computed here in SciPy's own order of floating-point operations
# (tested equal bit for bit), so that planning does not import scipy.interpolate (0.2 s).


def _derivative(t: Array, c: Array, k: int) -> tuple[Array, Array, int]:
    """The derivative of the spline (knots t, coefficients c (len(t), K), degree k) as a
    spline of degree k - 1 on t[1:-1], as SciPy's ``splder`` forms it."""
    dt = t[k + 1 : -1] - t[1 : -k - 1]
    c = (c[1 : -1 - k] - c[: -2 - k]) * k / dt[:, None]
    return t[1:-1], np.r_[c, np.zeros((k, c.shape[1]))], k - 1


def _evaluate(t: Array, c: Array, k: int, s: Array) -> Array:
    """The spline's K columns at s (m,) in [0, 1], (m, K): the knot interval of each s
    (the last one includes s = 1), its k + 1 nonzero basis values, summed in order."""
    span = np.clip(np.searchsorted(t, s, side="right") - 1, k, len(t) - k - 2)
    h = _nonzero(t, k, s, span)
    out = np.zeros((len(s), c.shape[1]))
    for a in range(k + 1):
        out += c[span - k + a, :] * h[:, a, None]
    return out


def _nonzero(t: Array, k: int, s: Array, span: Array) -> Array:
    """The k + 1 nonzero degree-k basis functions at s, for i = span - k .. span, (m, k + 1):
    de Boor's recurrence, vectorised over s."""
    h = np.zeros((len(s), k + 1))
    h[:, 0] = 1.0
    for j in range(1, k + 1):
        hh = h[:, :j].copy()
        h[:, 0] = 0.0
        for n in range(1, j + 1):
            right, left = t[span + n], t[span + n - j]
            same = right == left
            w = hh[:, n - 1] / np.where(same, 1.0, right - left)
            h[:, n - 1] += np.where(same, 0.0, w * (right - s))
            h[:, n] = np.where(same, 0.0, w * (s - left))
    return h


class BasisMatrices(NamedTuple):
    """Basis functions and their time derivatives at a set of times, each (len(t), K)."""

    B0: Array  # [1]
    B1: Array  # [1/s]
    B2: Array  # [1/s^2]


@dataclass(frozen=True)
class TrajectoryBasis:
    """A clamped degree-5 B-spline basis over ``[0, duration]``.

    Args:
        kind: ``"quintic"`` (then ``control_points`` must be 6) or ``"bspline"``.
        duration: T [s], > 0.
        control_points: K >= 6, the number of coefficients per joint.
    """

    kind: Literal["quintic", "bspline"]
    duration: float
    control_points: int = 6
    knots: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.kind not in ("quintic", "bspline"):
            raise ValueError(f"basis kind must be 'quintic' or 'bspline', got {self.kind!r}")
        if self.kind == "quintic" and self.control_points != DEGREE + 1:
            raise ValueError("the quintic basis has exactly 6 coefficients per joint")
        if self.control_points < DEGREE + 1:
            raise ValueError(
                f"a degree-5 B-spline needs at least 6 control points, got {self.control_points}"
            )
        if not (self.duration > 0 and np.isfinite(self.duration)):
            raise ValueError(f"duration must be finite and > 0, got {self.duration!r}")
        object.__setattr__(self, "knots", _knots(self.control_points))

    @classmethod
    def quintic(cls, duration: float) -> TrajectoryBasis:
        return cls("quintic", duration, DEGREE + 1)

    @classmethod
    def bspline(cls, duration: float, control_points: int) -> TrajectoryBasis:
        return cls("bspline", duration, control_points)

    @property
    def K(self) -> int:
        """Coefficients per joint."""
        return self.control_points

    def matrices(self, t: ArrayLike) -> BasisMatrices:
        """Basis matrices at times ``t`` [s] (any shape, flattened), each (len(t), K),
        read-only; the last few sets of times asked for are cached.

        Times outside ``[0, T]`` are refused: the B-spline is only defined on the motion."""
        t = np.asarray(t, dtype=float).reshape(-1)
        T = self.duration
        if t.size and not (np.all(t >= 0.0) and np.all(t <= T)):
            raise ValueError(f"times must lie in [0, {T!r}] s")
        return _matrices(self.kind, self.duration, self.K, t.tobytes())

    def evaluate(self, coefficients: ArrayLike, t: ArrayLike) -> tuple[Array, Array, Array]:
        """(q, qd, qdd) at times ``t``, each (len(t), n), for coefficients (K, n)."""
        C = self._check(coefficients)
        B = self.matrices(t)
        return B.B0 @ C, B.B1 @ C, B.B2 @ C

    def fit(self, t: ArrayLike, q: ArrayLike) -> Array:
        """(K, n) least-squares coefficients reproducing joint angles ``q`` (len(t), n) at
        times ``t`` (exact when q lies in the basis's span, e.g. any quintic)."""
        B0 = self.matrices(t).B0
        C, *_ = np.linalg.lstsq(B0, np.asarray(q, dtype=float), rcond=None)
        return C

    @cached_property
    def _derivative_maps(self) -> tuple[Array, Array]:
        """Maps from the control points to those of the first (K - 1, K) and second
        (K - 2, K) derivatives, per unit of s: a clamped B-spline of degree p with knots t has
        the derivative of degree p - 1 with knots t[1:-1] and control points
        ``p (c_{i+1} - c_i) / (t_{i+p+1} - t_{i+1})``."""

        def step(K: int, p: int, t: Array) -> Array:
            D = np.zeros((K - 1, K))
            for i in range(K - 1):
                h = p / (t[i + p + 1] - t[i + 1])
                D[i, i], D[i, i + 1] = -h, h
            return D

        D1 = step(self.K, DEGREE, self.knots)
        D2 = step(self.K - 1, DEGREE - 1, self.knots[1:-1]) @ D1
        return D1, D2

    def velocity_control_points(self, coefficients: ArrayLike) -> Array:
        """(K - 1, n) control points of qd(t) [rad/s]; by the convex-hull property
        ``max_t |qd_j(t)| <= max_i |V_ij|`` (equality at the ends)."""
        return self._derivative_maps[0] @ self._check(coefficients) / self.duration

    def acceleration_control_points(self, coefficients: ArrayLike) -> Array:
        """(K - 2, n) control points of qdd(t) [rad/s^2], bounding it the same way."""
        return self._derivative_maps[1] @ self._check(coefficients) / self.duration**2

    def monomial_coefficients(self, coefficients: ArrayLike) -> Array:
        """(6, n) the paper's eq.-5 coefficients ``(a, b, c, d, e, f)`` per joint, with
        ``q(t) = a t^5 + b t^4 + c t^3 + d t^2 + e t + f`` and t in seconds. Quintic only."""
        if self.kind != "quintic":
            raise ValueError("monomial coefficients exist for the quintic basis only")
        C = self._check(coefficients)
        # Bernstein to power basis in s: c_p = sum_{k<=p} b_k C(5,k) C(5-k,p-k) (-1)^(p-k).
        P = np.zeros((DEGREE + 1, DEGREE + 1))
        for p in range(DEGREE + 1):
            for k in range(p + 1):
                P[p, k] = comb(DEGREE, k) * comb(DEGREE - k, p - k) * (-1) ** (p - k)
        powers = P @ C  # coefficient of s^p, p = 0..5
        scale = self.duration ** -np.arange(DEGREE + 1)
        return (powers * scale[:, None])[::-1]

    def _check(self, coefficients: ArrayLike) -> Array:
        C = np.asarray(coefficients, dtype=float)
        if C.ndim != 2 or C.shape[0] != self.K:
            raise ValueError(f"coefficients must have shape ({self.K}, n), got {C.shape}")
        return C

    def describe(self) -> str:
        if self.kind == "quintic":
            return "quintic (one degree-5 polynomial per joint)"
        return f"bspline (degree 5, {self.K} control points per joint)"
