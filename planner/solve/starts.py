"""Multi-start bookkeeping: stopping a start early when it cannot win, and picking the
winner among the attempts."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..nlp.problem import TrajectoryProblem
from .attempt import Attempt
from .backends import Monitor

__all__ = ["DOMINATED", "SAME_PLAN", "pick_best", "race_monitor"]

#: A start is abandoned when its iterate comes within this distance [rad, in the basis
#: coefficients] of a plan already found without beating it by 0.1% ...
SAME_PLAN = 5e-2
#: ... or when, nearly feasible (scaled violation below 1e-3), its objective exceeds the best
#: plan's by this factor (local optima of different branches differ by orders of magnitude).
DOMINATED = 10.0


def race_monitor(
    problem: TrajectoryProblem, attempts: Sequence[Attempt], tol: float
) -> Monitor | None:
    """A monitor stopping a start that is converging to a plan already found among
    ``attempts`` or that is clearly worse than the best so far (None before any attempt)."""
    if not attempts:
        return None
    done = [(k, a) for k, a in enumerate(attempts) if a.feasible(tol) and not a.stopped]
    best = min((a.objective for _, a in done), default=np.inf)

    def monitor(z: np.ndarray, iteration: int) -> str | None:
        ev = problem.evaluate(z)
        J = problem.objective_at(ev)[0]
        for k, a in done:
            if np.max(np.abs(ev.x - a.x)) < SAME_PLAN and J >= a.objective * (1 - 1e-3):
                return f"stopped: converging to the plan of start {k + 1}"
        if J > DOMINATED * best and problem.scaled_violation(ev) < 1e-3:
            return f"stopped: objective {J:.3g} is over {DOMINATED:g}x the best ({best:.3g})"
        return None

    return monitor


def pick_best(attempts: Sequence[Attempt], tol: float) -> int:
    """The index of the best feasible attempt (objectives equal to 1e-9 relative count as
    ties, won by the earlier start), else of the least infeasible; stopped attempts only if
    nothing else exists."""
    feasible = [i for i, a in enumerate(attempts) if a.feasible(tol) and not a.stopped]
    if not feasible:
        finished = [i for i, a in enumerate(attempts) if not a.stopped]
        finished = finished or list(range(len(attempts)))
        return min(finished, key=lambda i: attempts[i].max_violation)
    best = min(attempts[i].objective for i in feasible)
    return next(i for i in feasible if attempts[i].objective <= best + 1e-9 * abs(best))
