"""Planner settings: the ``[planner]`` table of a scenario."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal

__all__ = ["OBJECTIVES", "PlannerOptions"]

OBJECTIVES = ("power", "energy", "torque")
BASES = ("quintic", "bspline")
QUADRATURES = ("trapezoid", "simpson")


@dataclass(frozen=True)
class PlannerOptions:
    """How to plan. Every field is a scenario key of ``[planner]``.

    Attributes:
        objective: ``power`` (integral of sum (qd_i tau_i)^2, the paper's eq. 6, [W^2 s]),
            ``energy`` (integral of sum |qd_i tau_i| [J], |x| smoothed as
            sqrt(x^2 + e^2) - e with e = ``energy_smoothing``) or ``torque`` (integral of
            sum tau_i^2 [N^2 m^2 s]).
        basis: ``quintic`` (one degree-5 polynomial per joint) or ``bspline``.
        control_points: K, coefficients per joint for ``bspline`` (>= 6).
        samples: N, the samples in time where the objective is integrated and constraints
            are enforced (>= 5; odd for Simpson's rule).
        quadrature: ``trapezoid`` or ``simpson`` rule for the objective's integral.
        rest_acceleration: also qdd = 0 at both ends (otherwise only qd = 0).
        path_tolerance: [m] largest distance of the tip from the path, path tasks.
        avoid_obstacles: plan around obstacles (False: ignore them while planning and
            only report collisions).
        margin: [m] clearance required beyond the link radius.
        energy_smoothing: e [W] of the ``energy`` objective.
        starts: at most this many initial guesses (multi-start).
        max_iterations: SLSQP iterations per start.
        tolerance: SLSQP's accuracy goal (``ftol``) on the scaled problem.
        feasibility_tolerance: largest scaled constraint violation a plan may keep: goal
            error relative to the reach, limit excess relative to the bound.
        dense_factor: the independent re-check runs on a grid this many times denser than
            the samples (>= 10).
        refinements: rounds of adding check points where the dense grid finds a violation
            between samples, then solving again.
    """

    objective: Literal["power", "energy", "torque"] = "power"
    basis: Literal["quintic", "bspline"] = "quintic"
    control_points: int = 8
    samples: int = 101
    quadrature: Literal["trapezoid", "simpson"] = "trapezoid"
    rest_acceleration: bool = False
    path_tolerance: float = 1e-4
    avoid_obstacles: bool = True
    margin: float = 0.0
    energy_smoothing: float = 1e-3
    starts: int = 4
    max_iterations: int = 300
    tolerance: float = 1e-12
    feasibility_tolerance: float = 1e-8
    dense_factor: int = 10
    refinements: int = 4

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}")
        if self.basis not in BASES:
            raise ValueError(f"basis must be one of {', '.join(BASES)}")
        if self.quadrature not in QUADRATURES:
            raise ValueError(f"quadrature must be one of {', '.join(QUADRATURES)}")
        if self.quadrature == "simpson" and self.samples % 2 == 0:
            raise ValueError("Simpson's rule needs an odd number of samples")

    @classmethod
    def keys(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))
