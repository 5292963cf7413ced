"""Contacts and distances in MuJoCo along a trajectory, per link and obstacle.

Contacts are reported as the planner's :class:`planner.world.obstacles.Contact` (time, link,
obstacle, depth), so MuJoCo's and the planner's can be compared directly."""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from planner.world.obstacles import Contact

from .scene import Scene

__all__ = ["MujocoContact", "contact_scan", "geom_distances"]

#: The contact type, under the name validation first gave it.
MujocoContact = Contact


def contact_scan(scene: Scene, q: ArrayLike, times: ArrayLike) -> list[Contact]:
    """Every arm-obstacle contact at configurations q (N, n) at ``times`` (N,) [s], from
    ``mj_collision`` after ``mj_kinematics`` (one contact per link and obstacle per time,
    the deepest)."""
    m, d = scene.model, scene.data
    link_of = {int(g): i for i, g in enumerate(scene.link_geoms)}
    obstacle_of = {
        int(g): int(o) for g, o in zip(scene.piece_geoms, scene.piece_obstacle, strict=True)
    }
    out = []
    for t, qi in zip(np.asarray(times, dtype=float), np.asarray(q, dtype=float), strict=True):
        d.qpos[:] = qi
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        deepest: dict[tuple[int, int], float] = {}
        for c in d.contact[: d.ncon]:
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in obstacle_of:
                g1, g2 = g2, g1
            if g1 in link_of and g2 in obstacle_of:
                key = (link_of[g1], obstacle_of[g2])
                deepest[key] = max(deepest.get(key, -np.inf), -float(c.dist))
        out.extend(Contact(float(t), i, k, depth) for (i, k), depth in sorted(deepest.items()))
    return out


def geom_distances(scene: Scene, q: ArrayLike, radius: float) -> NDArray[np.float64]:
    """(N, n, O) MuJoCo's ``mj_geomDistance`` between each link capsule and each obstacle
    (the least over its prisms) plus the capsule's ``radius`` minus nothing: the signed
    distance of the link's segment from the obstacle minus ``radius`` [m], directly
    comparable with the planner's clearance when ``radius`` is the arm's link radius."""
    m, d = scene.model, scene.data
    Q = np.asarray(q, dtype=float)
    n, count = len(scene.link_geoms), int(scene.piece_obstacle.max(initial=-1)) + 1
    out = np.full((len(Q), n, count), np.inf)
    capsule = float(m.geom_size[scene.link_geoms[0], 0])
    far = 10.0 * float(np.max(m.geom_rbound)) + 1.0
    for k, qi in enumerate(Q):
        d.qpos[:] = qi
        mujoco.mj_kinematics(m, d)
        for i, g in enumerate(scene.link_geoms):
            for p, o in zip(scene.piece_geoms, scene.piece_obstacle, strict=True):
                dist = mujoco.mj_geomDistance(m, d, int(g), int(p), far, None)
                out[k, i, o] = min(out[k, i, o], dist + capsule - radius)
    return out
