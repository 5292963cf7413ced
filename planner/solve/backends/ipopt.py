"""IPOPT (interior point, MUMPS) through its C interface, from the library the casadi wheel
ships (:mod:`._ipopt_c`; loaded on first use, so the planner imports without casadi).

The rows reach IPOPT as one constraint vector ``[c; g]`` with bounds ``c = 0``, ``g >= 0``
and a dense Jacobian pattern (the preconditioned variables make every row touch every
variable, so no entry is structurally zero). MUMPS then factors an arrow-shaped KKT matrix
in O(rows nz^2) per iteration. The Hessian of the Lagrangian is ``NlpFunctions.hessian``
when the NLP gives one and the backend asks for it, else IPOPT's limited-memory BFGS.

IPOPT is silent: no banner, no output, no options file read from the working folder.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ...errors import PlanError
from ..threads import libraries_changed
from ._ipopt_c import INF, IpoptCallbacks, IpoptOutcome, _library, ipopt_solve, library_path
from .base import Array, Backend, BackendResult, Monitor, NlpFunctions, SolverSettings, Status

__all__ = ["IpoptBackend"]

HessianMode = Literal["exact", "limited-memory"]

#: IPOPT's return codes (``ApplicationReturnStatus``) and what they mean for the seam.
_RETURN: dict[int, tuple[Status, str]] = {
    0: ("converged", "optimal solution found"),
    1: ("converged", "solved to an acceptable level"),
    2: ("failed", "converged to a point of local infeasibility"),
    3: ("failed", "search direction became too small"),
    4: ("failed", "iterates diverging"),
    5: ("stopped", "stopped at the monitor's request"),
    6: ("converged", "feasible point found (square problem)"),
    -1: ("iteration_limit", "maximum number of iterations exceeded"),
    -2: ("failed", "restoration phase failed"),
    -3: ("failed", "error in step computation"),
    -4: ("failed", "maximum CPU time exceeded"),
    -5: ("failed", "maximum wall time exceeded"),
    -10: ("failed", "not enough degrees of freedom"),
    -11: ("failed", "invalid problem definition"),
    -12: ("failed", "invalid option"),
    -13: ("failed", "invalid number (NaN or Inf) in a function or derivative"),
    -100: ("failed", "unrecoverable exception"),
    -101: ("failed", "non-IPOPT exception"),
    -102: ("failed", "insufficient memory"),
    -199: ("failed", "internal error"),
}

#: Convergence: IPOPT's overall NLP error and, unscaled (in the problem's own units: rows and
#: objective O(1)), its dual infeasibility, complementarity and constraint violation. The
#: violation goal is 100x below the planner's default feasibility tolerance (1e-8 scaled);
#: it also caps IPOPT's relaxation of the bounds. Acceptable-level termination is off.
TOL = 1e-10
CONSTR_VIOL_TOL = 1e-10

#: Globalisation. The corridor rows' gradients grow with 1/tolerance; without IPOPT's
#: gradient-based scaling and with its default filter margin (infeasibility up to 1e4 times
#: the initial one accepted) the first steps leave the corridor by hundreds of tolerances
#: and do not come back (paper_continuous_path: every start infeasible after 300
#: iterations). With both, every start converges; point-to-point tasks are unaffected.
_GLOBALISATION: dict[str, str | float | int] = {
    "nlp_scaling_method": "gradient-based",
    "theta_max_fact": 10.0,
    "mu_strategy": "adaptive",
}

#: MUMPS's workspace beyond its estimate [%]. IPOPT's default (1000) allocates eleven times
#: the estimate at every factorization, which doubles the time per iteration at thousands of
#: rows (32 variables, 4000 rows: 61 -> 30 ms); when the estimate falls short IPOPT raises
#: it and factors again.
_MUMPS: dict[str, str | float | int] = {"mumps_mem_percent": 20}

_SILENT: dict[str, str | float | int] = {
    "print_level": 0,
    "sb": "yes",
    "print_user_options": "no",
    "option_file_name": "",
}


class IpoptBackend(Backend):
    """IPOPT with the NLP's Lagrangian Hessian (``hessian="exact"``, falling back to
    limited-memory BFGS when the NLP gives none) or with limited-memory BFGS always.

    Args:
        hessian: ``exact`` (the NLP's ``hessian``) or ``limited-memory``.
        history: L-BFGS pairs kept (IPOPT's default is 6).
        options: further IPOPT options by name, applied last (for experiments; the
            defaults are the ones measured). Floats for IPOPT's numeric options, ints for
            its integer ones.
        convexify: raise the Hessian's eigenvalues to 1e-10 of its largest before IPOPT
            sees it, so IPOPT never has to correct its inertia (nz^3 per evaluation).
    """

    name = "ipopt"

    @classmethod
    def missing(cls) -> str:
        """Why IPOPT cannot run here: its library (in the casadi wheel) is not installed."""
        try:
            library_path()
        except PlanError as err:
            return str(err)
        return ""

    @classmethod
    def load(cls) -> None:
        if _library.cache_info().currsize == 0 and not cls.missing():
            _library()
            libraries_changed()

    def __init__(
        self,
        hessian: HessianMode = "exact",
        history: int = 6,
        options: dict[str, str | float | int] | None = None,
        convexify: bool = False,
    ) -> None:
        if hessian not in ("exact", "limited-memory"):
            raise ValueError(f"hessian must be 'exact' or 'limited-memory', got {hessian!r}")
        self.hessian = hessian
        self.history = int(history)
        self.options = dict(options or {})
        self.convexify = bool(convexify)

    def solve(
        self,
        nlp: NlpFunctions,
        z0: Array,
        settings: SolverSettings,
        monitor: Monitor | None = None,
    ) -> BackendResult:
        nz = nlp.size
        n_eq = len(nlp.equalities(z0)[0])
        n_in = len(nlp.inequalities(z0)[0])
        m = n_eq + n_in
        exact = self.hessian == "exact" and nlp.hessian is not None
        tri = np.tril_indices(nz)
        reasons: list[str] = []
        callbacks = self._callbacks(nlp, n_eq, m, tri, exact, monitor, reasons)
        outcome = ipopt_solve(
            np.asarray(z0, dtype=float),
            np.zeros(m),
            np.concatenate([np.zeros(n_eq), np.full(n_in, INF)]),
            (np.repeat(np.arange(m), nz), np.tile(np.arange(nz), m)),
            tri if exact else None,
            callbacks,
            self._options(settings, exact),
        )
        return _result(outcome, reasons, exact)

    def _callbacks(
        self,
        nlp: NlpFunctions,
        n_eq: int,
        m: int,
        tri: tuple[NDArray[np.intp], NDArray[np.intp]],
        exact: bool,
        monitor: Monitor | None,
        reasons: list[str],
    ) -> IpoptCallbacks:
        """The NLP as IPOPT evaluates it: m rows ``[c; g]`` (the first ``n_eq`` the
        equalities), their dense Jacobian, the Hessian's lower triangle at ``tri`` when
        ``exact``, and the monitor (its reasons to stop appended to ``reasons``)."""
        nz = nlp.size

        def gradient_into(z: Array, out: Array) -> None:
            np.copyto(out, nlp.objective(z)[1])

        def constraints_into(z: Array, out: Array) -> None:
            np.copyto(out[:n_eq], nlp.equalities(z)[0])
            np.copyto(out[n_eq:], nlp.inequalities(z)[0])

        def jacobian_into(z: Array, out: Array) -> None:
            rows = out.reshape(m, nz)
            np.copyto(rows[:n_eq], nlp.equalities(z)[1])
            np.copyto(rows[n_eq:], nlp.inequalities(z)[1])

        def hessian_into(z: Array, sigma: float, lam: Array, out: Array) -> None:
            assert nlp.hessian is not None
            H = nlp.hessian(z, sigma, lam[:n_eq], lam[n_eq:])
            if self.convexify:
                H = _convexified(H)
            np.copyto(out, H[tri])

        return IpoptCallbacks(
            objective=lambda z: float(nlp.objective(z)[0]),
            gradient_into=gradient_into,
            constraints_into=constraints_into,
            jacobian_into=jacobian_into,
            hessian_into=hessian_into if exact else None,
            intermediate=_intermediate(monitor, reasons),
            wants_iterate=monitor is not None,
        )

    def _options(self, settings: SolverSettings, exact: bool) -> dict[str, str | float | int]:
        """IPOPT's options: silent, the convergence goals, globalisation and MUMPS's
        workspace, the Hessian mode, then the backend's own ``options`` over them all."""
        options: dict[str, str | float | int] = {
            **_SILENT,
            "max_iter": settings.max_iterations,
            "tol": TOL,
            "constr_viol_tol": CONSTR_VIOL_TOL,
            "compl_inf_tol": TOL,
            "dual_inf_tol": TOL,
            "acceptable_iter": 0,
            **_GLOBALISATION,
            **_MUMPS,
            "hessian_approximation": "exact" if exact else "limited-memory",
        }
        if not exact:
            options["limited_memory_max_history"] = self.history
        options.update(self.options)
        return options


def _intermediate(
    monitor: Monitor | None, reasons: list[str]
) -> Callable[[int, Array | None], bool]:
    """IPOPT's per-iteration callback: asks the monitor from iteration 1 on and stops when
    it gives a reason, which is appended to ``reasons``."""

    def intermediate(iteration: int, z: Array | None) -> bool:
        if monitor is None or iteration == 0 or z is None:
            return True
        reason = monitor(z, iteration)
        if reason:
            reasons.append(reason)
            return False
        return True

    return intermediate


def _result(outcome: IpoptOutcome, reasons: list[str], exact: bool) -> BackendResult:
    """The seam's result from IPOPT's return status; a stop the monitor did not ask for
    counts as failed."""
    status, words = _RETURN.get(outcome.status, ("failed", "unknown return status"))
    stopped = reasons[-1] if reasons else ""
    if status == "stopped" and not stopped:
        status = "failed"
    kind = "the NLP's Hessian" if exact else "L-BFGS"
    message = f"IPOPT ({kind}): {words} [status {outcome.status}]"
    return BackendResult(outcome.x, status, outcome.iterations, message, stopped)


def _convexified(H: Array, floor: float = 1e-10) -> Array:
    """H with its eigenvalues raised to at least ``floor`` times the largest magnitude."""
    lam, V = np.linalg.eigh(0.5 * (H + H.T))
    top = float(np.max(np.abs(lam), initial=0.0))
    return (V * np.maximum(lam, floor * top)) @ V.T
