"""Obstacles: validation on load, collisions of the start or goal detected before solving,
the clearance block's Jacobian, and the certified check between samples."""

from __future__ import annotations

import numpy as np
import pytest
from support import central_jacobian, one_sided_jacobians, toml_dumps

from planner import (
    PlanarArm,
    PlannerOptions,
    PointToPointTask,
    ScenarioError,
    TrajectoryBasis,
    parse_scenario,
)
from planner.motion.profiles import minimum_jerk
from planner.nlp.build import build_problem
from planner.world.certify import certify_clearance
from planner.world.obstacles import ObstacleSet, make_obstacle

BASE = {
    "duration": 2.0,
    "arm": {"lengths": [0.4, 0.3, 0.2], "masses": [1.0, 2.0, 1.0], "link_radius": 0.02},
    "task": {"type": "point_to_point", "q_start": [-0.5, 1.0, 0.8], "goal": [0.3, 0.6]},
    "obstacles": [{"name": "box", "vertices": [[0.6, 0.25], [0.8, 0.25], [0.8, 0.4], [0.6, 0.4]]}],
}


def with_obstacle(vertices, **task):
    d = {**BASE, "obstacles": [{"vertices": vertices}], "task": {**BASE["task"], **task}}
    return toml_dumps(d)


def test_base_scenario_is_clear():
    assert parse_scenario(toml_dumps(BASE)).obstacles[0].name == "box"


@pytest.mark.parametrize(
    ("vertices", "message"),
    [
        ([[0.6, 0.0], [0.7, 0.0]], "obstacles[0].vertices must have at least 3 points, got 2"),
        ([[0.6, 0.0], [0.7, 0.0], [0.8, 0.0]], "obstacles[0] has zero area"),
        ([[0.6, 0.0], [0.7, 0.1], [0.6, 0.1], [0.7, 0.0]], "obstacles[0] is not a simple polygon"),
        ([[0.6, 0.0], [0.6, 0.0], [0.7, 0.1]], "obstacles[0].vertices[0] and [1] are the same"),
        ([[0.6, 0.0], [float("nan"), 0.0], [0.7, 0.1]], "obstacles[0].vertices[1] must be finite"),
        ([[0.6, 0.0, 1.0], [0.7, 0.0, 1.0], [0.7, 0.1, 1.0]], "must be a list of [x, y] points"),
    ],
)
def test_bad_obstacles_name_the_key(vertices, message):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(with_obstacle(vertices))
    assert message in str(info.value)


def test_unknown_obstacle_key():
    d = {**BASE, "obstacles": [{"vertices": [[0.6, 0], [0.7, 0], [0.7, 0.1]], "hight": 1}]}
    with pytest.raises(ScenarioError, match=r"unknown key 'hight' in \[obstacles\[0\]\]"):
        parse_scenario(toml_dumps(d))


def test_start_goal_and_path_in_collision_are_refused_before_solving():
    # The start configuration's second link runs through this box.
    on_link = [[0.45, -0.15], [0.55, -0.15], [0.55, -0.05], [0.45, -0.05]]
    with pytest.raises(ScenarioError, match=r"task.q_start puts link 2 inside obstacles\[0\] by"):
        parse_scenario(with_obstacle(on_link))
    around_goal = [[0.25, 0.55], [0.35, 0.55], [0.35, 0.65], [0.25, 0.65]]
    with pytest.raises(ScenarioError, match=r"task.goal \(0.3, 0.6\) m is inside obstacles\[0\]"):
        parse_scenario(with_obstacle(around_goal))
    near_goal = [[0.31, 0.55], [0.4, 0.55], [0.4, 0.65], [0.31, 0.65]]
    with pytest.raises(
        ScenarioError,
        match=r"0.01 m from obstacles\[0\], less than the link radius plus planner.margin, 0.02 m",
    ):
        parse_scenario(with_obstacle(near_goal))
    d = {
        **BASE,
        "task": {"type": "path", "path": {"type": "line", "start": [0.5, 0.3], "end": [0.5, -0.3]}},
        "obstacles": [{"vertices": [[0.45, -0.05], [0.55, -0.05], [0.55, 0.05]]}],
    }
    with pytest.raises(ScenarioError, match=r"task.path passes through obstacles\[0\] at"):
        parse_scenario(toml_dumps(d))
    # Planning that ignores obstacles accepts all of these.
    ignore = {**BASE, "obstacles": [{"vertices": on_link}], "planner": {"avoid_obstacles": False}}
    assert parse_scenario(toml_dumps(ignore)).obstacles


