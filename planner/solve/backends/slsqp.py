"""SLSQP (the paper's SQP): dense, with exact Jacobians; for problems of tens of variables and
up to a few thousand rows.

The iteration is SciPy's compiled SLSQP (:mod:`.slsqp_routine`), driven here the way
``scipy.optimize.minimize(method="SLSQP")`` drives it (the same workspace, state and
evaluation order, so the same iterates bit for bit) but without minimize's per-call wrappers,
and without importing :mod:`scipy.optimize` (0.3 s of start-up). Where that routine is not
available, ``minimize`` itself runs.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..threads import libraries_changed
from .base import Array, Backend, BackendResult, Monitor, NlpFunctions, SolverSettings, Status
from .slsqp_routine import routine

__all__ = ["SlsqpBackend"]

#: SLSQP's exit modes (its own words for them).
_MODES = {
    -1: "Gradient evaluation required (g & a)",
    0: "Optimization terminated successfully",
    1: "Function evaluation required (f & c)",
    2: "More equality constraints than independent variables",
    3: "More than 3*n iterations in LSQ subproblem",
    4: "Inequality constraints incompatible",
    5: "Singular matrix E in LSQ subproblem",
    6: "Singular matrix C in LSQ subproblem",
    7: "Rank-deficient equality constraint subproblem HFTI",
    8: "Positive directional derivative for linesearch",
    9: "Iteration limit reached",
}
_CONVERGED, _ITERATION_LIMIT = 0, 9


class SlsqpBackend(Backend):
    """SLSQP; the accuracy goal is its ``acc`` (minimize's ``ftol``).

    Args:
        direct: drive SciPy's compiled routine (the default, when this SciPy has it); False
            calls ``scipy.optimize.minimize``.
    """

    name = "slsqp"

    def __init__(self, direct: bool = True) -> None:
        self.direct = direct

    @classmethod
    def load(cls) -> None:
        if routine.cache_info().currsize == 0 and routine() is not None:
            libraries_changed()

    def solve(
        self,
        nlp: NlpFunctions,
        z0: Array,
        settings: SolverSettings,
        monitor: Monitor | None = None,
    ) -> BackendResult:
        step = routine() if self.direct else None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            if step is None:
                z, mode, nit, stopped = _minimize(nlp, z0, settings, monitor)
            else:
                z, mode, nit, stopped = _Driver(step, nlp, z0, settings).run(monitor)
        status: Status
        if stopped:
            status = "stopped"
        elif mode == _CONVERGED:
            status = "converged"
        elif mode == _ITERATION_LIMIT:
            status = "iteration_limit"
        else:
            status = "failed"
        message = "stopped by the monitor" if stopped else _MODES.get(mode, f"exit mode {mode}")
        return BackendResult(z, status, nit, message, stopped)


class _Driver:
    """One SLSQP solve: the compiled step called until it stops asking for evaluations."""

    def __init__(self, step, nlp: NlpFunctions, z0: Array, settings: SolverSettings) -> None:
        self.step, self.nlp = step, nlp
        self.x = np.array(z0, dtype=float).reshape(-1)  # updated in place by the step
        n = self.x.size
        self.f, self.g = self._objective()
        self.meq = len(nlp.equalities(self.x)[0])
        m = self.meq + len(nlp.inequalities(self.x)[0])
        self.state = {
            **dict.fromkeys(("alpha", "f0", "gs", "h1", "h2", "h3", "h4", "t", "t0"), 0.0),
            **dict.fromkeys(("exact", "inconsistent", "reset", "iter", "line", "mode"), 0),
            "acc": float(settings.tolerance),
            "tol": 10.0 * float(settings.tolerance),
            "itermax": int(settings.max_iterations),
            "m": m,
            "meq": self.meq,
            "n": n,
        }
        self.indices = np.zeros(max(m + 2 * n + 2, 1), dtype=np.int32)
        self.buffer = np.zeros(max(_buffer_size(n, m, self.meq), 1))
        self.mult = np.zeros(max(1, m + 2 * n + 2))
        self.C = np.zeros((max(1, m), n), order="F")
        self.d = np.zeros(max(1, m))
        self.xl = np.full(n, np.nan)  # no bounds: SLSQP marks an absent bound with NaN
        self.xu = np.full(n, np.nan)
        self._rows(values=False)
        self._rows(values=True)

    def run(self, monitor: Monitor | None) -> tuple[Array, int, int, str]:
        """(z, exit mode, iterations, the monitor's reason if it stopped the solve)."""
        state, calls, previous = self.state, 0, 0
        while True:
            self.step(state, self.f, self.g, self.C, self.d, self.x, self.mult,
                      self.xl, self.xu, self.buffer, self.indices)  # fmt: skip
            if abs(state["mode"]) == 1 and not np.array_equal(self.x, self.at):
                self.f, self.g = self._objective()  # minimize's cache: once per point
            if state["mode"] == 1:
                self._rows(values=True)
            if state["mode"] == -1:
                self._rows(values=False)
            if state["iter"] > previous and monitor is not None:
                calls += 1
                reason = monitor(self.x.copy(), calls)
                if reason:
                    return self.x.copy(), int(state["mode"]), int(state["iter"]), reason
            if abs(state["mode"]) != 1:
                return self.x.copy(), int(state["mode"]), int(state["iter"]), ""
            previous = state["iter"]

    def _objective(self) -> tuple[float, Array]:
        """J and its gradient at the current x, which is remembered as ``at``."""
        self.at = self.x.copy()
        f, g = self.nlp.objective(self.at.copy())
        return float(f), np.asarray(g, dtype=float).reshape(-1)

    def _rows(self, values: bool) -> None:
        """The constraint values (into d) or their Jacobians (into C): equalities first."""
        meq = self.meq
        for part, start in ((self.nlp.equalities, 0), (self.nlp.inequalities, meq)):
            value, jacobian = part(self.x)
            if len(value) == 0:
                continue
            if values:
                self.d[start : start + len(value)] = np.ravel(value)
            else:
                self.C[start : start + len(value), :] = np.atleast_2d(jacobian)


def _buffer_size(n: int, m: int, meq: int) -> int:
    """SLSQP's worst-case workspace (SciPy's own bound, the sum over SLSQP, LSQ, LSEI, LDP and
    NNLS), in doubles."""
    size = n * (n + 1) // 2 + 3 * m * n - (m + 5 * n + 7) * meq + 9 * m + 8 * n * n + 35 * n
    size += meq * meq + 28
    if m == meq:  # no inequalities: room for the terms they would have left out
        size += 2 * n * (n + 1)
    return size


def _minimize(
    nlp: NlpFunctions, z0: Array, settings: SolverSettings, monitor: Monitor | None
) -> tuple[Array, int, int, str]:
    """The same solve through ``scipy.optimize.minimize``."""
    from scipy.optimize import minimize

    cons = []
    for kind, part in (("eq", nlp.equalities), ("ineq", nlp.inequalities)):
        if len(part(z0)[0]):
            cons.append(
                {"type": kind, "fun": lambda z, p=part: p(z)[0], "jac": lambda z, p=part: p(z)[1]}
            )
    reasons: list[str] = []
    last: list[Array] = []

    class MonitorStopError(Exception):
        """Raised by the callback; SciPy before 1.17 does not catch StopIteration there."""

    def callback(intermediate_result) -> None:
        # SciPy 1.17 passes an OptimizeResult, earlier versions the bare iterate.
        x = np.array(getattr(intermediate_result, "x", intermediate_result), dtype=float)
        last[:] = [x]
        reason = monitor(x, len(reasons) + 1) if monitor else None
        reasons.append(reason or "")
        if reason:
            raise MonitorStopError

    try:
        res = minimize(
            nlp.objective,
            z0,
            jac=True,
            method="SLSQP",
            constraints=cons,
            options={"maxiter": settings.max_iterations, "ftol": settings.tolerance},
            callback=callback if monitor else None,
        )
    except MonitorStopError:
        return last[0], -1, len(reasons), reasons[-1]
    return np.asarray(res.x), int(res.status), int(res.nit), ""
