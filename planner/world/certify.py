"""The clearance of a whole motion, certified between the times where it is evaluated.

Over an interval [t_a, t_b] of length h, each link lies within ``dev = h^2 / 8 * Abar`` of the
segment interpolated linearly between its two end positions, where Abar bounds the
acceleration of any point of the link (``sum_{k <= i} l_k (|phiddot_k| + phidot_k^2)``, from
the B-spline's exact velocity and acceleration bounds, :func:`link_acceleration_bounds`);
and the interpolated segment stays in the convex hull of the end positions
(:mod:`.hull`). So the interval's clearance is at least the hull's clearance minus dev.
Intervals where that falls short are bisected (dev shrinks fourfold) until it does not, a
real shortfall is found at an evaluated time, or ``max_depth`` halvings. Every evaluated
configuration is also put through the exact ray-casting test.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..model.arm import PlanarArm
from ..motion.basis import TrajectoryBasis
from .obstacles import ObstacleSet

__all__ = ["CertifiedClearance", "certify_clearance", "link_acceleration_bounds"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CertifiedClearance:
    """The clearance of a whole motion, certified between the evaluated times.

    Attributes:
        minimum: the least clearance [m] of any link from any obstacle over the motion: a
            lower bound between evaluated times from the links' acceleration bounds, exact
            at them.
        time, link, obstacle: where the least evaluated clearance is.
        crossings: times [s] at which the exact test finds a link segment meeting an
            obstacle polygon (dense grid and refined points).
        low: times [s] of local minima where the clearance falls below the requirement.
        evaluations: configurations evaluated (dense grid plus bisection).
    """

    minimum: float
    time: float
    link: int
    obstacle: int
    crossings: tuple[float, ...]
    low: tuple[float, ...]
    evaluations: int


def link_acceleration_bounds(arm: PlanarArm, basis: TrajectoryBasis, coefficients: Array) -> Array:
    """(n,) a bound [m/s^2] on the acceleration of any point of each link over the whole
    motion, from the B-spline's velocity and acceleration control points (convex hull)."""
    V = np.abs(basis.velocity_control_points(coefficients)).max(axis=0)  # (n,)
    A = np.abs(basis.acceleration_control_points(coefficients)).max(axis=0)
    phid, phidd = np.cumsum(V), np.cumsum(A)  # bounds on |phidot_k|, |phiddot_k|
    return np.cumsum(arm.lengths * (phidd + phid**2))


class _Probe:
    """The clearance at evaluated times, kept for the summary."""

    def __init__(
        self,
        obstacles: ObstacleSet,
        arm: PlanarArm,
        basis: TrajectoryBasis,
        coefficients: Array,
        required: float,
    ) -> None:
        self.obstacles, self.arm, self.required = obstacles, arm, required
        self.basis, self.coefficients = basis, coefficients
        self.times: list[Array] = []
        self.clearances: list[Array] = []
        self.crossings: list[float] = []

    def at(self, t: Array, q: Array | None = None) -> tuple[Array, NDArray[np.bool_]]:
        """(q, whether each configuration keeps the requirement) at times ``t``."""
        if q is None:
            q, _, _ = self.basis.evaluate(self.coefficients, t)
        c = self.obstacles.clearance(self.arm, q)  # (len(t), n, O)
        self.times.append(t)
        self.clearances.append(c)
        self.crossings.extend(t[self.obstacles.crossings(self.arm, q).any(axis=(1, 2))])
        return q, c.min(axis=(1, 2)) >= self.required

    def summary(self, low_bound: float) -> CertifiedClearance:
        all_t = np.concatenate(self.times)
        all_c = np.concatenate(self.clearances)  # (E, n, O)
        flat = all_c.reshape(len(all_t), -1)
        e = int(np.argmin(flat.min(axis=1)))
        j, k = np.unravel_index(int(np.argmin(flat[e])), all_c.shape[1:])
        minimum = min(low_bound, float(all_c.min()))
        order = np.argsort(all_t)
        per_t = all_c.min(axis=(1, 2))[order]
        ts = all_t[order]
        short = per_t < self.required
        left = np.r_[np.inf, per_t[:-1]]
        right = np.r_[per_t[1:], np.inf]
        lows = list(ts[short & (per_t <= left) & (per_t <= right)][:12])
        if minimum < self.required and not lows:
            lows = [float(ts[int(np.argmin(per_t))])]
        return CertifiedClearance(
            minimum,
            float(all_t[e]),
            int(j),
            int(k),
            tuple(sorted(float(x) for x in self.crossings)),
            tuple(float(x) for x in lows),
            len(all_t),
        )


def certify_clearance(
    obstacles: ObstacleSet,
    arm: PlanarArm,
    basis: TrajectoryBasis,
    coefficients: Array,
    times: Array,
    required: float,
    max_depth: int = 30,
) -> CertifiedClearance:
    """Certify that the clearance stays >= ``required`` [m] over the whole motion with
    coefficients (K, n), starting from the evaluated ``times`` [s] (module docstring)."""
    accel = link_acceleration_bounds(arm, basis, coefficients)
    probe = _Probe(obstacles, arm, basis, coefficients, required)
    t = np.asarray(times, dtype=float)
    q, ok = probe.at(t, basis.evaluate(coefficients, t)[0])
    ta, tb, qa, qb = t[:-1], t[1:], q[:-1], q[1:]
    oka, okb = ok[:-1], ok[1:]
    low_bound = np.inf  # least certified bound over intervals whose ends both pass
    for _ in range(max_depth):
        live = oka & okb
        ta, tb, qa, qb = ta[live], tb[live], qa[live], qb[live]
        if not len(ta):
            break
        dev = (tb - ta)[:, None] ** 2 / 8 * accel
        # Hulls farther than this from every obstacle certify whatever their distance.
        cut = required + float(dev.max()) + 0.01 * arm.reach
        bound = obstacles.hull_clearance(arm, qa, qb, cut) - dev
        bad = np.any(bound < required, axis=1)
        if (~bad).any():
            low_bound = min(low_bound, float(bound[~bad].min()))
        if not bad.any():
            break
        # Halve the intervals that fall short: left halves [t_a, t_m], then right halves.
        ta, tb, qa, qb = ta[bad], tb[bad], qa[bad], qb[bad]
        tm = 0.5 * (ta + tb)
        qm, okm = probe.at(tm)
        yes = np.ones(len(tm), dtype=bool)
        ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
        qa, qb = np.concatenate([qa, qm]), np.concatenate([qm, qb])
        oka, okb = np.concatenate([yes, okm]), np.concatenate([okm, yes])
    else:
        live = oka & okb
        if live.any():
            bound = (
                obstacles.hull_clearance(arm, qa[live], qb[live])
                - (tb[live] - ta[live])[:, None] ** 2 / 8 * accel
            )
            low_bound = min(low_bound, float(bound.min()))
    return probe.summary(low_bound)
