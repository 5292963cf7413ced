"""One attempt: the problem solved by a backend from one initial guess, with the outcome
judged by the planner's own residuals (not by the backend's status)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import PlanError
from ..nlp.constraints.base import Violation
from ..nlp.curvature import lagrangian_hessian
from ..nlp.layout import VariableMap
from ..nlp.problem import TrajectoryProblem
from .backends import Backend, BackendResult, Monitor, NlpFunctions, SolverSettings
from .precondition import preconditioner

__all__ = ["Attempt", "solve_attempt"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Attempt:
    """The outcome of one solve.

    Attributes:
        x: (nx,) the final variables. objective: J there [objective units].
        iterations, evaluations: the backend's iterations and the problem's evaluations.
        status, message: how the backend ended (see :class:`~.backends.BackendResult`).
        wall_time: [s]. violations: the worst violation of every constraint block.
        max_violation: the largest scaled violation (0 when feasible).
        stopped: why the monitor stopped the solve, if it did.
        backend: the backend's name.
    """

    x: Array
    objective: float
    iterations: int
    evaluations: int
    status: str
    message: str
    wall_time: float
    violations: tuple[Violation, ...]
    max_violation: float
    stopped: str = ""
    backend: str = ""

    def feasible(self, tolerance: float) -> bool:
        return bool(self.max_violation <= tolerance)

    def worst(self) -> Violation:
        return max(self.violations, key=lambda v: v.scaled)


def solve_attempt(
    problem: TrajectoryProblem,
    x0: Array,
    *,
    base: VariableMap,
    backend: Backend,
    settings: SolverSettings,
    precondition: bool = True,
    monitor: Monitor | None = None,
) -> Attempt:
    """Solve ``problem`` from ``x0`` (nx,) with ``backend``; ``base`` are the problem's
    orthonormal maps. The problem is left using the (possibly rescaled) maps of this solve,
    so ``monitor`` and the caller see the same variables as the backend."""
    t0 = time.perf_counter()
    problem.use_maps(base)
    z0 = base.z_of(x0)
    if precondition and problem.nz:
        R = preconditioner(problem, problem.evaluate(z0))
        problem.use_maps(base.rescaled(R))
        y0 = np.linalg.solve(R, z0)
    else:
        y0 = z0
    evaluations0 = problem.evaluations
    res = _run_backend(problem, y0, backend, settings, monitor)
    ev = problem.evaluate(res.z)
    violations = tuple(problem.violations(ev))
    worst = max((v.scaled for v in violations), default=0.0)
    J = problem.objective_at(ev)[0]
    if not np.isfinite(J):
        worst = np.inf
    return Attempt(
        x=ev.x.copy(),
        objective=float(J),
        iterations=res.iterations,
        evaluations=problem.evaluations - evaluations0,
        status=res.status,
        message=res.message,
        wall_time=time.perf_counter() - t0,
        violations=violations,
        max_violation=float(worst),
        stopped=res.stopped,
        backend=backend.name,
    )


def _run_backend(
    problem: TrajectoryProblem,
    y0: Array,
    backend: Backend,
    settings: SolverSettings,
    monitor: Monitor | None,
) -> BackendResult:
    """The backend's solve from ``y0``, or y0 itself when there is nothing to optimise."""
    if problem.nz == 0:
        return BackendResult(
            y0, "converged", 0, "nothing to optimise: the motion is fully determined"
        )
    n_eq = len(problem.equalities(y0)[0])
    if n_eq > problem.nz:
        raise PlanError(
            f"the plan has {n_eq} equality constraints but only {problem.nz} free variables"
        )
    nlp = NlpFunctions(
        problem.nz,
        problem.objective,
        problem.equalities,
        problem.inequalities,
        lagrangian_hessian(problem),
    )
    return backend.solve(nlp, y0, settings, monitor)
