"""How plan() behaves beyond finding an optimum: it refuses what cannot be attempted (every
PlanError), solves the energy objective and tip-angle goals end to end, refines between
samples until the dense re-check passes, preconditions its variables, stops starts that
cannot win, and reports progress."""

from __future__ import annotations

import numpy as np
import pytest

from planner import (
    JointLimits,
    LinePath,
    PathTask,
    PlanarArm,
    PlanError,
    PlannerOptions,
    PointToPointTask,
    Scenario,
    plan,
    tip_angle,
    tip_position,
)
from planner.nlp.build import build_problem
from planner.solve.backends import SolverSettings, get_backend
from planner.solve.guesses import initial_guesses
from planner.solve.precondition import preconditioner
from planner.world.obstacles import make_obstacle
from validate import validate

B1_ARM = PlanarArm([0.4, 0.4, 0.4], [1.0, 2.0, 1.0], limits=JointLimits(qdd_max=[3.0, 3.0, 3.0]))
B1_TASK = PointToPointTask(q_start=[-0.5, 1.0, 0.8], goal=[0.5, 0.6])


def b1(**options) -> Scenario:
    return Scenario("B1", 2.0, B1_ARM, B1_TASK, PlannerOptions(**options))


# -- what cannot be attempted ----------------------------------------------------------


def test_a_goal_outside_the_joint_limits_is_refused():
    arm = PlanarArm(
        [0.5, 0.5], [1.0, 1.0], limits=JointLimits(q_min=[-0.2, -0.2], q_max=[0.2, 0.2])
    )
    task = PointToPointTask(q_start=[0.0, 0.0], goal=[0.0, 0.9])
    message = r"no inverse-kinematics solution reaches task\.goal within the joint limits$"
    with pytest.raises(PlanError, match=message):
        plan(Scenario("limits", 1.0, arm, task))


def test_a_goal_reached_only_through_obstacles_is_refused():
    """Both elbows of the 2R arm reaching (0, 0.9) sit at (+-0.218, 0.45): a post on each
    leaves the goal and the start clear but no configuration at the goal."""
    arm = PlanarArm([0.5, 0.5], [1.0, 1.0], link_radius=0.01)
    posts = [
        make_obstacle([[x - 0.03, 0.42], [x + 0.03, 0.42], [x + 0.03, 0.48], [x - 0.03, 0.48]])
        for x in (-0.218, 0.218)
    ]
    task = PointToPointTask(q_start=[-0.3, 0.2], goal=[0.0, 0.9])
    scenario = Scenario("posts", 1.0, arm, task, obstacles=tuple(posts))
    with pytest.raises(PlanError, match="within the joint limits and clear of the obstacles"):
        plan(scenario)


def test_a_path_start_outside_the_joint_limits_is_refused():
    arm = PlanarArm([0.5, 0.5], [1.0, 1.0], limits=JointLimits(q_min=[1.0, 0.1], q_max=[2.0, 0.3]))
    task = PathTask(LinePath([0.7, 0.0], [0.6, 0.3]))
    with pytest.raises(PlanError, match="puts the tip on the path's start"):
        plan(Scenario("path", 1.0, arm, task))


def test_a_path_end_outside_the_joint_limits_is_refused():
    """The start is inside the limits, the path's end only outside them: IK tracking is
    lost on the way and no configuration reaches the end."""
    limits = JointLimits(q_min=[-0.2, 0.5], q_max=[0.4, 1.5])
    arm = PlanarArm([0.5, 0.5], [1.0, 1.0], limits=limits)
    q0 = np.array([0.0, 1.0])
    task = PathTask(LinePath(tip_position(arm, q0), [-0.6, 0.3]), q_start=q0)
    with pytest.raises(PlanError, match="no initial guess reaches the path's end"):
        plan(Scenario("path-end", 1.0, arm, task))


def test_more_equalities_than_free_variables_is_refused():
    """A 2R quintic at rest with zero end accelerations and a tip angle keeps one free
    coefficient, but the tip goal is two equations."""
    arm = PlanarArm([0.5, 0.5], [1.0, 1.0])
    q_goal = np.array([0.3, 0.9])
    task = PointToPointTask(
        q_start=[0.0, 0.5], goal=tip_position(arm, q_goal), goal_angle=float(q_goal.sum())
    )
    with pytest.raises(PlanError, match="2 equality constraints but only 1 free variables"):
        plan(Scenario("overdetermined", 1.0, arm, task, PlannerOptions(rest_acceleration=True)))


# -- objectives and goals end to end ---------------------------------------------------


