"""Inverse kinematics of the tip: Levenberg-Marquardt from many seeds at once, and one solution
per elbow branch of a target (the redundant arm's distinct ways to reach it).

Used for the planner's initial guesses and for checking that a goal is reachable.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from .arm import PlanarArm
from .kinematics import tip_angle, tip_jacobian, tip_position

__all__ = ["branch_signature", "ik_branches", "solve_ik", "solve_ik_batch"]

Array = NDArray[np.float64]


def _clip(arm: PlanarArm, q: Array) -> Array:
    lo, hi = arm.limits.q_min, arm.limits.q_max
    if lo is not None:
        q = np.maximum(q, lo)
    if hi is not None:
        q = np.minimum(q, hi)
    return q


def solve_ik_batch(
    arm: PlanarArm,
    target: Array,
    seeds: Array,
    angle: float | None = None,
    max_iterations: int = 60,
) -> tuple[Array, NDArray[np.bool_]]:
    """Inverse kinematics from many seeds at once: joint angles (S, n) [rad] putting the tip
    at ``target`` (2,) [m] (and the last link at ``angle`` [rad] if given), each found by
    Levenberg-Marquardt from its seed (S, n), so near it, within the joint position limits;
    and which seeds converged (tip error <= 1e-12 of the reach)."""
    q = _clip(arm, np.array(seeds, dtype=float, ndmin=2))
    S = len(q)
    scale = arm.reach
    target = np.asarray(target, dtype=float)

    def residual(x: Array) -> Array:
        e = target - tip_position(arm, x)
        if angle is not None:
            e = np.concatenate([e, ((angle - tip_angle(arm, x)) * scale)[:, None]], axis=1)
        return e

    e = residual(q)
    err = np.linalg.norm(e, axis=1)
    # Levenberg-Marquardt per seed: damping lam [m^2] shrinks after a step that reduces the
    # error and grows after one that does not.
    lam = np.full(S, 1e-2 * scale**2)
    active = np.ones(S, dtype=bool)
    eye = np.eye(e.shape[1])
    for _ in range(max_iterations):
        active &= (err > 1e-12 * scale) & (lam < 1e6 * scale**2)
        if not active.any():
            break
        idx = np.flatnonzero(active)
        J = tip_jacobian(arm, q[idx])
        if angle is not None:
            J = np.concatenate([J, np.full((len(idx), 1, arm.n), scale)], axis=1)
        JJt = J @ J.swapaxes(1, 2) + lam[idx, None, None] * eye
        y = np.linalg.solve(JJt, e[idx][..., None])
        q_new = _clip(arm, q[idx] + (J.swapaxes(1, 2) @ y)[..., 0])
        e_new = residual(q_new)
        err_new = np.linalg.norm(e_new, axis=1)
        better = err_new < err[idx]
        good = idx[better]
        q[good], e[good], err[good] = q_new[better], e_new[better], err_new[better]
        lam[good] = np.maximum(lam[good] / 3.0, 1e-12 * scale**2)
        lam[idx[~better]] *= 4.0
    return q, err <= 1e-12 * scale


def solve_ik(
    arm: PlanarArm, target: Array, seed: Array, angle: float | None = None
) -> Array | None:
    """:func:`solve_ik_batch` from one seed (n,): the solution, or None."""
    q, ok = solve_ik_batch(arm, target, np.asarray(seed, dtype=float)[None], angle)
    return q[0] if ok[0] else None


def _nearest_turn(arm: PlanarArm, q: Array, ref: Array) -> Array:
    """q with each joint shifted by whole turns towards ``ref`` where the limits allow."""
    shifted = q - 2 * np.pi * np.round((q - ref) / (2 * np.pi))
    lo = arm.limits.q_min if arm.limits.q_min is not None else np.full(arm.n, -np.inf)
    hi = arm.limits.q_max if arm.limits.q_max is not None else np.full(arm.n, np.inf)
    ok = (shifted >= lo) & (shifted <= hi)
    return np.where(ok, shifted, q)


def ik_branches(
    arm: PlanarArm,
    target: Array,
    q_ref: Array,
    count: int,
    angle: float | None = None,
    keep: Callable[[Array], bool] | None = None,
) -> list[Array]:
    """IK solutions for ``target``, one per elbow branch, nearest to ``q_ref`` first; at
    most ``count``; with ``keep``, only solutions it accepts (clear of obstacles, say): each
    branch is then represented by its nearest accepted solution, so that more seeds never
    lose a branch's admissible one behind an inadmissible one nearer ``q_ref``.

    A branch is the sign pattern of ``sin(q_2), ..., sin(q_n)``: solutions with the same
    pattern are joined by self-motion without passing a straight elbow, and rest-to-rest
    plans from them usually reach the same optimum; different patterns are different
    local optima. Within a branch the solution nearest ``q_ref`` is kept.

    Seeds: ``q_ref``; ``q_ref`` with one joint's sign flipped (the elbow branches); then
    deterministic pseudo-random configurations. The mirror image of every solution about the
    line from the base through the target is a solution too and is added."""
    q_ref = np.asarray(q_ref, dtype=float)
    n = arm.n
    theta = float(np.arctan2(target[1] - arm.base[1], target[0] - arm.base[0]))
    seeds = [q_ref]
    for j in range(1, n):
        flipped = q_ref.copy()
        flipped[j] = -flipped[j]
        seeds.append(flipped)
    rng = np.random.default_rng(12345)
    seeds.extend(rng.uniform(-np.pi, np.pi, (max(6, count + 2), n)))
    q, ok = solve_ik_batch(arm, target, np.array(seeds), angle)
    solutions = list(q[ok])
    if angle is None and solutions:
        # Reflecting every link about the line from the base through the target keeps the
        # tip on the target: phi' = 2 theta - phi, so q' = (2 theta - q_1, -q_2, ...).
        mirrors = -np.array(solutions)
        mirrors[:, 0] = 2 * theta - np.array(solutions)[:, 0]
        qm, okm = solve_ik_batch(arm, target, mirrors)
        solutions.extend(qm[okm])
    found = [_nearest_turn(arm, q, q_ref) for q in solutions]
    if keep is not None:
        found = [f for f in found if keep(f)]
    found.sort(key=lambda f: float(np.linalg.norm(f - q_ref)))
    branches: dict[tuple[bool, ...], Array] = {}
    for f in found:
        branches.setdefault(branch_signature(f), f)
    return list(branches.values())[:count]


def branch_signature(q: Array) -> tuple[bool, ...]:
    """The elbow branch of a configuration: whether each of ``sin(q_2), ..., sin(q_n)`` is
    positive."""
    return tuple(bool(x) for x in np.sin(np.asarray(q)[1:]) > 0)
