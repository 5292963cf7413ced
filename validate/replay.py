"""Replaying a plan in MuJoCo and checking it: every check, its measurement, its tolerance.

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
* ``mujoco.warnings`` -- how many warnings MuJoCo gave (instabilities, bad values): none
  may (the first is in ``where``).
* ``plan.*`` -- the planner's own dense re-check run again on the file (goal or path, every
  limit, and when the plan avoids obstacles its certified clearance and the exact test): not
  independent of the planner (:mod:`.report`).

NaN never passes: every comparison is ``measured <= tolerance``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import simpson

from planner import (
    Check,
    Scenario,
    Trajectory,
    inverse_dynamics,
    kinetic_energy,
    potential_energy,
)
from planner.errors import ScenarioError
from planner.solve.recheck import dense_times, plan_checks
from planner.world.obstacles import Contact

from . import mujoco_log
from .contacts import contact_scan, geom_distances
from .forward import Simulation, simulate
from .inverse import MujocoInverse
from .loading import parse_scenario
from .report import DEFAULT_TOLERANCES, PLANNER_RECHECK, ValidationReport
from .scene import Scene

__all__ = ["validate"]

Array = NDArray[np.float64]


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
    checks = _file_checks(scenario, trajectory, tol)
    td = dense_times(trajectory.duration, trajectory.samples, scenario.options.dense_factor)
    basis = trajectory.basis_object()
    dense = basis.evaluate(trajectory.coefficients, td)
    contacts: list[Contact] = []
    clearance = None
    with mujoco_log.collect() as warnings:
        say("torques against mj_inverse")
        torque, tau_mj = _torque_checks(scenario, trajectory, td, dense, tol)
        say("forward simulation (RK4)")
        sim = simulate(scenario.arm, trajectory)
        energy = _energy(scenario, trajectory, sim)
        checks += torque + _forward_checks(trajectory, sim, energy, tol)
        if scenario.obstacles:
            say("contacts and distances in MuJoCo")
            obstacle, contacts, clearance = _obstacle_checks(scenario, dense[0], td, tol)
            checks += obstacle
    first = f"first: {warnings[0]}" if warnings else ""
    checks.append(
        Check("mujoco.warnings", float(len(warnings)), tol["mujoco.warnings"], "warnings", first)
    )
    say("constraints on the dense grid")
    checks += [
        Check(PLANNER_RECHECK + c.name, c.measured, c.tolerance, c.unit, c.where)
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
    """The sections in which the scenario embedded in a file differs from ``given``."""
    try:
        planned = parse_scenario(text, name=given.name, source_path=given.path)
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


def _file_checks(
    scenario: Scenario, trajectory: Trajectory, tol: Mapping[str, float]
) -> list[Check]:
    """The file against the scenario and against its own basis."""
    arm = scenario.arm
    checks: list[Check] = []
    if trajectory.scenario_text:
        diffs = _scenario_differences(scenario, trajectory.scenario_text)
        checks.append(
            Check(
                "scenario.match",
                float(len(diffs)),
                0.0,
                "difference" if len(diffs) == 1 else "differences",
                ", ".join(diffs),
            )
        )
    T, t = trajectory.duration, trajectory.t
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
    return checks


def _torque_checks(
    scenario: Scenario,
    trajectory: Trajectory,
    td: Array,
    dense: tuple[Array, Array, Array],
    tol: Mapping[str, float],
) -> tuple[list[Check], Array]:
    """The file's torques and the planner's on the dense grid against ``mj_inverse``;
    also MuJoCo's torques at the samples (N, n) [N m]."""
    arm = scenario.arm
    inv = MujocoInverse.of_arm(arm)
    tau_mj = inv.torques(trajectory.q, trajectory.qd, trajectory.qdd)
    tauD = inverse_dynamics(arm, *dense)
    tauD_mj = inv.torques(*dense)
    checks = [
        Check(
            "torque.samples",
            _relative(trajectory.tau, tau_mj),
            tol["torque.samples"],
            "",
            _where(trajectory.t, trajectory.tau - tau_mj, "N m"),
        ),
        Check(
            "torque.dense",
            _relative(tauD, tauD_mj),
            tol["torque.dense"],
            "",
            _where(td, tauD - tauD_mj, "N m"),
        ),
    ]
    return checks, tau_mj


