"""Planner settings: the ``[planner]`` table of a scenario."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from .errors import ScenarioError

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
        for key, allowed in (
            ("objective", OBJECTIVES),
            ("basis", BASES),
            ("quadrature", QUADRATURES),
        ):
            if getattr(self, key) not in allowed:
                raise ScenarioError(
                    f"planner.{key} must be one of "
                    f"{', '.join(repr(a) for a in allowed)}, "
                    f"got {getattr(self, key)!r}"
                )
        for key, lo in (
            ("control_points", 6),
            ("samples", 5),
            ("starts", 1),
            ("max_iterations", 1),
            ("dense_factor", 10),
            ("refinements", 0),
        ):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ScenarioError(f"planner.{key} must be an integer >= {lo}, got {v!r}")
        for key, lo, strict in (
            ("path_tolerance", 0.0, True),
            ("margin", 0.0, False),
            ("energy_smoothing", 0.0, True),
            ("tolerance", 0.0, True),
            ("feasibility_tolerance", 0.0, True),
        ):
            v = getattr(self, key)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            if not ok or v < lo or (strict and v == lo):
                raise ScenarioError(
                    f"planner.{key} must be a finite number "
                    f"{'>' if strict else '>='} {lo:g}, got {v!r}"
                )
        if self.quadrature == "simpson" and self.samples % 2 == 0:
            raise ScenarioError(
                f"planner.samples must be odd for quadrature = 'simpson', got {self.samples}"
            )
