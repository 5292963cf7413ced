"""The solver seam: what a backend is given and what it returns.

A backend sees the NLP only through :class:`NlpFunctions`: callables of the variables z
giving the objective with its gradient and the constraint rows with their exact Jacobians
(equalities ``c(z) = 0``, inequalities ``g(z) >= 0``). It returns a :class:`BackendResult`:
the final z, a status, the iteration count and a message. Nothing about a particular
solver (its status codes, its own tolerances, how it is stopped) leaves its adapter: the
planner judges a result by its own constraint residuals, never by the backend's word.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["Backend", "BackendResult", "Monitor", "NlpFunctions", "SolverSettings", "Status"]

Array = NDArray[np.float64]

#: Called after every iteration with the iterate z and the iteration count (from 1); a reason
#: it returns stops the solve.
Monitor = Callable[[Array, int], str | None]

Status = Literal["converged", "iteration_limit", "stopped", "failed"]


@dataclass(frozen=True)
class NlpFunctions:
    """The problem as a backend sees it.

    Attributes:
        size: nz, the number of variables.
        objective: z -> (J, dJ/dz (nz,)), J scaled to order one.
        equalities: z -> (c (R_eq,), dc/dz (R_eq, nz)); the rows must be 0.
        inequalities: z -> (g (R_in,), dg/dz (R_in, nz)); the rows must be >= 0.
        hessian: (z, sigma, lam_eq (R_eq,), lam_in (R_in,)) -> (nz, nz) the Hessian of the
            Lagrangian ``sigma J + lam_eq . c + lam_in . g`` (the weighted sum of the
            Hessians, whatever the signs), or None when the NLP gives none; it may be an
            approximation (see the NLP's own documentation for which parts are exact).
    """

    size: int
    objective: Callable[[Array], tuple[float, Array]]
    equalities: Callable[[Array], tuple[Array, Array]]
    inequalities: Callable[[Array], tuple[Array, Array]]
    hessian: Callable[[Array, float, Array, Array], Array] | None = None


@dataclass(frozen=True)
class SolverSettings:
    """What every backend is asked for: an accuracy goal on the scaled problem and an
    iteration limit."""

    tolerance: float
    max_iterations: int


@dataclass(frozen=True)
class BackendResult:
    """What a backend returns.

    Attributes:
        z: (nz,) the final iterate.
        status: ``converged`` (the backend's own optimality test passed), ``iteration_limit``,
            ``stopped`` (the monitor asked), or ``failed`` (anything else).
        iterations: iterations taken.
        message: the backend's own words about how it ended.
        stopped: the monitor's reason, when it stopped the solve.
    """

    z: Array
    status: Status
    iterations: int
    message: str
    stopped: str = ""


class Backend(ABC):
    """A solver for :class:`NlpFunctions`."""

    #: The name a scenario uses for it.
    name: str

    @classmethod
    def missing(cls) -> str:
        """Why this backend cannot run here, naming what to install ("" when it can)."""
        return ""

    @classmethod
    def load(cls) -> None:
        """Load the compiled code this backend runs, if not yet loaded: :func:`planner.plan`
        calls it before it holds BLAS to one thread, so that the backend's own BLAS is held
        too (a library loaded later keeps its own thread count). Nothing by default; a
        backend that cannot run here (see :meth:`missing`) loads nothing."""
        return None

    @abstractmethod
    def solve(
        self,
        nlp: NlpFunctions,
        z0: Array,
        settings: SolverSettings,
        monitor: Monitor | None = None,
    ) -> BackendResult:
        """Minimise from ``z0`` (nz,)."""
