"""SciPy's SLSQP (the paper's SQP): dense, with exact Jacobians; for problems of tens of
variables and up to a few thousand rows."""

from __future__ import annotations

import warnings

import numpy as np
from scipy.optimize import OptimizeResult, minimize

from .base import Array, Backend, BackendResult, Monitor, NlpFunctions, SolverSettings, Status

__all__ = ["SlsqpBackend"]

#: SLSQP's exit modes that are not failures.
_CONVERGED, _ITERATION_LIMIT = 0, 9


class SlsqpBackend(Backend):
    """``scipy.optimize.minimize(method="SLSQP")``; the accuracy goal is its ``ftol``."""

    name = "slsqp"

    def solve(
        self,
        nlp: NlpFunctions,
        z0: Array,
        settings: SolverSettings,
        monitor: Monitor | None = None,
    ) -> BackendResult:
        cons = []
        if len(nlp.equalities(z0)[0]):
            cons.append(
                {
                    "type": "eq",
                    "fun": lambda z: nlp.equalities(z)[0],
                    "jac": lambda z: nlp.equalities(z)[1],
                }
            )
        if len(nlp.inequalities(z0)[0]):
            cons.append(
                {
                    "type": "ineq",
                    "fun": lambda z: nlp.inequalities(z)[0],
                    "jac": lambda z: nlp.inequalities(z)[1],
                }
            )
        reasons: list[str] = []

        def callback(intermediate_result: OptimizeResult) -> None:
            reason = monitor(intermediate_result.x, len(reasons) + 1) if monitor else None
            reasons.append(reason or "")
            if reason:
                raise StopIteration

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            res = minimize(
                nlp.objective,
                z0,
                jac=True,
                method="SLSQP",
                constraints=cons,
                options={"maxiter": settings.max_iterations, "ftol": settings.tolerance},
                callback=callback if monitor else None,
            )
        stopped = reasons[-1] if reasons else ""
        status: Status
        if stopped:
            status = "stopped"
        elif res.status == _CONVERGED:
            status = "converged"
        elif res.status == _ITERATION_LIMIT:
            status = "iteration_limit"
        else:
            status = "failed"
        return BackendResult(np.asarray(res.x), status, int(res.nit), str(res.message), stopped)
