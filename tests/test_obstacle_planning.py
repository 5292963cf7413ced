"""The obstacle scenarios: planned motions keep every link clear of every obstacle on a grid
ten times denser than the samples, checked with shapely (segment distances) and MuJoCo
(contacts); planning without avoidance collides, and says where.

Tolerance: shapely's segment-polygon distance minus the link radius must be at least the
margin less 1e-12 m (its round-off); MuJoCo must report no arm-obstacle contact at all.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from support import ROOT

from planner import joint_positions, load_scenario, plan
from validate.contacts import contact_scan
from validate.scene import Scene


def dense_motion(scenario, result):
    opts = scenario.options
    t = np.linspace(0.0, scenario.duration, 10 * (opts.samples - 1) + 1)
    q, _, _ = result.trajectory.evaluate(t)
    return t, q


def shapely_clearance(scenario, q):
    P = joint_positions(scenario.arm, q)
    segs = shapely.linestrings(np.stack([P[:, :-1], P[:, 1:]], axis=2).reshape(-1, 2, 2))
    polys = [shapely.Polygon(o.vertices) for o in scenario.obstacles]
    d = np.stack([shapely.distance(segs, p) for p in polys], axis=1)
    inside = np.stack([shapely.intersects(segs, p) for p in polys], axis=1)
    return np.where(inside, -np.inf, d).min(axis=1) - scenario.arm.link_radius


@pytest.fixture(scope="module", params=["paper_p2p_obstacles", "shelf_pocket", "cluttered_reach"])
def avoided(request):
    scenario = load_scenario(ROOT / "scenarios" / f"{request.param}.toml")
    return scenario, plan(scenario)


def test_avoiding_plans_succeed_collision_free(avoided):
    scenario, result = avoided
    assert result.success, result.message
    assert result.check("collisions").measured == 0
    assert result.check("clearance").passed
    t, q = dense_motion(scenario, result)
    assert shapely_clearance(scenario, q).min() >= scenario.options.margin - 1e-12
    scene = Scene.build(scenario.arm, scenario.obstacles)
    assert contact_scan(scene, q, t) == []


def test_the_straight_motion_would_have_hit(avoided):
    """Each obstacle scenario is a real test of avoidance: the minimum-jerk motion to the
    winning goal configuration collides."""
    scenario, result = avoided
    from planner.motion.profiles import minimum_jerk

    _, q = minimum_jerk(scenario.task.q_start, result.trajectory.q[-1], scenario.duration, 201)
    assert shapely_clearance(scenario, q).min() < 0


def test_no_avoidance_plan_collides_and_says_where():
    scenario = load_scenario(ROOT / "scenarios" / "paper_p2p_no_avoidance.toml")
    result = plan(scenario)
    assert result.success  # obstacles were ignored on purpose
    assert any("obstacles ignored while planning" in n and "link" in n for n in result.notes)
    t, q = dense_motion(scenario, result)
    assert shapely_clearance(scenario, q).min() < 0
    contacts = contact_scan(Scene.build(scenario.arm, scenario.obstacles), q, t)
    assert contacts and {c.obstacle for c in contacts} == {0}
    assert max(c.depth for c in contacts) > 1e-4


def test_more_ik_seeds_never_lose_a_branchs_clear_solution():
    """Each elbow branch is represented by its nearest solution clear of the obstacles
    (judged by shapely here), so asking for more branches (more seeds) never leaves fewer
    clear ones; shelf_pocket plans with 4, 8 and 16 starts (with a branch's nearest solution
    taken first and filtered afterwards, 16 seeds found no clear one)."""
    from dataclasses import replace

    from planner.model.ik import ik_branches

    scenario = load_scenario(ROOT / "scenarios" / "shelf_pocket.toml")
    task, margin = scenario.task, scenario.options.margin

    def clear(q):
        return bool(shapely_clearance(scenario, q[None, :])[0] >= margin)

    found = [
        ik_branches(scenario.arm, task.goal, task.q_start, k, task.goal_angle, keep=clear)
        for k in (2, 4, 8, 16, 32)
    ]
    sizes = [len(f) for f in found]
    assert sizes[0] >= 1 and sizes == sorted(sizes), sizes
    assert all(clear(q) for f in found for q in f)
    for starts in (4, 8, 16):
        result = plan(replace(scenario, options=replace(scenario.options, starts=starts)))
        assert result.success, (starts, result.message)