def test_clearance_block_gradient_matches_central_differences():
    arm = PlanarArm([0.4, 0.3, 0.2], [1.0, 2.0, 1.0], link_radius=0.02)
    obstacles = ObstacleSet(
        [
            make_obstacle([[0.45, 0.1], [0.6, 0.1], [0.6, 0.5], [0.45, 0.5]], "box"),
            make_obstacle(
                [[0.0, 0.55], [0.3, 0.55], [0.3, 0.75], [0.2, 0.75], [0.2, 0.65], [0.0, 0.65]],
                "ledge",
            ),
        ]
    )
    task = PointToPointTask(q_start=[-0.5, 1.0, 0.8], goal=[0.3, 0.45])
    prob = build_problem(arm, task, PlannerOptions(samples=21), 2.0, obstacles=obstacles)
    block = next(c for c in prob.constraints if c.name == "clearance")
    assert len(block.rows.node) == 20 * 3  # (M - 1) intervals x n links
    t, q = minimum_jerk(task.q_start, [0.9, 0.6, 0.4], 2.0)
    z = prob.maps.z_of(prob.layout.basis.fit(t, q).reshape(-1))
    z = z + np.random.default_rng(3).normal(scale=0.02, size=prob.nz)
    values, J = block.evaluate(prob.evaluate(z))
    # Rows beyond the influence distance are constant by construction: only the rows near
    # an obstacle are checked, and there must be enough of them to mean something.
    active = values < (block.cutoff - block.required) / block.scale
    assert active.sum() >= 10

    def rows(x):
        return block.evaluate(prob.evaluate(x))[0][active]

    H = 1e-6
    top = max(1.0, float(np.abs(J).max()))
    fd = central_jacobian(rows, z, H)
    fwd, bwd = one_sided_jacobians(rows, z, H)
    # Central differences: error ~ H^2 |f'''| + 1e-16 / H. A row whose nearest pair switches
    # within H has one-sided differences that disagree by O(1): a kink, not an error.
    kink = np.abs(fwd - bwd).max(axis=1) > 1e-4 * top
    bad = (np.abs(J[active] - fd).max(axis=1) > 1e-6 * top) & ~kink
    assert not bad.any(), f"{int(bad.sum())} of {int(active.sum())} active rows disagree"
    assert kink.sum() <= 2


def test_sweep_catches_a_thin_obstacle_between_grid_points():
    """A sliver 1 mm thick that the link crosses between two dense times: the exact test at
    the grid points misses it, the certification does not."""
    arm = PlanarArm([0.5], [1.0], link_radius=0.0)
    basis = TrajectoryBasis.quintic(1.0)
    t, q = minimum_jerk([0.0], [1.0], 1.0)
    C = basis.fit(t, q)
    grid = np.linspace(0.0, 1.0, 11)
    qg, _, _ = basis.evaluate(C, grid)
    # Put the sliver along the ray at an angle between two grid configurations.
    mid = 0.5 * (qg[5, 0] + qg[6, 0])
    u, nrm = np.array([np.cos(mid), np.sin(mid)]), np.array([-np.sin(mid), np.cos(mid)])
    sliver = [
        0.2 * u - 5e-4 * nrm,
        0.4 * u - 5e-4 * nrm,
        0.4 * u + 5e-4 * nrm,
        0.2 * u + 5e-4 * nrm,
    ]
    obstacles = ObstacleSet([make_obstacle(sliver, "sliver")])
    assert not obstacles.crossings(arm, qg).any()  # the grid alone sees nothing
    sweep = certify_clearance(obstacles, arm, basis, C, grid, required=0.0)
    assert sweep.minimum < 0
    assert sweep.crossings and grid[5] < sweep.crossings[0] < grid[6]
    # Far from it the certification passes with few extra evaluations.
    far = ObstacleSet([make_obstacle([[-1, -1], [-0.9, -1], [-0.9, -0.9]], "far")])
    clear = certify_clearance(far, arm, basis, C, grid, required=0.0)
    assert clear.minimum > 0 and not clear.crossings and clear.evaluations == len(grid)
