"""Validation of a plan in MuJoCo: every check, its measurement, its tolerance, pass or fail.

Checks (names as in the report; each tolerance has a default and can be set):

* ``scenario.match`` -- the scenario embedded in the trajectory file is the one given.
* ``trajectory.consistency`` -- the file's q, qd, qdd at the samples are its basis evaluated
  there (relative to max(1, |value|)).
* ``torque.samples`` -- the file's torques against ``mj_inverse`` at the file's states;
  ``torque.dense`` -- the planner's torques on a grid ten times denser against ``mj_inverse``
  (both the largest error relative to max(1, max |tau|); the absolute one is in ``where``).
* ``forward.tracking`` -- the largest joint error of the forward simulation [rad];
  ``forward.feedback`` -- RMS feedback torque over RMS feed-forward torque.
* ``energy`` -- mechanical work of the actuators in the simulation against the plan's
  (relative to the work done in absolute value).
* with obstacles: ``contacts`` -- MuJoCo's arm-obstacle contacts on the dense grid (a count);
  ``clearance.agreement`` -- the planner's clearance against ``mj_geomDistance`` [m].
* ``plan.*`` -- the planner's constraints re-checked on the dense grid (goal or path, every
  limit, and when the plan avoids obstacles its certified clearance and the exact test).

NaN never passes: every comparison is ``measured <= tolerance``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import simpson

from planner import (
    Check,
    Scenario,
    Trajectory,
    inverse_dynamics,
    kinetic_energy,
    parse_scenario,
    potential_energy,
)
from planner.checks import dense_times, plan_checks
from planner.errors import ScenarioError

from .contacts import MujocoContact, contact_scan, geom_distances
from .forward import Simulation, simulate
from .inverse import MujocoInverse
from .scene import Scene

__all__ = ["DEFAULT_TOLERANCES", "ValidationReport", "validate"]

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
}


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
        wall_time: [s].
    """

    scenario: Scenario
    trajectory: Trajectory
    checks: list[Check]
    tau_mujoco: Array
    simulation: Simulation
    contacts: list[MujocoContact]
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

    def as_dict(self) -> dict[str, Any]:
        """The report as plain data (:func:`validate.pipeline.write_report` writes it as JSON,
        non-finite numbers as their names)."""
        from importlib.metadata import version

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
            "versions": {"armplan": version("armplan"), "mujoco": mujoco.__version__},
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
            "checks": [c.as_dict() for c in self.checks],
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

    def summary_rows(self) -> list[tuple[str, str]]:
        rows = [
            (
                "validation",
                "passed" if self.passed else "FAILED: " + ", ".join(c.name for c in self.failed),
            )
        ]
        for c in self.checks:
            rows.append(
                (
                    c.name,
                    f"{c.measured:.3g} {c.unit} (tolerance {c.tolerance:.3g})"
                    f"{' at ' + c.where if c.where else ''}"
                    f"{'' if c.passed else '  FAILED'}",
                )
            )
        return rows


def _relative(a: Array, b: Array) -> float:
    """max |a - b| / max(1, max |b|); NaN anywhere gives NaN (which fails)."""
    scale = max(1.0, float(np.nanmax(np.abs(b)))) if b.size else 1.0
    err = float(np.max(np.abs(a - b))) if a.size else 0.0
    return err / scale


def _where(t: Array, diff: Array, unit: str | None = None) -> str:
    """Where |diff| (N, n) is largest; with ``unit``, also how large it is there."""
    e = np.where(np.isnan(diff), np.inf, np.abs(diff))
    i, j = np.unravel_index(int(np.argmax(e)), e.shape)
    size = f" ({e[i, j]:.2g} {unit})" if unit else ""
    return f"t = {t[i]:.4g} s, joint {j + 1}{size}"


def _scenario_differences(given: Scenario, text: str) -> list[str]:
    try:
        planned = parse_scenario(text, name=given.name)
    except ScenarioError as exc:
        return [f"unreadable ({exc})"]
    diffs = []
    a, b = given.arm.as_dict(), planned.arm.as_dict()
    diffs += [f"arm.{k}" for k in a if a[k] != b[k]]
    if given.duration != planned.duration:
        diffs.append("duration")
    if (
        given.task.describe() != planned.task.describe()
        or (given.task.q_start is None) != (planned.task.q_start is None)
        or (
            given.task.q_start is not None
            and not np.array_equal(given.task.q_start, planned.task.q_start)
        )
    ):
        diffs.append("task")
    if [o.as_dict() for o in given.obstacles] != [o.as_dict() for o in planned.obstacles]:
        diffs.append("obstacles")
    if given.options != planned.options:
        diffs.append("planner")
    return diffs


