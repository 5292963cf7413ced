"""One SLSQP solve of a :class:`~planner.problem.TrajectoryProblem` from one initial guess.

Before each solve the variables are preconditioned: with H the Gauss-Newton Hessian of the
(scaled) objective at the initial guess, z is replaced by y with ``z = T y`` and
``T' H T ~ I``. SLSQP starts its quasi-Newton Hessian at the identity, so this roughly halves
the iterations; it changes nothing else (the maps are affine and the constraints exact).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import OptimizeResult, minimize

from .constraints.base import Violation
from .errors import ArmplanError
from .problem import Maps, Point, TrajectoryProblem

__all__ = ["Monitor", "SolveRun", "preconditioner", "scaled_violation", "solve"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SolveRun:
    """The outcome of one solve.

    Attributes:
        x: (nx,) the final variables. objective: J there [objective units].
        iterations, evaluations: SLSQP's counts. status, message: SLSQP's exit.
        wall_time: [s]. violations: the worst violation of every constraint block.
        max_violation: the largest scaled violation (0 when feasible).
    """

    x: Array
    objective: float
    iterations: int
    evaluations: int
    status: int
    message: str
    wall_time: float
    violations: tuple[Violation, ...]
    max_violation: float
    stopped: str = ""

    def feasible(self, tolerance: float) -> bool:
        return bool(self.max_violation <= tolerance)

    def worst(self) -> Violation:
        return max(self.violations, key=lambda v: v.scaled)


def preconditioner(point: Point, floor: float = 1e-4) -> Array:
    """(nz, nz) T with ``T' H T ~ I`` for H the objective's Gauss-Newton Hessian at ``point``
    (scaled like the problem's objective); eigenvalues below ``floor`` times the largest are
    raised to it, so flat directions are not stretched without bound."""
    prob = point.problem
    H = point.gauss_newton() / prob.objective_scale
    if H.size == 0 or not np.all(np.isfinite(H)):
        return np.eye(prob.nz)
    lam, V = np.linalg.eigh(0.5 * (H + H.T))
    top = float(lam[-1]) if len(lam) else 0.0
    if not top > 0:
        return np.eye(prob.nz)
    lam = np.maximum(lam, floor * top)
    return V / np.sqrt(lam)


Monitor = Callable[[Point, int], str | None]


def scaled_violation(point: Point) -> float:
    """The largest scaled violation among the rows handed to the solver at ``point``."""
    eq, ineq = point.eq[0], point.ineq[0]
    worst = max(float(np.max(np.abs(eq), initial=0.0)), float(np.max(-ineq, initial=0.0)))
    return worst if np.isfinite(worst) else np.inf


def solve(
    problem: TrajectoryProblem,
    x0: Array,
    *,
    base: Maps,
    ftol: float,
    maxiter: int,
    precondition: bool = True,
    monitor: Monitor | None = None,
) -> SolveRun:
    """Run SLSQP from ``x0`` (nx,) on ``problem`` whose orthonormal maps are ``base``; the
    problem is left using the maps of this solve.

    ``monitor(point, iteration)`` is called after every iteration; a reason it returns stops
    the solve early (kept in :attr:`SolveRun.stopped`)."""
    t0 = time.perf_counter()
    problem.use_maps(base)
    z0 = base.z_of(x0)
    if precondition and problem.nz:
        T = preconditioner(problem.point(z0))
        problem.use_maps(base.reparameterised(T))
        y0 = np.linalg.solve(T, z0)
    else:
        y0 = z0
    evaluations0 = problem.evaluations
    reason = ""
    if problem.nz == 0:
        y, nit, status, message = y0, 0, 0, "nothing to optimise: the motion is fully determined"
    else:
        n_eq = len(problem.eq_fun(y0))
        if n_eq > problem.nz:
            raise ArmplanError(
                f"the plan has {n_eq} equality constraints but only {problem.nz} free variables"
            )
        cons = []
        if n_eq:
            cons.append({"type": "eq", "fun": problem.eq_fun, "jac": problem.eq_jac})
        if len(problem.ineq_fun(y0)):
            cons.append({"type": "ineq", "fun": problem.ineq_fun, "jac": problem.ineq_jac})
        stopped: list[str] = []

        def callback(intermediate_result: OptimizeResult) -> None:
            point = problem.point(intermediate_result.x)
            reason = monitor(point, len(stopped) + 1) if monitor else None
            if reason:
                stopped.append(reason)
                raise StopIteration
            stopped.append("")

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            res = minimize(
                problem.fun,
                y0,
                jac=True,
                method="SLSQP",
                constraints=cons,
                options={"maxiter": maxiter, "ftol": ftol},
                callback=callback if monitor else None,
            )
        y, nit, status, message = res.x, int(res.nit), int(res.status), str(res.message)
        reason = stopped[-1] if stopped else ""
    point = problem.point(y)
    violations = tuple(problem.violations(point))
    worst = max((v.scaled for v in violations), default=0.0)
    J = point.objective[0]
    if not np.isfinite(J):
        worst = np.inf
    return SolveRun(
        x=point.x.copy(),
        objective=float(J),
        iterations=nit,
        evaluations=problem.evaluations - evaluations0,
        status=status,
        message=message,
        wall_time=time.perf_counter() - t0,
        violations=violations,
        max_violation=float(worst),
        stopped=reason,
    )
