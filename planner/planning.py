"""``plan(scenario)``: guesses, multi-start SLSQP, dense re-check and refinement, result.

1. Initial guesses (:mod:`planner.initial`): one per IK branch of the goal (or per start
   configuration of a path), nearest the start first, at most ``options.starts``.
2. Each guess is solved by SLSQP (:mod:`planner.solver`); the best feasible plan wins (the
   least infeasible when none is feasible).
3. The winner is re-checked on a grid ``dense_factor`` times denser than the samples
   (:mod:`planner.checks`). Where a constraint fails between samples, those times become
   extra constraint nodes and the problem is solved again from the current plan, up to
   ``options.refinements`` times.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from functools import lru_cache
from importlib.metadata import PackageNotFoundError, version

import numpy as np
from numpy.typing import NDArray

from .basis import TrajectoryBasis
from .checks import Check, dense_times, plan_checks
from .dynamics import inverse_dynamics
from .errors import PlanError
from .formulation import build_problem, make_basis
from .initial import Guess, detours, ik_branches, minimum_jerk, track_path
from .kinematics import tip_position
from .obstacles import ObstacleSet
from .problem import Layout, Point, TrajectoryProblem
from .result import PlanResult, StartReport
from .scenario_model import Scenario
from .solver import Monitor, SolveRun, scaled_violation, solve
from .task import PathTask, PointToPointTask
from .trajectory import Trajectory

__all__ = ["initial_guesses", "plan"]

Array = NDArray[np.float64]
Progress = Callable[[str], None]


@lru_cache(maxsize=1)
def _version() -> str:
    try:
        return version("armplan")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "unknown"


def _avoiding(scenario: Scenario) -> ObstacleSet | None:
    """The obstacles to plan around, or None (none, or ``avoid_obstacles`` is false)."""
    if scenario.obstacles and scenario.options.avoid_obstacles:
        return scenario.obstacle_set
    return None


def initial_guesses(scenario: Scenario) -> list[Guess]:
    """The initial joint motions the planner starts from (see module docstring). With
    obstacles, goal configurations in collision are dropped and motions that would hit an
    obstacle are replaced by detours through sampled via points."""
    arm, task, T = scenario.arm, scenario.task, scenario.duration
    count = scenario.options.starts
    obstacles = _avoiding(scenario)
    required = scenario.options.margin  # clearance beyond the link radius [m]

    def free(q: Array) -> bool:
        return obstacles is None or bool(obstacles.clearance(arm, q).min() >= required)

    def motions(q0: Array, q1: Array, label: str, k: int) -> list[Guess]:
        if obstacles is None:
            t, q = minimum_jerk(q0, q1, T)
            return [Guess(label, t, q)]
        return [
            Guess(label + note, t, q)
            for t, q, _, note in detours(arm, obstacles, q0, q1, T, required, k)
        ]

    guesses: list[Guess] = []
    if isinstance(task, PointToPointTask):
        if task.q_goal is not None:
            return motions(task.q_start, task.q_goal, "minimum jerk to q_goal", count)
        branches = ik_branches(arm, task.goal, task.q_start, 2 * count, task.goal_angle)
        branches = [b for b in branches if free(b)][:count]
        if not branches:
            raise PlanError(
                "no inverse-kinematics solution reaches task.goal within the joint limits"
                + (" and clear of the obstacles" if obstacles is not None else "")
            )
        per_branch = max(1, count // len(branches))
        for i, qg in enumerate(branches):
            guesses += motions(
                task.q_start, qg, f"IK branch {i + 1}, q(T) = {_vec(qg)} rad", per_branch
            )
        return guesses[: max(count, len(branches))]
    assert isinstance(task, PathTask)
    path = task.path
    if task.q_start is not None:
        starts = [task.q_start]
    else:
        starts = [s for s in ik_branches(arm, path.start, np.zeros(arm.n), 2 * count) if free(s)][
            :count
        ]
        if not starts:
            raise PlanError(
                "no inverse-kinematics solution puts the tip on the path's start"
                + (" clear of the obstacles" if obstacles is not None else "")
            )
    for q0 in starts:
        tracked = track_path(arm, path, q0, T)
        label = f"path tracked from q(0) = {_vec(q0)} rad"
        if tracked is None:
            # IK lost the path (a singularity or a limit): fall back to a straight motion
            # to the end; the solver pulls it onto the path.
            ends = ik_branches(arm, path.end, q0, 1)
            if not ends:
                continue
            t, q = minimum_jerk(q0, ends[0], T)
            label = f"minimum jerk from q(0) = {_vec(q0)} rad (tracking failed)"
        else:
            t, q = tracked
        guesses.append(Guess(label, t, q))
    if not guesses:
        raise PlanError("no initial guess reaches the path's end")
    return guesses


def _initial_x(problem: TrajectoryProblem, guess: Guess) -> Array:
    return problem.layout.basis.fit(guess.t, guess.q).reshape(-1)


#: A start is abandoned when its iterate comes within this distance [rad, in the basis
#: coefficients] of a plan already found without beating it by 0.1% ...
SAME_PLAN = 5e-2
#: ... or when, nearly feasible (scaled violation below 1e-3), its objective exceeds the best
#: plan's by this factor (local optima of different branches differ by orders of magnitude).
DOMINATED = 10.0


def _race(runs: Sequence[SolveRun], tol: float) -> Monitor:
    """A monitor stopping a start that is converging to a plan already found or that is
    clearly worse than the best so far."""
    done = [(k, r) for k, r in enumerate(runs) if r.feasible(tol) and not r.stopped]
    best = min((r.objective for _, r in done), default=np.inf)

    def monitor(point: Point, iteration: int) -> str | None:
        J = point.objective[0]
        for k, r in done:
            if np.max(np.abs(point.x - r.x)) < SAME_PLAN and J >= r.objective * (1 - 1e-3):
                return f"stopped: converging to the plan of start {k + 1}"
        if J > DOMINATED * best and scaled_violation(point) < 1e-3:
            return f"stopped: objective {J:.3g} is over {DOMINATED:g}x the best ({best:.3g})"
        return None

    return monitor


def _pick(runs: Sequence[SolveRun], tol: float) -> int:
    """The best feasible run (objectives equal to 1e-9 relative count as ties, won by the
    earlier start), else the least infeasible; stopped runs only if nothing else exists."""
    feasible = [i for i, r in enumerate(runs) if r.feasible(tol) and not r.stopped]
    if not feasible:
        finished = [i for i, r in enumerate(runs) if not r.stopped] or list(range(len(runs)))
        return min(finished, key=lambda i: runs[i].max_violation)
    best = min(runs[i].objective for i in feasible)
    return next(i for i in feasible if runs[i].objective <= best + 1e-9 * abs(best))


def plan(scenario: Scenario, progress: Progress | None = None) -> PlanResult:
    """Plan ``scenario``: the best feasible trajectory over every initial guess.

    Args:
        scenario: the problem.
        progress: called with a short line as each start and refinement finishes.

    Returns:
        A :class:`PlanResult`; ``success`` is False when no feasible plan was found (the
        message names the violated constraint and by how much).

    Raises:
        PlanError: when no attempt can be made (no initial guess exists).
    """
    t0 = time.perf_counter()
    arm, task, opts, T = scenario.arm, scenario.task, scenario.options, scenario.duration
    say = progress or (lambda _msg: None)
    guesses = initial_guesses(scenario)
    obstacles = _avoiding(scenario)
    problem = build_problem(arm, task, opts, T, obstacles=obstacles)
    base = problem.maps
    x0s = [_initial_x(problem, g) for g in guesses]
    J0 = problem.point(base.z_of(x0s[0])).objective[0]
    problem.objective_scale = float(J0) if np.isfinite(J0) and J0 > 0 else 1.0
    runs: list[SolveRun] = []
    reports: list[StartReport] = []
    for i, (g, x0) in enumerate(zip(guesses, x0s, strict=True)):
        monitor = _race(runs, opts.feasibility_tolerance) if runs else None
        run = solve(
            problem,
            x0,
            base=base,
            ftol=opts.tolerance,
            maxiter=opts.max_iterations,
            monitor=monitor,
        )
        runs.append(run)
        ok = run.feasible(opts.feasibility_tolerance) and not run.stopped
        reports.append(
            StartReport(
                g.label,
                run.objective,
                run.iterations,
                run.evaluations,
                run.wall_time,
                ok,
                run.stopped or ("" if ok else run.worst().describe()),
            )
        )
        say(
            f"start {i + 1}/{len(guesses)}: J = {run.objective:.6g}, {run.iterations} "
            f"iterations, {'feasible' if ok else 'infeasible'}"
        )
    k = _pick(runs, opts.feasibility_tolerance)
    best, winner = runs[k], guesses[k].label
    iterations = sum(r.iterations for r in runs)
    evaluations = sum(r.evaluations for r in runs)

    def dense(x: Array, lay: Layout) -> list[Check]:
        return plan_checks(scenario, lay.basis, x.reshape(lay.K, lay.n))

    layout = problem.layout
    checks = dense(best.x, layout)
    extra: set[float] = set()
    rounds = 0
    while rounds < opts.refinements and best.feasible(opts.feasibility_tolerance):
        # A violation between samples usually sits on a stretch where the constraint is
        # active (a link sliding along an obstacle, the tip along the corridor's edge): add
        # the dense points around each worst point, not the point alone.
        step = scenario.duration / (opts.dense_factor * (opts.samples - 1))
        around = step * np.arange(-5, 6)
        new_times = {
            float(x)
            for c in checks
            if not c.passed
            for t in c.times
            for x in np.clip(t + around, 0.0, T)
        } - extra
        if not new_times:
            break
        extra |= new_times
        rounds += 1
        problem = build_problem(arm, task, opts, T, extra_times=sorted(extra), obstacles=obstacles)
        problem.objective_scale = runs[0].objective if runs[0].objective > 0 else 1.0
        x0 = best.x
        layout = problem.layout
        run = solve(
            problem, x0, base=problem.maps, ftol=opts.tolerance, maxiter=opts.max_iterations
        )
        iterations += run.iterations
        evaluations += run.evaluations
        best = run
        checks = dense(best.x, layout)
        say(f"refinement {rounds}: {len(extra)} check points added, J = {run.objective:.6g}")

    C = best.x.reshape(layout.K, layout.n)
    feasible = best.feasible(opts.feasibility_tolerance)
    failed = [c for c in checks if not c.passed]
    if not feasible:
        message = best.worst().describe()
    elif failed:
        message = "; ".join(
            f"{c.name} exceeded by {c.measured - c.tolerance:.3g} {c.unit} between samples "
            f"({c.measured:.6g} against a tolerance of {c.tolerance:.6g}"
            f"{', ' + c.where if c.where else ''})"
            for c in failed
        )
    else:
        message = "all constraints hold"
    success = feasible and not failed
    notes = ()
    if scenario.obstacles and not opts.avoid_obstacles:
        notes = (_ignored_obstacles(scenario, layout.basis, C),)
    trajectory = _trajectory(
        scenario,
        C,
        best.objective,
        success,
        message,
        {
            "iterations": iterations,
            "start": winner,
            "refinements": rounds,
            "armplan_version": _version(),
        },
    )
    return PlanResult(
        success=success,
        message=message,
        trajectory=trajectory,
        objective=best.objective,
        objective_name=problem.objective.name,
        unit=problem.objective.unit,
        iterations=iterations,
        evaluations=evaluations,
        wall_time=time.perf_counter() - t0,
        start=winner,
        starts=tuple(reports),
        residuals=best.violations,
        checks=tuple(checks),
        refinements=rounds,
        nodes=layout.M,
        counts=problem.counts(),
        notes=notes,
    )


def _ignored_obstacles(scenario: Scenario, basis: TrajectoryBasis, C: Array) -> str:
    """What the plan does with the obstacles it was told to ignore."""
    obstacles = scenario.obstacle_set
    opts = scenario.options
    t = dense_times(scenario.duration, opts.samples, opts.dense_factor)
    q, _, _ = basis.evaluate(C, t)
    hits = obstacles.crossings(scenario.arm, q).any(axis=(1, 2))
    contacts = obstacles.contacts(scenario.arm, q, t)
    head = "obstacles ignored while planning (planner.avoid_obstacles = false): "
    if not contacts:
        return head + "the motion happens to keep clear of them"
    worst = max(contacts, key=lambda c: c.depth)
    times = sorted({c.time for c in contacts})
    return (
        head + f"the links overlap them at {len(times)} of {len(t)} dense times "
        f"({int(hits.sum())} with a segment crossing), from t = {times[0]:.4g} s to "
        f"{times[-1]:.4g} s, deepest {worst.describe(obstacles.obstacles)}"
    )


def _trajectory(
    scenario: Scenario, C: Array, J: float, success: bool, message: str, meta: dict[str, object]
) -> Trajectory:
    opts, T, arm = scenario.options, scenario.duration, scenario.arm
    basis = make_basis(opts, T)
    t = np.linspace(0.0, T, opts.samples)
    q, qd, qdd = basis.evaluate(C, t)
    return Trajectory(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        tau=inverse_dynamics(arm, q, qd, qdd),
        tip=tip_position(arm, q),
        basis=basis.kind,
        duration=T,
        coefficients=C,
        objective=opts.objective,
        objective_value=J,
        success=success,
        message=message,
        scenario_text=scenario.source,
        meta=meta,
    )


def _vec(v: Array) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in v) + ")"
