"""Refinement: where the dense re-check finds a constraint failing between samples, those
times become extra constraint nodes and the problem is solved again from the current plan.

A violation between samples usually sits on a stretch where the constraint is active (a link
sliding along an obstacle, the tip along the corridor's edge), so the dense points either
side of each worst point are added with it. Not more: rows at nearly the same time are nearly
parallel, and a block of them makes the active set degenerate, which SLSQP handles badly
(with five points either side, the re-solve of a plan 2 um outside an arc's corridor
wandered to an objective a thousand times higher; with one, it converged in a few
iterations).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..check import Check
from ..nlp.problem import TrajectoryProblem
from ..spec.scenario import Scenario
from .attempt import Attempt, solve_attempt
from .backends import Backend, SolverSettings
from .guesses import scenario_problem
from .recheck import plan_checks

__all__ = ["Refinement", "dense_checks", "refine"]

Array = NDArray[np.float64]

#: Dense-grid steps either side of a failing time that become nodes with it.
AROUND = 1


@dataclass(frozen=True)
class Refinement:
    """The plan after refinement.

    Attributes:
        attempt: the last solve. problem: its problem (nodes included).
        checks: the dense re-checks of the final plan.
        rounds: rounds that added nodes. iterations, evaluations: theirs, summed.
    """

    attempt: Attempt
    problem: TrajectoryProblem
    checks: list[Check]
    rounds: int
    iterations: int
    evaluations: int


def dense_checks(scenario: Scenario, problem: TrajectoryProblem, x: Array) -> list[Check]:
    """:func:`~.recheck.plan_checks` of the variables x (nx,) of ``problem``."""
    lay = problem.layout
    return plan_checks(scenario, lay.basis, x.reshape(lay.K, lay.n))


def _failing_times(scenario: Scenario, checks: list[Check]) -> set[float]:
    """The dense-grid times around every failing check's worst points."""
    opts, T = scenario.options, scenario.duration
    step = T / (opts.dense_factor * (opts.samples - 1))
    around = step * np.arange(-AROUND, AROUND + 1)
    return {
        float(x)
        for c in checks
        if not c.passed
        for t in c.times
        for x in np.clip(t + around, 0.0, T)
    }


def refine(
    scenario: Scenario,
    problem: TrajectoryProblem,
    best: Attempt,
    objective_scale: float,
    backend: Backend,
    settings: SolverSettings,
    progress: Callable[[str], None] | None = None,
) -> Refinement:
    """Refine ``best``, the winning attempt on ``problem``, up to ``options.refinements``
    rounds, while some check fails between its nodes. A round whose solve ends infeasible at
    its nodes (the new nodes moved the optimum) is followed by a solve from where it ended,
    on the same nodes, for as long as each such solve lowers the worst violation."""
    opts = scenario.options
    tol = opts.feasibility_tolerance
    say = progress or (lambda _msg: None)
    checks = dense_checks(scenario, problem, best.x)
    extra: set[float] = set()
    rounds = iterations = evaluations = 0
    while rounds < opts.refinements:
        if best.feasible(tol):
            new_times = _failing_times(scenario, checks) - extra
            if not new_times:
                break
            extra |= new_times
            problem = scenario_problem(scenario, extra_times=sorted(extra))
            problem.objective_scale = objective_scale
            what = f"{len(extra)} check points added"
        elif rounds == 0:
            break
        else:
            what = "solved again from its infeasible end"
        rounds += 1
        before = best.max_violation
        after = solve_attempt(
            problem, best.x, base=problem.maps, backend=backend, settings=settings
        )
        iterations += after.iterations
        evaluations += after.evaluations
        if not best.feasible(tol) and not after.max_violation < before:
            break
        best = after
        checks = dense_checks(scenario, problem, best.x)
        say(f"refinement {rounds}: {what}, J = {best.objective:.6g}")
    return Refinement(best, problem, checks, rounds, iterations, evaluations)
