"""Planner settings: the ``[planner]`` table of a scenario, validated in one place.

Every field has one rule (its type and allowed range) in :data:`CHOICES`, :data:`INTEGERS`,
:data:`NUMBERS` or :data:`FLAGS`; :class:`PlannerOptions` applies them at construction,
whether the values come from a scenario file or from code, and refuses a bad one with a
:class:`~planner.errors.ScenarioError` naming ``planner.<field>``.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields
from typing import Any, Literal

from .._coerce import fmt
from ..errors import ScenarioError
from ..ranges import LIMITS

__all__ = [
    "BASES",
    "CHOICES",
    "FLAGS",
    "INTEGERS",
    "NUMBERS",
    "OBJECTIVES",
    "SOLVERS",
    "PlannerOptions",
]

OBJECTIVES = ("power", "energy", "torque")
BASES = ("quintic", "bspline")
QUADRATURES = ("trapezoid", "simpson")
#: ``auto`` and the backends of :data:`planner.solve.backends.BACKENDS`.
SOLVERS = ("auto", "slsqp", "ipopt")

#: Fields with a fixed set of values.
CHOICES: dict[str, tuple[str, ...]] = {
    "objective": OBJECTIVES,
    "basis": BASES,
    "quadrature": QUADRATURES,
    "solver": SOLVERS,
}
#: Integer fields: (least, largest allowed or None).
INTEGERS: dict[str, tuple[int, int | None]] = {
    "control_points": (6, 200),
    "samples": (5, 20001),
    "starts": (1, 64),
    "max_iterations": (1, None),
    "dense_factor": (10, 1000),
    "refinements": (0, 50),
}
#: Real fields: (bound, strict): the value must be > bound (strict) or >= bound.
NUMBERS: dict[str, tuple[float, bool]] = {
    "path_tolerance": (0.0, True),
    "margin": (0.0, False),
    "energy_smoothing": (0.0, True),
    "tolerance": (0.0, True),
    "feasibility_tolerance": (0.0, True),
}
#: Boolean fields.
FLAGS = ("rest_acceleration", "avoid_obstacles")


@dataclass(frozen=True)
class PlannerOptions:
    """How to plan. Every field is a scenario key of ``[planner]``.

    Attributes:
        objective: ``power`` (integral of sum (qd_i tau_i)^2, the paper's eq. 6, [W^2 s]),
            ``energy`` (integral of sum |qd_i tau_i| [J], |x| smoothed as
            sqrt(x^2 + e^2) - e with e = ``energy_smoothing``) or ``torque`` (integral of
            sum tau_i^2 [N^2 m^2 s]).
        basis: ``quintic`` (one degree-5 polynomial per joint) or ``bspline``.
        control_points: K, coefficients per joint for ``bspline`` (6 to 200).
        samples: N, the samples in time where the objective is integrated and constraints
            are enforced (5 to 20001; odd for Simpson's rule).
        quadrature: ``trapezoid`` or ``simpson`` rule for the objective's integral.
        rest_acceleration: also qdd = 0 at both ends (otherwise only qd = 0).
        path_tolerance: [m] largest distance of the tip from the path, path tasks.
        avoid_obstacles: plan around obstacles (False: ignore them while planning and
            only report collisions).
        margin: [m] clearance required beyond the link radius.
        energy_smoothing: e [W] of the ``energy`` objective.
        starts: at most this many initial guesses (multi-start), 1 to 64.
        max_iterations: solver iterations per start.
        tolerance: the solver's accuracy goal on the scaled problem.
        feasibility_tolerance: largest scaled constraint violation a plan may keep: goal
            error relative to the reach, limit excess relative to the bound.
        dense_factor: the independent re-check runs on a grid this many times denser than
            the samples (10 to 1000).
        refinements: rounds of adding check points where the dense grid finds a violation
            between samples, then solving again (0 to 50).
        solver: the backend (:data:`SOLVERS`); ``auto`` picks one by the problem's shape
            (:func:`planner.solve.choice.choose_solver`).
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
    solver: str = "auto"

    def __post_init__(self) -> None:
        for f in fields(self):
            _check_field(f.name, getattr(self, f.name))
            # Integers and reals as Python's own types, whatever number type was given.
            if f.name in INTEGERS:
                object.__setattr__(self, f.name, int(getattr(self, f.name)))
            elif f.name in NUMBERS:
                object.__setattr__(self, f.name, float(getattr(self, f.name)))
        dense = (self.samples - 1) * self.dense_factor + 1
        most = LIMITS["planner.dense_points"].high
        if dense > most:
            raise ScenarioError(
                f"planner.samples and planner.dense_factor make a dense grid of {dense} points "
                f"((samples - 1) * dense_factor + 1); at most {most:g} are supported"
            )
        if self.quadrature == "simpson" and self.samples % 2 == 0:
            raise ScenarioError(
                f"planner.samples must be odd for quadrature = 'simpson', got {self.samples}"
            )


def _shown(v: Any) -> str:
    """A value as the user wrote it: ``10.5``, ``'speed'``, ``nan``."""
    if isinstance(v, float):
        return fmt(v)
    return repr(v)


def _check_field(name: str, v: Any) -> None:
    key = f"planner.{name}"
    if name in CHOICES:
        allowed = CHOICES[name]
        if not isinstance(v, str) or v not in allowed:
            raise ScenarioError(
                f"{key} must be one of {', '.join(repr(a) for a in allowed)}, got {_shown(v)}"
            )
    elif name in INTEGERS:
        lo, hi = INTEGERS[name]
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            raise ScenarioError(f"{key} must be an integer, got {_shown(v)}")
        if v < lo or (hi is not None and v > hi):
            rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
            raise ScenarioError(f"{key} must be an integer {rng}, got {v}")
    elif name in NUMBERS:
        bound, strict = NUMBERS[name]
        if isinstance(v, bool) or not isinstance(v, numbers.Real):
            raise ScenarioError(f"{key} must be a number, got {_shown(v)}")
        if math.isnan(v):
            raise ScenarioError(f"{key} must be a finite number, got nan")
        if math.isinf(v):
            raise ScenarioError(f"{key} must be finite, got {_shown(v)}")
        if v < bound or (strict and v == bound):
            raise ScenarioError(
                f"{key} must be {'>' if strict else '>='} {bound:g}, got {_shown(v)}"
            )
    elif name in FLAGS and not isinstance(v, bool):
        raise ScenarioError(f"{key} must be true or false, got {_shown(v)}")