def test_energy_objective_with_a_tip_angle_goal_end_to_end():
    arm = PlanarArm([0.4, 0.35, 0.25], [2.0, 1.5, 0.8], link_radius=0.02)
    task = PointToPointTask(q_start=[-0.4, 1.1, 0.6], goal=[0.45, 0.5], goal_angle=2.0 + 2 * np.pi)
    scenario = Scenario("energy-angle", 2.0, arm, task, PlannerOptions(objective="energy"))
    result = plan(scenario)
    assert result.success, result.message
    assert result.unit == "J" and result.objective > 0
    q_end = result.trajectory.q[-1]
    # The goal angle is met modulo whole turns, on the turn nearest the start's tip angle.
    assert abs(tip_angle(arm, q_end) - 2.0) < 1e-9
    assert np.linalg.norm(tip_position(arm, q_end) - task.goal) < 1e-8 * arm.reach
    report = validate(scenario, result.trajectory)
    assert report.passed, [c.describe() for c in report.failed]
    # The energy objective is a smooth |qd tau|: less mechanical work in absolute value than
    # the power-optimal plan of the same task needs.
    power = plan(Scenario("power-angle", 2.0, arm, task))
    assert report.energy["plan_abs_work"] <= validate(scenario, power.trajectory).energy[
        "plan_abs_work"
    ] * (1 + 1e-6)


# -- refinement --------------------------------------------------------------------------


def test_refinement_adds_nodes_and_fixes_a_violation_between_samples():
    """B1 on a B-spline of 8 control points and only 9 samples: the acceleration bound holds
    at the samples but not between them; the dense re-check finds it, refinement adds nodes
    there, and the final plan holds everywhere. Without refinement the same plan fails,
    naming the constraint."""
    coarse = dict(basis="bspline", control_points=8, samples=9, starts=1)
    without = plan(b1(refinements=0, **coarse))
    assert not without.success
    assert "limits.qdd exceeded by" in without.message and "between samples" in without.message
    refined = plan(b1(**coarse))
    assert refined.success, refined.message
    assert refined.refinements >= 1 and refined.nodes > 9
    assert refined.check("limits.qdd").passed


# -- the preconditioner -------------------------------------------------------------------


def test_the_preconditioner_whitens_the_gauss_newton_hessian():
    scenario = b1()
    problem = build_problem(B1_ARM, B1_TASK, scenario.options, 2.0)
    guess = initial_guesses(scenario)[0]
    ev = problem.evaluate(problem.maps.z_of(problem.layout.basis.fit(guess.t, guess.q).ravel()))
    problem.objective_scale = problem.objective_at(ev)[0]
    floor = 1e-4
    R = preconditioner(problem, ev, floor)
    H = problem.gauss_newton(ev) / problem.objective_scale
    lam = np.linalg.eigvalsh(H)
    white = np.linalg.eigvalsh(R.T @ H @ R)
    # Eigenvalues above the floor become 1; those below it rise to lam / (floor lam_max).
    expected = np.sort(np.minimum(lam / (floor * lam[-1]), 1.0))
    np.testing.assert_allclose(white, expected, rtol=1e-8, atol=1e-10)


def test_preconditioning_changes_the_iterations_not_the_optimum():
    from planner.solve.attempt import solve_attempt

    scenario = b1()
    problem = build_problem(B1_ARM, B1_TASK, scenario.options, 2.0)
    guess = initial_guesses(scenario)[0]
    x0 = problem.layout.basis.fit(guess.t, guess.q).ravel()
    problem.objective_scale = problem.objective_at(problem.evaluate(problem.maps.z_of(x0)))[0]
    base = problem.maps
    settings = SolverSettings(1e-12, 300)
    runs = {
        p: solve_attempt(
            problem, x0, base=base, backend=get_backend("slsqp"), settings=settings, precondition=p
        )
        for p in (True, False)
    }
    assert runs[True].feasible(1e-8) and runs[False].feasible(1e-8)
    assert abs(runs[True].objective / runs[False].objective - 1) < 1e-6
    assert runs[True].iterations < runs[False].iterations


# -- starts and progress -----------------------------------------------------------------


def test_starts_that_cannot_win_are_skipped_or_stopped_early(monkeypatch):
    """B1's four elbow branches: the first wins and the second converges to its plan and is
    stopped; the third and fourth start 36x and 98x above the best initial objective and
    are not solved at all. Solving every start, the fourth is stopped as over ten times
    worse than the best plan instead."""
    lines: list[str] = []
    result = plan(b1(), progress=lines.append)
    assert result.success
    notes = [s.worst for s in result.starts]
    assert len(result.starts) == 4 and result.starts[0].feasible and not notes[0]
    assert "converging to the plan of start 1" in notes[1]
    assert all(n.startswith("skipped: its initial objective is") for n in notes[2:])
    assert [s.iterations for s in result.starts[2:]] == [0, 0]
    # A line as each start ends, in order (and maybe lines from inside a solve before it).
    ends = [line for line in lines if line.endswith(("feasible", "infeasible", "lowest"))]
    assert [line.split(":")[0] for line in ends] == [f"start {k}/4" for k in range(1, 5)]
    assert lines[0].startswith("solver: slsqp (auto,")
    starts = [int(line.split("/")[0].split()[-1]) for line in lines if line.startswith("start")]
    assert starts == sorted(starts)
    monkeypatch.setattr("planner.solve.plan.SKIP_START", float("inf"))
    every = plan(b1())
    assert every.objective == result.objective
    assert any("over 10x the best" in s.worst for s in every.starts)