def _energy(scenario: Scenario, trajectory: Trajectory, sim: Simulation) -> dict[str, float]:
    """The actuators' work [J] in the plan and in the simulation. On a frictionless arm the
    net work is the change of mechanical energy, exactly; the work in absolute value is
    integrated by Simpson's rule on the simulation's steps."""
    arm, T = scenario.arm, trajectory.duration
    ends = trajectory.evaluate(np.array([0.0, T]))
    E = kinetic_energy(arm, ends[0], ends[1]) + potential_energy(arm, ends[0])
    ts = np.linspace(0.0, T, sim.steps + 1)
    qS, qdS, qddS = trajectory.evaluate(ts)
    plan_abs = float(
        simpson(np.sum(np.abs(qdS * inverse_dynamics(arm, qS, qdS, qddS)), axis=1), dx=ts[1])
    )
    return {
        "plan_work": float(E[1] - E[0]),
        "plan_abs_work": plan_abs,
        "sim_work": sim.work,
        "sim_abs_work": sim.abs_work,
    }


def _forward_checks(
    trajectory: Trajectory, sim: Simulation, energy: dict[str, float], tol: Mapping[str, float]
) -> list[Check]:
    """Tracking, feedback share and work of the forward simulation."""
    err = np.abs(sim.q - trajectory.q)
    plan_work, sim_work = energy["plan_work"], energy["sim_work"]
    return [
        Check(
            "forward.tracking",
            float(np.nanmax(err)) if np.all(np.isfinite(err)) else np.nan,
            tol["forward.tracking"],
            "rad",
            _where(trajectory.t, err),
        ),
        Check("forward.feedback", sim.feedback_fraction, tol["forward.feedback"], ""),
        Check(
            "energy",
            abs(sim_work - plan_work) / max(energy["plan_abs_work"], 1e-300),
            tol["energy"],
            "",
            f"plan {plan_work:.6g} J, simulation {sim_work:.6g} J",
        ),
    ]


def _obstacle_checks(
    scenario: Scenario, qD: Array, td: Array, tol: Mapping[str, float]
) -> tuple[list[Check], list[Contact], Array]:
    """MuJoCo's contacts on the dense grid, and its distances against the planner's
    clearance; also the least clearance per link (D, n) [m] for the plots."""
    arm, names = scenario.arm, [o.name for o in scenario.obstacles]
    scene = Scene.build(arm, scenario.obstacles)
    contacts = contact_scan(scene, qD, td)
    where = ""
    if contacts:
        first = contacts[0]
        deepest = max(contacts, key=lambda c: c.depth)
        where = (
            f"first at t = {first.time:.4g} s (link {first.link + 1}, "
            f"{names[first.obstacle]}); deepest "
            f"{deepest.depth:.3g} m at t = {deepest.time:.4g} s"
        )
    ours = scenario.obstacle_set.clearance(arm, qD)  # (D, n, O)
    theirs = geom_distances(scene, qD, arm.link_radius)
    diff = np.abs(ours - theirs)
    i, j, k = np.unravel_index(int(np.argmax(np.where(np.isnan(diff), np.inf, diff))), diff.shape)
    checks = [
        Check("contacts", float(len(contacts)), tol["contacts"], "contacts", where),
        Check(
            "clearance.agreement",
            float(np.max(diff)),
            tol["clearance.agreement"],
            "m",
            f"t = {td[i]:.4g} s, link {j + 1}, {names[k]}",
        ),
    ]
    return checks, contacts, ours.min(axis=2)
