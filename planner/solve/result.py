"""What a plan returns: the trajectory, how the solve went, and every residual."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..check import Check
from ..motion.trajectory import Trajectory
from ..nlp.constraints.base import Violation

__all__ = ["PlanResult", "StartReport"]


@dataclass(frozen=True)
class StartReport:
    """One initial guess and what the solver made of it."""

    label: str
    objective: float
    iterations: int
    evaluations: int
    wall_time: float
    feasible: bool
    worst: str

    def as_dict(self) -> dict[str, object]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class PlanResult:
    """The outcome of :func:`planner.plan`.

    Attributes:
        success: every constraint holds, at the samples (solver) and on the dense grid
            (independent re-check).
        message: what went wrong, naming the constraint and by how much; or a short summary.
        trajectory: the plan (of the best attempt, when it failed).
        objective: J [``unit``] of ``objective_name``.
        iterations, evaluations: the solver's totals over every start and refinement.
        wall_time: [s], everything from guesses to checks.
        start: the label of the winning initial guess; starts: a report per guess.
        residuals: the worst violation of each constraint block at the solution.
        checks: the dense re-checks.
        refinements: rounds that added check points; nodes: samples plus check points.
        counts: variables and constraint rows of the final problem.
        notes: remarks that are not failures (obstacles ignored on request, ...).
        solver: the backend that solved it; solver_reason: why it was chosen.
    """

    success: bool
    message: str
    trajectory: Trajectory
    objective: float
    objective_name: str
    unit: str
    iterations: int
    evaluations: int
    wall_time: float
    start: str
    starts: tuple[StartReport, ...]
    residuals: tuple[Violation, ...]
    checks: tuple[Check, ...]
    refinements: int = 0
    nodes: int = 0
    counts: dict[str, int] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    solver: str = "slsqp"
    solver_reason: str = ""

    def check(self, name: str) -> Check | None:
        """The dense check called ``name``, if any."""
        return next((c for c in self.checks if c.name == name), None)

    def tightest_limit(self) -> Check | None:
        """The joint-limit check with the least margin (``-measured`` is the margin)."""
        limits = [c for c in self.checks if c.name.startswith("limits.")]
        if not limits:
            return None
        return max(limits, key=lambda c: c.measured / c.tolerance if c.tolerance else 0.0)
