"""Which backend solves a plan, and why: ``planner.solver`` names one, or ``auto`` picks by
the problem's shape.

``auto`` picks SLSQP (:mod:`.backends.slsqp`): measured against IPOPT
(``benchmarks/plan_backends.py``) on B1 and every shipped scenario, point to point, among
obstacles and along paths, SLSQP was 1.8x to 11x faster and never at a higher objective
(README, "Solver backends"). IPOPT is there to be named.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import PlanError
from ..nlp.problem import TrajectoryProblem
from .backends import BACKENDS, Backend, available

__all__ = ["AUTO", "SolverChoice", "choose_solver", "requested_backend"]

#: The backend ``auto`` picks.
AUTO = "slsqp"


@dataclass(frozen=True)
class SolverChoice:
    """The backend of a plan.

    Attributes:
        name: the backend's name (a key of :data:`~.backends.BACKENDS`).
        reason: why it was chosen, in words (shown by ``armplan plan``).
    """

    name: str
    reason: str

    def backend(self) -> Backend:
        """A new instance of the chosen backend."""
        return BACKENDS[self.name]()


def choose_solver(requested: str, problem: TrajectoryProblem) -> SolverChoice:
    """The backend for ``problem`` given ``planner.solver = requested``.

    Raises:
        PlanError: the requested backend's library is not installed (the message says how to
            install it).
    """
    counts = problem.counts()
    shape = (
        f"{counts['free variables']} free variables, "
        f"{counts['equality rows'] + counts['inequality rows']} constraint rows"
    )
    if requested != "auto":
        missing = available(requested)
        if missing:
            raise PlanError(f"planner.solver = {requested!r} cannot be used: {missing}")
        return SolverChoice(requested, f"named by planner.solver ({shape})")
    return SolverChoice(AUTO, f"auto, the fastest backend measured on every task class ({shape})")


def requested_backend(requested: str) -> type[Backend] | None:
    """The backend class ``planner.solver = requested`` will use (None for an unknown name,
    which :func:`choose_solver` refuses)."""
    return BACKENDS.get(AUTO if requested == "auto" else requested)
