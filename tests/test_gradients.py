"""Exact gradients of every objective and constraint against central differences, for both
bases and n = 2..6.

Everything is checked in the solver's own variables z (the null-space coordinates), where
the values SLSQP sees are O(1), near each task's initial guess (fixed seeds). The path and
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
from support import random_arm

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
from planner.formulation import build_problem

H = 1e-6
REL = 1e-6


def central_jacobian(f, z):
    cols = []
    for i in range(len(z)):
        e = np.zeros_like(z)
        e[i] = H
        cols.append((f(z + e) - f(z - e)) / (2 * H))
    return np.stack(cols, axis=-1)


def assert_close(analytic, numeric, what):
    scale = max(1.0, float(np.abs(analytic).max(initial=0.0)))
    err = float(np.abs(analytic - numeric).max(initial=0.0))
    assert err <= REL * scale, f"{what}: max |analytic - central| = {err:.3e} > {REL * scale:.3e}"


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
    _, g = prob.fun(z)
    assert_close(g, central_jacobian(lambda x: np.array([prob.fun(x)[0]]), z)[0], "objective")
    names = [c.name for c in prob.constraints]
    assert "limits.tau" in names and "limits.qdd" in names
    for kind, fun, jac in (
        ("eq", prob.eq_fun, prob.eq_jac),
        ("ineq", prob.ineq_fun, prob.ineq_jac),
    ):
        J = jac(z)
        assert J.shape == (len(fun(z)), prob.nz)
        assert_close(J, central_jacobian(fun, z), f"{kind} constraints")


@pytest.mark.parametrize("block", ["path.deviation", "path.heading", "goal.tip", "limits.tau"])
def test_each_block_separately(block):
    """Every block's own Jacobian, so a wrong one cannot hide behind a right neighbour."""
    rng = np.random.default_rng(7)
    task = {"path.deviation": "arc", "path.heading": "arc", "goal.tip": "tip", "limits.tau": "tip"}[
        block
    ]
    prob, z = problem_for(4, "bspline", "power", task, rng)
    c = next(c for c in prob.constraints if c.name == block)
    _values, J = c.evaluate(prob.point(z))
    numeric = central_jacobian(lambda x: c.evaluate(prob.point(x))[0], z)
    assert_close(J, numeric, block)
