"""The joint-space search used for initial guesses in clutter."""

from __future__ import annotations

import itertools

import numpy as np

from planner import PlanarArm
from planner.motion.profiles import along_path
from planner.solve.rrt import connect
from planner.world.obstacles import ObstacleSet, make_obstacle


def test_connect_finds_a_clear_path_around_a_wall():
    """A two-link arm swinging from below a wall to above it: the straight joint motion
    hits the wall, the search goes round it, and every edge keeps the clearance."""
    arm = PlanarArm([0.5, 0.4], [1.0, 1.0], link_radius=0.02)
    wall = ObstacleSet(
        [make_obstacle([[0.55, -0.05], [1.2, -0.05], [1.2, 0.05], [0.55, 0.05]], "wall")]
    )
    q0, q1 = np.array([-0.6, 0.3]), np.array([0.6, -0.3])
    s = np.linspace(0, 1, 200)[:, None]
    assert wall.clearance(arm, q0 + s * (q1 - q0)).min() < 0  # the straight way collides
    path = connect(arm, wall, q0, q1, required=0.01)
    assert path is not None
    np.testing.assert_array_equal(path[0], q0)
    np.testing.assert_array_equal(path[-1], q1)
    dense = np.concatenate([a + s * (b - a) for a, b in itertools.pairwise(path)])
    assert wall.clearance(arm, dense).min() >= 0.01
    again = connect(arm, wall, q0, q1, required=0.01)
    np.testing.assert_array_equal(again, path)  # deterministic
    t, q = along_path(path, 2.0, 41)
    np.testing.assert_allclose(q[[0, -1]], path[[0, -1]], rtol=0, atol=1e-12)
    assert np.all(np.diff(t) > 0)


def test_connect_refuses_blocked_ends():
    arm = PlanarArm([0.5, 0.4], [1.0, 1.0])
    box = ObstacleSet([make_obstacle([[0.3, -0.1], [0.6, -0.1], [0.6, 0.1], [0.3, 0.1]], "b")])
    assert connect(arm, box, np.array([0.0, 0.0]), np.array([1.0, 0.5]), 0.0) is None
