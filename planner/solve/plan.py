"""``plan(scenario)``: guesses, multi-start solve, dense re-check and refinement, result.

1. Initial guesses (:mod:`.guesses`): one per IK branch of the goal (or per start
   configuration of a path), nearest the start first, at most ``options.starts``.
2. Each guess is solved by the backend (:mod:`.attempt`, :mod:`.backends`); a start that is
   converging to a plan already found, or clearly worse, is stopped early (:mod:`.starts`);
   the best feasible plan wins (the least infeasible when none is feasible).
3. The winner is re-checked on a grid ``dense_factor`` times denser than the samples
   (:mod:`.recheck`); where a constraint fails between samples the problem is refined there
   and solved again (:mod:`.refine`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..check import Check
from ..model.dynamics import inverse_dynamics
from ..model.kinematics import tip_position
from ..motion.basis import TrajectoryBasis
from ..motion.trajectory import Trajectory
from ..nlp.build import make_basis
from ..nlp.problem import TrajectoryProblem
from ..spec.scenario import Scenario
from ..version import __version__
from .attempt import Attempt, solve_attempt
from .backends import Backend, SolverSettings
from .choice import SolverChoice, choose_solver, requested_backend
from .guesses import Guess, initial_guesses, scenario_problem
from .recheck import dense_times
from .refine import Refinement, refine
from .reporting import reporting_monitor
from .result import PlanResult, StartReport
from .starts import pick_best, race_monitor
from .threads import one_blas_thread

__all__ = ["plan"]

Array = NDArray[np.float64]
Progress = Callable[[str], None]


def plan(scenario: Scenario, progress: Progress | None = None) -> PlanResult:
    """Plan ``scenario``: the best feasible trajectory over every initial guess.

    Args:
        scenario: the problem.
        progress: called with a short line as each start and refinement finishes, and
            during every solve at most every 0.1 s (iteration, objective, worst violation).
            The backend is ``scenario.options.solver`` (:mod:`.choice`).

    Returns:
        A :class:`PlanResult`; ``success`` is False when no feasible plan was found (the
        message names the violated constraint and by how much).

    Raises:
        PlanError: when no attempt can be made (no initial guess exists, or the named
            solver's library is not installed).
    """
    backend = requested_backend(scenario.options.solver)
    if backend is not None:
        backend.load()  # before BLAS is held, so that the backend's own BLAS is held too
    with one_blas_thread():
        return _plan(scenario, progress)


def _plan(scenario: Scenario, progress: Progress | None) -> PlanResult:
    t0 = time.perf_counter()
    say = progress or (lambda _msg: None)
    opts = scenario.options
    settings = SolverSettings(opts.tolerance, opts.max_iterations)
    guesses = initial_guesses(scenario)
    starts = _solve_starts(scenario, guesses, settings, say, progress)
    backend = starts.solver.backend()
    k = pick_best(starts.attempts, opts.feasibility_tolerance)
    scale = starts.attempts[0].objective if starts.attempts[0].objective > 0 else 1.0
    refined = refine(scenario, starts.problem, starts.attempts[k], scale, backend, settings, say)
    return _result(scenario, starts.labels[k], starts, refined, time.perf_counter() - t0)


@dataclass(frozen=True)
class _Starts:
    """Every start solved on one problem."""

    problem: TrajectoryProblem
    solver: SolverChoice
    attempts: list[Attempt]
    labels: list[str]
    reports: list[StartReport]


def _solve_starts(
    scenario: Scenario,
    guesses: Sequence[Guess],
    settings: SolverSettings,
    say: Progress,
    progress: Progress | None,
) -> _Starts:
    """Solve from every guess in turn, each start raced against those before it; a guess
    whose initial objective is over :data:`SKIP_START` times the lowest initial objective
    is not solved (local optima of different branches differ by orders of magnitude, and
    such a start has never won)."""
    opts = scenario.options
    problem = scenario_problem(scenario)
    solver = choose_solver(opts.solver, problem)
    say(f"solver: {solver.name} ({solver.reason})")
    backend: Backend = solver.backend()
    base = problem.maps
    x0s = [problem.layout.basis.fit(g.t, g.q).reshape(-1) for g in guesses]
    J0s = [problem.objective_at(problem.evaluate(base.z_of(x)))[0] for x in x0s]
    # The objective is scaled by its value at the first guess, so the solver sees O(1).
    J0 = J0s[0]
    problem.objective_scale = float(J0) if np.isfinite(J0) and J0 > 0 else 1.0
    lowest = min((j for j in J0s if np.isfinite(j)), default=np.inf)
    attempts: list[Attempt] = []
    labels: list[str] = []
    reports: list[StartReport] = []
    tol = opts.feasibility_tolerance
    for i, (g, x0) in enumerate(zip(guesses, x0s, strict=True)):
        if np.isfinite(lowest) and not J0s[i] <= SKIP_START * lowest:
            note = f"skipped: its initial objective is {J0s[i] / lowest:.3g}x the lowest"
            reports.append(StartReport(g.label, float(J0s[i]), 0, 0, 0.0, False, note))
            say(f"start {i + 1}/{len(guesses)}: {note}")
            continue
        monitor = race_monitor(problem, attempts, tol)
        if progress is not None:
            monitor = reporting_monitor(problem, f"start {i + 1}/{len(guesses)}", progress, monitor)
        a = solve_attempt(
            problem, x0, base=base, backend=backend, settings=settings, monitor=monitor
        )
        attempts.append(a)
        labels.append(g.label)
        ok = a.feasible(tol) and not a.stopped
        note = a.stopped or ("" if ok else a.worst().describe())
        reports.append(
            StartReport(g.label, a.objective, a.iterations, a.evaluations, a.wall_time, ok, note)
        )
        say(
            f"start {i + 1}/{len(guesses)}: J = {a.objective:.6g}, {a.iterations} "
            f"iterations, {'feasible' if ok else 'infeasible'}"
        )
    return _Starts(problem, solver, attempts, labels, reports)


#: A guess whose initial objective exceeds the lowest initial objective by this factor is not
#: solved (see :func:`_solve_starts`).
SKIP_START = 30.0


def _message(best: Attempt, failed: list[Check], tol: float) -> str:
    """Why the plan failed (the constraint and by how much), or that all constraints hold."""
    if not best.feasible(tol):
        return best.worst().describe()
    if failed:
        return "; ".join(
            f"{c.name} exceeded by {c.measured - c.tolerance:.3g} {c.unit} between samples "
            f"({c.measured:.6g} against a tolerance of {c.tolerance:.6g}"
            f"{', ' + c.where if c.where else ''})"
            for c in failed
        )
    return "all constraints hold"


def _result(
    scenario: Scenario, winner: str, starts: _Starts, refined: Refinement, wall_time: float
) -> PlanResult:
    opts = scenario.options
    best, problem, checks = refined.attempt, refined.problem, refined.checks
    layout = problem.layout
    C = best.x.reshape(layout.K, layout.n)
    failed = [c for c in checks if not c.passed]
    success = best.feasible(opts.feasibility_tolerance) and not failed
    message = _message(best, failed, opts.feasibility_tolerance)
    notes = ()
    if scenario.obstacles and not opts.avoid_obstacles:
        notes = (_ignored_obstacles(scenario, layout.basis, C),)
    iterations = sum(a.iterations for a in starts.attempts) + refined.iterations
    evaluations = sum(a.evaluations for a in starts.attempts) + refined.evaluations
    meta = {
        "iterations": iterations,
        "start": winner,
        "refinements": refined.rounds,
        "solver": starts.solver.name,
        "armplan_version": __version__,
    }
    return PlanResult(
        success=success,
        message=message,
        trajectory=_trajectory(scenario, C, best.objective, success, message, meta),
        objective=best.objective,
        objective_name=problem.cost.name,
        unit=problem.cost.unit,
        iterations=iterations,
        evaluations=evaluations,
        wall_time=wall_time,
        start=winner,
        starts=tuple(starts.reports),
        residuals=best.violations,
        checks=tuple(checks),
        refinements=refined.rounds,
        nodes=layout.M,
        counts=problem.counts(),
        notes=notes,
        solver=starts.solver.name,
        solver_reason=starts.solver.reason,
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