def validate(
    scenario: Scenario,
    trajectory: Trajectory,
    tolerances: Mapping[str, float] | None = None,
    progress: Callable[[str], None] | None = None,
) -> ValidationReport:
    """Run every check of the module docstring on ``trajectory`` for ``scenario``."""
    t0 = time.perf_counter()
    say = progress or (lambda _m: None)
    tol = {**DEFAULT_TOLERANCES, **(tolerances or {})}
    arm, opts = scenario.arm, scenario.options
    checks: list[Check] = []
    if trajectory.scenario_text:
        diffs = _scenario_differences(scenario, trajectory.scenario_text)
        checks.append(
            Check("scenario.match", float(len(diffs)), 0.0, "differences", ", ".join(diffs))
        )
    # The file against its own basis.
    T = trajectory.duration
    t = trajectory.t
    if abs(T - scenario.duration) > 1e-12 * scenario.duration or trajectory.n != arm.n:
        mismatch = np.inf
        where = (
            f"duration {T:g} s vs {scenario.duration:g} s"
            if trajectory.n == arm.n
            else f"{trajectory.n} joints vs {arm.n}"
        )
    else:
        q, qd, qdd = trajectory.evaluate(t)
        parts = [
            (_relative(trajectory.q, q), "q"),
            (_relative(trajectory.qd, qd), "qd"),
            (_relative(trajectory.qdd, qdd), "qdd"),
        ]
        mismatch, name = max(parts)
        where = f"{name} differs from its basis" if mismatch > tol["trajectory.consistency"] else ""
    checks.append(
        Check("trajectory.consistency", mismatch, tol["trajectory.consistency"], "", where)
    )
    if trajectory.n != arm.n:
        raise ScenarioError(
            f"the trajectory has {trajectory.n} joints but the scenario's arm has {arm.n}"
        )
    # Torques.
    say("torques against mj_inverse")
    inv = MujocoInverse.of_arm(arm)
    tau_mj = inv.torques(trajectory.q, trajectory.qd, trajectory.qdd)
    checks.append(
        Check(
            "torque.samples",
            _relative(trajectory.tau, tau_mj),
            tol["torque.samples"],
            "",
            _where(t, trajectory.tau - tau_mj, "N m"),
        )
    )
    td = dense_times(T, len(t), opts.dense_factor)
    basis = trajectory.basis_object()
    qD, qdD, qddD = basis.evaluate(trajectory.coefficients, td)
    tauD = inverse_dynamics(arm, qD, qdD, qddD)
    tauD_mj = inv.torques(qD, qdD, qddD)
    checks.append(
        Check(
            "torque.dense",
            _relative(tauD, tauD_mj),
            tol["torque.dense"],
            "",
            _where(td, tauD - tauD_mj, "N m"),
        )
    )
    # Forward simulation.
    say("forward simulation (RK4)")
    sim = simulate(arm, trajectory)
    err = np.abs(sim.q - trajectory.q)
    checks.append(
        Check(
            "forward.tracking",
            float(np.nanmax(err)) if np.all(np.isfinite(err)) else np.nan,
            tol["forward.tracking"],
            "rad",
            _where(t, err),
        )
    )
    checks.append(Check("forward.feedback", sim.feedback_fraction, tol["forward.feedback"], ""))
    # Energy. The actuators' net work on a frictionless arm is the change of its mechanical
    # energy, exactly; the work in absolute value by Simpson's rule on the steps.
    ends = trajectory.evaluate(np.array([0.0, T]))
    E = kinetic_energy(arm, ends[0], ends[1]) + potential_energy(arm, ends[0])
    plan_work = float(E[1] - E[0])
    ts = np.linspace(0.0, T, sim.steps + 1)
    qS, qdS, qddS = basis.evaluate(trajectory.coefficients, ts)
    plan_abs = float(
        simpson(np.sum(np.abs(qdS * inverse_dynamics(arm, qS, qdS, qddS)), axis=1), dx=ts[1])
    )
    energy = {
        "plan_work": plan_work,
        "plan_abs_work": plan_abs,
        "sim_work": sim.work,
        "sim_abs_work": sim.abs_work,
    }
    checks.append(
        Check(
            "energy",
            abs(sim.work - plan_work) / max(plan_abs, 1e-300),
            tol["energy"],
            "",
            f"plan {plan_work:.6g} J, simulation {sim.work:.6g} J",
        )
    )
    # Obstacles.
    contacts: list[MujocoContact] = []
    clearance = None
    if scenario.obstacles:
        say("contacts and distances in MuJoCo")
        scene = Scene.build(arm, scenario.obstacles)
        contacts = contact_scan(scene, qD, td)
        where = ""
        if contacts:
            first = contacts[0]
            deepest = max(contacts, key=lambda c: c.depth)
            where = (
                f"first at t = {first.time:.4g} s (link {first.link + 1}, "
                f"{scenario.obstacles[first.obstacle].name}); deepest "
                f"{deepest.depth:.3g} m at t = {deepest.time:.4g} s"
            )
        checks.append(Check("contacts", float(len(contacts)), tol["contacts"], "contacts", where))
        ours = scenario.obstacle_set.clearance(arm, qD)  # (D, n, O)
        theirs = geom_distances(scene, qD, arm.link_radius)
        diff = np.abs(ours - theirs)
        i, j, k = np.unravel_index(
            int(np.argmax(np.where(np.isnan(diff), np.inf, diff))), diff.shape
        )
        checks.append(
            Check(
                "clearance.agreement",
                float(np.max(diff)),
                tol["clearance.agreement"],
                "m",
                f"t = {td[i]:.4g} s, link {j + 1}, {scenario.obstacles[k].name}",
            )
        )
        clearance = ours.min(axis=2)
    # The planner's constraints, independently of its solver, on the dense grid.
    say("constraints on the dense grid")
    checks += [
        Check("plan." + c.name, c.measured, c.tolerance, c.unit, c.where)
        for c in plan_checks(scenario, basis, trajectory.coefficients)
    ]
    return ValidationReport(
        scenario,
        trajectory,
        checks,
        tau_mj,
        sim,
        contacts,
        td,
        clearance,
        energy,
        time.perf_counter() - t0,
    )
