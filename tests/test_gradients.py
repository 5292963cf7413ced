"""Exact gradients of every objective and constraint against central differences, for both
bases and n = 2..6.

Everything is checked in the solver's own variables z (the null-space coordinates), where
the values the solver sees are O(1), near each task's initial guess (fixed seeds). The path and
clearance blocks are piecewise smooth: the squared distance to a path is only C1 where its
nearest point moves from a piece onto an end or a corner, so a random point within H of such
a switch would show an O(H) difference that is not an error; the fixed seeds keep clear of
them. Central differences of step H = 1e-6 have truncation error
~ H^2 |f'''| and round-off ~ 1e-16 |f| / H ~ 1e-10; the tolerance is REL = 1e-6 of
max(1, max |Jacobian|).
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from support import central_jacobian, random_arm

from planner import (
    ArcPath,
    JointLimits,
    LinePath,
    PathTask,
    PlannerOptions,
    PointToPointTask,
    PolylinePath,
    Scenario,
    initial_guesses,
    tip_position,
)
from planner.nlp.build import build_problem

H = 1e-6
REL = 1e-6


def assert_close(analytic, numeric, what):
    """Row by row: each row's largest error within REL of max(1, its largest entry), so a
    wrong row cannot hide among rows that are zero by construction."""
    analytic, numeric = np.atleast_2d(analytic), np.atleast_2d(numeric)
    scale = np.maximum(1.0, np.abs(analytic).max(axis=1, initial=0.0))
    err = np.abs(analytic - numeric).max(axis=1, initial=0.0)
    bad = np.flatnonzero(err > REL * scale)
    assert not len(bad), (
        f"{what}: {len(bad)} of {len(err)} rows disagree, worst row {bad[np.argmax(err[bad])]}: "
        f"max |analytic - central| = {err[bad].max():.3e}"
    )


def problem_for(n, basis, objective, task_kind, rng):
    arm = random_arm(
        rng,
        n,
        limits=JointLimits(
            q_min=np.full(n, -3.0),
            q_max=np.full(n, 3.0),
            qd_max=np.full(n, 2.0),
            qdd_max=np.full(n, 5.0),
            tau_max=np.full(n, 20.0),
        ),
    )
    q0 = rng.uniform(-1, 1, n)
    options = PlannerOptions(
        objective=objective, basis=basis, control_points=9, samples=21, energy_smoothing=0.05
    )
    tip0 = tip_position(arm, q0)
    near = [tip_position(arm, q0 + rng.uniform(-0.3, 0.3, n)) for _ in range(2)]
    if task_kind == "tip":
        task = PointToPointTask(q_start=q0, goal=near[0])
    elif task_kind == "angle":
        q1 = q0 + rng.uniform(-0.3, 0.3, n)
        task = PointToPointTask(q_start=q0, goal=tip_position(arm, q1), goal_angle=q1.sum())
    elif task_kind == "line":
        task = PathTask(LinePath(tip0, near[0]))
    elif task_kind == "polyline":
        task = PathTask(PolylinePath([tip0, near[0], near[1]]), q_start=q0)
    else:
        r = 0.05 * arm.reach
        task = PathTask(ArcPath(tip0 - [r, 0.0], r, 0.0, 1.0), q_start=q0)
    prob = build_problem(arm, task, options, duration=1.7)
    prob.objective_scale = 1.0
    # Evaluate near the initial guess (on the path for path tasks, where the nearest point
    # moves with the tip and every term of the Jacobians is exercised).
    guess = initial_guesses(Scenario("gradients", 1.7, arm, task, options))[0]
    z = prob.maps.z_of(prob.layout.basis.fit(guess.t, guess.q).reshape(-1))
    return prob, z + rng.normal(scale=0.02, size=prob.nz)


CASES = [
    (n, basis, objective, task)
    for n in (2, 3, 4, 5, 6)
    for basis, objective, task in [
        ("quintic", "power", "tip"),
        ("bspline", "energy", "angle"),
        ("quintic", "torque", "line"),
        ("bspline", "power", "polyline"),
        ("bspline", "torque", "arc"),
        ("quintic", "energy", "arc"),
    ]
]


@pytest.mark.parametrize(("n", "basis", "objective", "task"), CASES)
def test_objective_and_constraint_gradients(n, basis, objective, task):
    rng = np.random.default_rng(zlib.crc32(repr((n, basis, objective, task)).encode()))
    prob, z = problem_for(n, basis, objective, task, rng)
    _, g = prob.objective(z)
    numeric = central_jacobian(lambda x: np.array([prob.objective(x)[0]]), z, H)
    assert_close(g, numeric, "objective")
    names = [c.name for c in prob.constraints]
    assert "limits.tau" in names and "limits.qdd" in names
    for kind, block in (("eq", prob.equalities), ("ineq", prob.inequalities)):
        values, J = block(z)
        assert J.shape == (len(values), prob.nz)
        assert_close(J, central_jacobian(lambda x, block=block: block(x)[0], z, H), kind)


@pytest.mark.parametrize(
    ("block", "task"),
    [
        ("path.deviation", "arc"),
        ("path.heading", "arc"),
        ("path.deviation", "polyline"),
        ("path.heading", "polyline"),
        ("goal.tip", "tip"),
        ("limits.tau", "tip"),
    ],
)
def test_each_block_separately(block, task):
    """Every block's own Jacobian, so a wrong one cannot hide behind a right neighbour (an
    arc's rows hold the tip to the nearest point, a polyline's to each node's segment)."""
    rng = np.random.default_rng(7)
    prob, z = problem_for(4, "bspline", "power", task, rng)
    c = next(c for c in prob.constraints if c.name == block)
    _values, J = c.evaluate(prob.evaluate(z))
    numeric = central_jacobian(lambda x: c.evaluate(prob.evaluate(x))[0], z, H)
    assert_close(J, numeric, block)
