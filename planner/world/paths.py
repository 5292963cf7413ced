"""Task-space paths for the tip: a line, a polyline or a circular arc in the arm's plane.

Every path is parameterised by arc length ``sigma`` in ``[0, L]`` [m] from its start:
:meth:`TipPath.point` gives ``gamma(sigma)`` (..., 2) [m], :meth:`TipPath.tangent` its derivative
(a unit vector), :meth:`TipPath.curvature` the second derivative [1/m] (zero on straight
pieces), and :meth:`TipPath.nearest` the nearest point of the path to given points with the
derivative of its arc length (exact; the planner's path constraints and the independent
checks both use it).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ScenarioError
from ..ranges import check_range

__all__ = ["ArcPath", "LinePath", "PolylinePath", "TipPath"]

Array = NDArray[np.float64]


class TipPath(ABC):
    """A planar curve parameterised by arc length."""

    @property
    @abstractmethod
    def length(self) -> float:
        """L [m]."""

    @abstractmethod
    def point(self, sigma: ArrayLike) -> Array:
        """(..., 2) gamma(sigma) [m]; sigma is clipped to [0, L]."""

    @abstractmethod
    def tangent(self, sigma: ArrayLike) -> Array:
        """(..., 2) d gamma / d sigma, a unit vector."""

    @abstractmethod
    def curvature(self, sigma: ArrayLike) -> Array:
        """(..., 2) d^2 gamma / d sigma^2 [1/m]."""

    @abstractmethod
    def nearest(self, points: ArrayLike) -> tuple[Array, Array, Array]:
        """For each of ``points`` (..., 2) [m], the nearest point of the path: its arc
        length sigma (...) [m], the point itself (..., 2) [m], and
        ``d sigma / d point`` (..., 2) (zero where the nearest point is a corner or an end,
        which then does not move with the point)."""

    def project(self, points: ArrayLike) -> tuple[Array, Array]:
        """(sigma, distance), each (...), of the path point nearest to each of ``points``
        (..., 2) [m]."""
        sigma, foot, _ = self.nearest(points)
        return sigma, np.linalg.norm(np.asarray(points, dtype=float) - foot, axis=-1)

    @property
    def start(self) -> Array:
        return self.point(0.0)

    @property
    def end(self) -> Array:
        return self.point(self.length)

    def samples(self, count: int) -> Array:
        """(count, 2) points evenly spaced in arc length, both ends included."""
        return self.point(np.linspace(0.0, self.length, count))

    @abstractmethod
    def describe(self) -> str:
        """One line for summaries."""

    @abstractmethod
    def as_dict(self) -> dict[str, object]:
        """The path as scenario keys."""


@dataclass(frozen=True, eq=False)
class PolylinePath(TipPath):
    """Straight segments through ``points`` (V, 2) [m], V >= 2, no zero-length segment."""

    points: Array
    _cum: Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[0] < 2 or pts.shape[1] != 2:
            raise ValueError("a polyline needs at least two [x, y] points")
        for i, p in enumerate(pts):
            for c in range(2):
                check_range("task.path.points[]", p[c], ScenarioError, f"task.path.points[{i}]")
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(seg <= 0):
            raise ValueError("a polyline's consecutive points must differ")
        pts.flags.writeable = False
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        check_range("task.path.length", float(cum[-1]), ScenarioError)
        cum.flags.writeable = False
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "_cum", cum)

    @property
    def length(self) -> float:
        return float(self._cum[-1])

    def _locate(self, sigma: ArrayLike) -> tuple[Array, Array]:
        s = np.clip(np.asarray(sigma, dtype=float), 0.0, self.length)
        i = np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, len(self.points) - 2)
        return i, s - self._cum[i]

    def _directions(self) -> Array:
        d = np.diff(self.points, axis=0)
        return d / np.linalg.norm(d, axis=1)[:, None]

    def point(self, sigma: ArrayLike) -> Array:
        i, r = self._locate(sigma)
        return self.points[i] + r[..., None] * self._directions()[i]

    def tangent(self, sigma: ArrayLike) -> Array:
        i, _ = self._locate(sigma)
        return self._directions()[i]

    def curvature(self, sigma: ArrayLike) -> Array:
        return np.zeros((*np.shape(sigma), 2))

    def nearest(self, points: ArrayLike) -> tuple[Array, Array, Array]:
        p = np.asarray(points, dtype=float)
        a, b = self.points[:-1], self.points[1:]  # (S, 2)
        d = b - a
        seg = np.diff(self._cum)
        u = np.sum((p[..., None, :] - a) * d, axis=-1) / (seg * seg)  # (..., S)
        inside = (u > 0.0) & (u < 1.0)
        u = np.clip(u, 0.0, 1.0)
        foot = a + u[..., None] * d  # (..., S, 2)
        dist2 = np.sum((p[..., None, :] - foot) ** 2, axis=-1)
        k = np.argmin(dist2, axis=-1)[..., None]  # nearest segment (first on ties)
        take = lambda x: np.take_along_axis(x, k, axis=-1)[..., 0]  # noqa: E731
        sigma = self._cum[:-1][k[..., 0]] + take(u) * seg[k[..., 0]]
        foot_k = np.stack([take(foot[..., 0]), take(foot[..., 1])], axis=-1)
        grad = np.where(take(inside)[..., None], self._directions()[k[..., 0]], 0.0)
        return sigma, foot_k, grad

    def describe(self) -> str:
        return f"polyline through {len(self.points)} points, {self.length:.4g} m"

    def as_dict(self) -> dict[str, object]:
        return {"type": "polyline", "points": self.points.tolist()}


class LinePath(PolylinePath):
    """The straight segment from ``start`` to ``end`` [m]."""

    def __init__(self, start: ArrayLike, end: ArrayLike) -> None:
        super().__init__(np.array([start, end], dtype=float))

    def describe(self) -> str:
        a, b = self.points
        return f"line ({a[0]:.4g}, {a[1]:.4g}) -> ({b[0]:.4g}, {b[1]:.4g}) m, {self.length:.4g} m"

    def as_dict(self) -> dict[str, object]:
        return {"type": "line", "start": self.points[0].tolist(), "end": self.points[1].tolist()}


@dataclass(frozen=True, eq=False)
class ArcPath(TipPath):
    """A circular arc of ``radius`` [m] about ``center`` [m] from ``start_angle`` to
    ``end_angle`` [rad] (counter-clockwise when end > start, clockwise otherwise)."""

    center: Array
    radius: float
    start_angle: float
    end_angle: float

    def __post_init__(self) -> None:
        c = np.array(self.center, dtype=float)
        if c.shape != (2,):
            raise ValueError("an arc's center must be [x, y]")
        for k in range(2):
            check_range("task.path.points[]", c[k], ScenarioError, "task.path.center")
        check_range("task.path.radius", float(self.radius), ScenarioError)
        a0, a1 = float(self.start_angle), float(self.end_angle)
        check_range("task.path.start_angle", a0, ScenarioError)
        check_range("task.path.end_angle", a1, ScenarioError)
        if a0 == a1:
            raise ScenarioError(
                f"task.path.end_angle must differ from task.path.start_angle (both {a0!r})"
            )
        if abs(a1 - a0) > 2 * np.pi:
            raise ScenarioError(
                f"task.path.end_angle must be within one turn (2 pi) of task.path.start_angle, "
                f"got {a0!r} and {a1!r}"
            )
        check_range("task.path.length", abs(a1 - a0) * float(self.radius), ScenarioError)
        c.flags.writeable = False
        object.__setattr__(self, "center", c)

    @property
    def _sign(self) -> float:
        return 1.0 if self.end_angle > self.start_angle else -1.0

    @property
    def length(self) -> float:
        return abs(self.end_angle - self.start_angle) * self.radius

    def _angle(self, sigma: ArrayLike) -> Array:
        s = np.clip(np.asarray(sigma, dtype=float), 0.0, self.length)
        return self.start_angle + self._sign * s / self.radius

    def point(self, sigma: ArrayLike) -> Array:
        a = self._angle(sigma)
        return self.center + self.radius * np.stack([np.cos(a), np.sin(a)], axis=-1)

    def tangent(self, sigma: ArrayLike) -> Array:
        a = self._angle(sigma)
        return self._sign * np.stack([-np.sin(a), np.cos(a)], axis=-1)

    def curvature(self, sigma: ArrayLike) -> Array:
        a = self._angle(sigma)
        return -np.stack([np.cos(a), np.sin(a)], axis=-1) / self.radius

    def nearest(self, points: ArrayLike) -> tuple[Array, Array, Array]:
        r = np.asarray(points, dtype=float) - self.center
        ang = np.arctan2(r[..., 1], r[..., 0])
        # Angle along the arc from its start, in the arc's direction, wrapped to [0, 2 pi).
        rel = np.mod(self._sign * (ang - self.start_angle), 2 * np.pi)
        span = abs(self.end_angle - self.start_angle)
        rho2 = np.sum(r * r, axis=-1)
        p0, p1 = self.point(0.0), self.point(self.length)
        pts = r + self.center
        d0 = np.sum((pts - p0) ** 2, axis=-1)
        d1 = np.sum((pts - p1) ** 2, axis=-1)
        on_arc = (rel < span) & (rho2 > 0)
        sigma = np.where(on_arc, rel * self.radius, np.where(d0 <= d1, 0.0, self.length))
        foot = self.point(sigma)
        # On the arc, sigma = R * angle(p - c): d sigma / dp = sign R (-r_y, r_x) / |r|^2.
        perp = np.stack([-r[..., 1], r[..., 0]], axis=-1) / np.where(rho2 > 0, rho2, 1.0)[..., None]
        grad = np.where(on_arc[..., None], self._sign * self.radius * perp, 0.0)
        return sigma, foot, grad

    def describe(self) -> str:
        return (
            f"arc about ({self.center[0]:.4g}, {self.center[1]:.4g}) m, radius "
            f"{self.radius:.4g} m, {self.start_angle:.4g} -> {self.end_angle:.4g} rad"
        )

    def as_dict(self) -> dict[str, object]:
        return {
            "type": "arc",
            "center": self.center.tolist(),
            "radius": self.radius,
            "start_angle": self.start_angle,
            "end_angle": self.end_angle,
        }
