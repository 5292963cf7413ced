"""A quick sampling search in joint space (RRT-Connect with shortcutting) for initial guesses
in clutter, where no single via point clears the obstacles.

It only has to find *a* collision-free joint path; the SQP then makes it smooth and
power-optimal. Edges are checked at a fixed joint-space resolution (the dense check after the
solve is what certifies the final plan).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..model.arm import PlanarArm
from ..world.obstacles import ObstacleSet

__all__ = ["connect"]

Array = NDArray[np.float64]


def _free(arm: PlanarArm, obstacles: ObstacleSet, q: Array, required: float) -> NDArray[np.bool_]:
    """(...,) whether each configuration (..., n) keeps ``required`` clearance."""
    return obstacles.nearest_clearance(arm, q, required).min(axis=-1) >= required


def _edge_free(
    arm: PlanarArm, obstacles: ObstacleSet, a: Array, b: Array, required: float, resolution: float
) -> bool:
    k = max(2, int(np.ceil(np.max(np.abs(b - a)) / resolution)) + 1)
    s = np.linspace(0.0, 1.0, k)[:, None]
    return bool(_free(arm, obstacles, a + s * (b - a), required).all())


def connect(
    arm: PlanarArm,
    obstacles: ObstacleSet,
    q0: Array,
    q1: Array,
    required: float,
    *,
    step: float = 0.3,
    resolution: float = 0.03,
    iterations: int = 3000,
    seed: int = 7,
) -> Array | None:
    """A collision-free joint path (k, n) from q0 to q1 keeping ``required`` clearance [m],
    or None: RRT-Connect (trees grown from both ends towards random configurations within
    the joint limits, or a turn either side of the straight motion) then random shortcuts.
    Deterministic for a given seed."""
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    if not (_free(arm, obstacles, q0, required) and _free(arm, obstacles, q1, required)):
        return None
    if _edge_free(arm, obstacles, q0, q1, required, resolution):
        return np.stack([q0, q1])
    n = arm.n
    mid = 0.5 * (q0 + q1)
    lo = np.minimum(q0, q1) - np.pi if arm.limits.q_min is None else arm.limits.q_min
    hi = np.maximum(q0, q1) + np.pi if arm.limits.q_max is None else arm.limits.q_max
    lo, hi = np.maximum(lo, mid - 2 * np.pi), np.minimum(hi, mid + 2 * np.pi)
    rng = np.random.default_rng(seed)
    trees = [_Tree(q0, iterations + 1), _Tree(q1, iterations + 1)]

    def extend(tree: _Tree, target: Array) -> int | None:
        i = tree.nearest(target)
        d = target - tree.nodes[i]
        dist = float(np.max(np.abs(d)))
        new = target if dist <= step else tree.nodes[i] + d * (step / dist)
        if not _edge_free(arm, obstacles, tree.nodes[i], new, required, resolution):
            return None
        return tree.add(new, i)

    for it in range(iterations):
        a, b = (trees[0], trees[1]) if it % 2 == 0 else (trees[1], trees[0])
        # Mostly explore; one time in ten head straight for the other tree's root.
        sample = b.nodes[0] if rng.random() < 0.1 else rng.uniform(lo, hi, n)
        j = extend(a, sample)
        if j is None:
            continue
        target = a.nodes[j]
        # Greedily connect the other tree to the new node.
        while True:
            k = extend(b, target)
            if k is None:
                break
            if np.max(np.abs(b.nodes[k] - target)) < 1e-12:
                pa, pb = a.branch(j), b.branch(k)
                path = pa[::-1] + pb if a is trees[0] else pb[::-1] + pa
                return _shortcut(arm, obstacles, np.array(path), required, resolution, rng)
    return None


class _Tree:
    """Nodes (preallocated) and parent links of one RRT tree."""

    def __init__(self, root: Array, capacity: int) -> None:
        self.nodes = np.empty((capacity * 2 + 1, len(root)))
        self.parents = np.empty(capacity * 2 + 1, dtype=np.int64)
        self.nodes[0], self.parents[0], self.size = root, -1, 1

    def nearest(self, q: Array) -> int:
        return int(np.argmin(np.max(np.abs(self.nodes[: self.size] - q), axis=1)))

    def add(self, q: Array, parent: int) -> int:
        if self.size == len(self.nodes):  # the connect phase can outgrow the estimate
            self.nodes = np.concatenate([self.nodes, np.empty_like(self.nodes)])
            self.parents = np.concatenate([self.parents, np.empty_like(self.parents)])
        self.nodes[self.size], self.parents[self.size] = q, parent
        self.size += 1
        return self.size - 1

    def branch(self, i: int) -> list[Array]:
        out = []
        while i >= 0:
            out.append(self.nodes[i].copy())
            i = int(self.parents[i])
        return out


def _shortcut(
    arm: PlanarArm,
    obstacles: ObstacleSet,
    path: Array,
    required: float,
    resolution: float,
    rng: np.random.Generator,
    tries: int = 150,
) -> Array:
    pts = list(path)
    for _ in range(tries):
        if len(pts) <= 2:
            break
        i, j = sorted(rng.choice(len(pts), 2, replace=False))
        if j - i < 2:
            continue
        if _edge_free(arm, obstacles, pts[i], pts[j], required, resolution):
            pts = pts[: i + 1] + pts[j:]
    return np.array(pts)
