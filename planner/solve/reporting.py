"""Progress from inside a solve: a monitor that reports the iteration, the objective and the
worst violation, rate-limited because each report costs an evaluation."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from ..nlp.problem import TrajectoryProblem
from .backends import Monitor

__all__ = ["REPORT_EVERY", "reporting_monitor"]

Array = NDArray[np.float64]

#: Least time between two iteration reports [s] (each costs an evaluation).
REPORT_EVERY = 0.1


def reporting_monitor(
    problem: TrajectoryProblem, label: str, say: Callable[[str], None], then: Monitor | None
) -> Monitor:
    """A monitor that reports the iteration, objective and worst violation (at most every
    :data:`REPORT_EVERY` seconds), then defers to ``then``."""
    last = [time.perf_counter()]

    def monitor(z: Array, iteration: int) -> str | None:
        now = time.perf_counter()
        if now - last[0] >= REPORT_EVERY:
            last[0] = now
            ev = problem.evaluate(z)
            J = problem.objective_at(ev)[0]
            worst = problem.scaled_violation(ev)
            say(f"{label}: iteration {iteration}, J = {J:.6g}, worst violation {worst:.2g}")
        return then(z, iteration) if then is not None else None

    return monitor
