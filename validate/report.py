"""The validation report: every check with its measurement and tolerance, the arrays the
recording plots, and the report file (.json).

Checks named ``plan.*`` are the planner's own dense re-check
(:func:`planner.solve.recheck.plan_checks`) run again on the file's coefficients: the same
code that decided the plan's ``success``, so they confirm the file, not the planner. Every
other check is independent of the planner's code: MuJoCo's inverse dynamics, forward
simulation, contacts and distances.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from planner import Check, Scenario, Trajectory
from planner.fileio import atomic_write_text
from planner.version import __version__
from planner.world.obstacles import Contact

from .forward import Simulation

__all__ = [
    "DEFAULT_TOLERANCES",
    "PLANNER_RECHECK",
    "Outcome",
    "ValidationReport",
    "write_report",
]

Array = NDArray[np.float64]

#: Default tolerances of the checks that have one of their own (``plan.*`` checks take the
#: planner's). Each is the largest measured value that passes.
DEFAULT_TOLERANCES: dict[str, float] = {
    "trajectory.consistency": 1e-9,
    "torque.samples": 1e-9,
    "torque.dense": 1e-9,
    "forward.tracking": 1e-6,
    "forward.feedback": 1e-4,
    "energy": 1e-6,
    "contacts": 0.0,
    "clearance.agreement": 1e-6,
    "mujoco.warnings": 0.0,
}

#: Prefix of the checks that repeat the planner's own dense re-check.
PLANNER_RECHECK = "plan."


@dataclass(frozen=True)
class Outcome:
    """Whether a plan and its validation ended as the scenario asks (the rule behind every
    command's exit status), and a verdict for people.

    The scenario asks for a feasible plan that passes every check, except that a scenario
    planned without avoidance (``planner.avoid_obstacles = false``) asks for a motion that
    may collide: there, failing the ``contacts`` check and nothing else is as asked.
    """

    ok: bool
    verdict: str


@dataclass
class ValidationReport:
    """Everything validation measured, and the arrays the recording plots.

    Attributes:
        scenario: the scenario validated against. trajectory: the plan.
        checks: every check, in order. passed: all of them.
        tau_mujoco: (N, n) ``mj_inverse`` torques at the samples [N m].
        simulation: the forward run. contacts: MuJoCo's contacts on the dense grid.
        dense_t: (D,) the dense grid [s]. clearance: (D, n) least clearance per link there
            [m] (None without obstacles).
        energy: the work done [J] in the plan and in the simulation.
        wall_time: [s].
    """

    scenario: Scenario
    trajectory: Trajectory
    checks: list[Check]
    tau_mujoco: Array
    simulation: Simulation
    contacts: list[Contact]
    dense_t: Array
    clearance: Array | None
    energy: dict[str, float]
    wall_time: float

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failed(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    def check(self, name: str) -> Check | None:
        return next((c for c in self.checks if c.name == name), None)

    def outcome(self) -> Outcome:
        """The plan (as its file records it) and this report against what the scenario
        asks (:class:`Outcome`)."""
        sc, planned = self.scenario, self.trajectory.success
        failed = [c.name for c in self.failed]
        if sc.obstacles and not sc.options.avoid_obstacles and planned and failed == ["contacts"]:
            return Outcome(True, "collides, as asked (obstacles ignored)")
        if planned and not failed:
            return Outcome(True, "ok")
        return Outcome(False, "FAILED: " + ", ".join(([] if planned else ["plan"]) + failed))

    def as_dict(self) -> dict[str, Any]:
        """The report as plain data (:func:`write_report` writes it as JSON, non-finite
        numbers as their names)."""
        sc, tr = self.scenario, self.trajectory
        return {
            "scenario": {
                "name": sc.name,
                "path": sc.path,
                "task": sc.task.describe(),
                "duration": sc.duration,
                "arm": sc.arm.as_dict(),
                "obstacles": [o.as_dict() for o in sc.obstacles],
            },
            "versions": {"armplan": __version__, "mujoco": mujoco.__version__},
            "planner": {
                "success": tr.success,
                "message": tr.message,
                "objective": tr.objective,
                "objective_value": tr.objective_value,
                "basis": tr.basis,
                "coefficients_per_joint": len(tr.coefficients),
                "samples": tr.samples,
                **tr.meta,
            },
            "passed": self.passed,
            "checks": [
                {**c.as_dict(), "independent": not c.name.startswith(PLANNER_RECHECK)}
                for c in self.checks
            ],
            "forward": {
                "integrator": "RK4",
                "timestep": self.simulation.timestep,
                "steps": self.simulation.steps,
                "pd_natural_frequency": self.simulation.w,
                "pd_damping_ratio": 0.7,
            },
            "energy": self.energy,
            "contacts": [
                {
                    "time": c.time,
                    "link": c.link + 1,
                    "obstacle": sc.obstacles[c.obstacle].name,
                    "depth": c.depth,
                }
                for c in self.contacts[:200]
            ],
            "contacts_total": len(self.contacts),
            "wall_time": self.wall_time,
        }


def _finite(x: Any) -> Any:
    """``x`` with every non-finite float replaced by its name (JSON has no NaN or inf)."""
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


def write_report(
    report: ValidationReport,
    path: str | Path,
    planner_summary: dict[str, Any] | None = None,
    rendering: Any | None = None,
) -> None:
    """Write the report as JSON, atomically (``planner_summary`` is merged into its
    ``planner`` section; what MuJoCo's view of the recording holds, or why it was skipped,
    goes under ``rendering`` when given, a :class:`validate.render.Rendering`)."""
    data = report.as_dict()
    if planner_summary:
        data["planner"].update(planner_summary)
    if rendering is not None:
        data["rendering"] = rendering.as_dict()
    atomic_write_text(path, json.dumps(_finite(data), indent=2, allow_nan=False) + "\n")
