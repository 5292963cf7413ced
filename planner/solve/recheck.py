"""Independent re-checks of a plan on a dense time grid.

These do not use the solver's constraint machinery: they evaluate the trajectory from its
basis on a grid ``dense_factor`` times finer than the samples, recompute torques, tip
positions and path distances from scratch, and compare each with its bound. The planner uses
them to find violations between samples (and refine there); validation reports them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..check import Check
from ..model.arm import PlanarArm
from ..model.dynamics import inverse_dynamics
from ..model.kinematics import tip_angle, tip_position
from ..motion.basis import TrajectoryBasis
from ..spec.options import PlannerOptions
from ..spec.scenario import Scenario
from ..spec.task import PathTask, PointToPointTask, Task
from ..world.certify import certify_clearance

__all__ = ["check_motion", "dense_times", "obstacle_checks", "plan_checks"]

Array = NDArray[np.float64]

#: Boundary conditions are eliminated exactly, so they hold to round-off: 1e-9 in their units.
BOUNDARY_TOL = 1e-9


def dense_times(duration: float, samples: int, factor: int) -> Array:
    """The grid ``factor`` times denser than the samples, both ends included."""
    return np.linspace(0.0, duration, factor * (samples - 1) + 1)


def _peaks(t: Array, excess: Array, tol: float, limit: int = 12) -> tuple[float, ...]:
    """Times of the largest local maxima of ``excess`` that exceed ``tol``."""
    over = excess > tol
    if not over.any():
        return ()
    e = np.where(over, excess, -np.inf)
    left = np.r_[-np.inf, e[:-1]]
    right = np.r_[e[1:], -np.inf]
    idx = np.flatnonzero(over & (e >= left) & (e >= right))
    idx = idx[np.argsort(-excess[idx])][:limit]
    return tuple(float(x) for x in t[np.sort(idx)])


def _worst(name: str, t: Array, excess: Array, tol: float, unit: str) -> Check:
    """A check of an excess over time, (len(t),) or (len(t), n) per joint."""
    e = np.where(np.isnan(excess), np.inf, excess)
    flat = e.reshape(len(t), -1)
    k = int(np.argmax(flat.max(axis=0)))
    i = int(np.argmax(flat[:, k]))
    where = f"t = {t[i]:.4g} s" + (f", joint {k + 1}" if excess.ndim == 2 else "")
    times = _peaks(t, flat.max(axis=1), tol)
    return Check(name, float(flat[i, k]), tol, unit, where, times)


def check_motion(
    arm: PlanarArm,
    task: Task,
    options: PlannerOptions,
    basis: TrajectoryBasis,
    coefficients: Array,
) -> list[Check]:
    """Every constraint of the plan re-checked on the dense grid: boundary conditions, the
    goal or the path, and each joint limit (obstacles: :func:`obstacle_checks`)."""
    T = basis.duration
    t = dense_times(T, options.samples, options.dense_factor)
    q, qd, qdd = basis.evaluate(coefficients, t)
    tip = tip_position(arm, q)
    checks = _boundary_checks(task, options, q, qd, qdd)
    if isinstance(task, PointToPointTask):
        checks += _goal_checks(arm, task, options, q, tip)
    elif isinstance(task, PathTask):
        checks += _path_checks(arm, task, options, t, tip)
    checks += _limit_checks(arm, options, t, q, qd, qdd)
    return checks


def _boundary(name: str, value: Array, target: Array | float, unit: str) -> Check:
    """A condition eliminated exactly, so holding to round-off (:data:`BOUNDARY_TOL`)."""
    err = float(np.max(np.abs(value - target)))
    return Check(name, err if np.isfinite(err) else np.inf, BOUNDARY_TOL, unit)


def _boundary_checks(
    task: Task, options: PlannerOptions, q: Array, qd: Array, qdd: Array
) -> list[Check]:
    checks = []
    if task.q_start is not None:
        checks.append(_boundary("start.q", q[0], task.q_start, "rad"))
    checks.append(_boundary("start.qd", qd[0], 0.0, "rad/s"))
    checks.append(_boundary("end.qd", qd[-1], 0.0, "rad/s"))
    if options.rest_acceleration:
        checks.append(_boundary("start.qdd", qdd[0], 0.0, "rad/s^2"))
        checks.append(_boundary("end.qdd", qdd[-1], 0.0, "rad/s^2"))
    return checks


def _goal_checks(
    arm: PlanarArm, task: PointToPointTask, options: PlannerOptions, q: Array, tip: Array
) -> list[Check]:
    if task.q_goal is not None:
        return [_boundary("goal.q", q[-1], task.q_goal, "rad")]
    err = float(np.linalg.norm(tip[-1] - task.goal))
    checks = [Check("goal.tip", err, options.feasibility_tolerance * arm.reach, "m")]
    target = task.goal_angle_target()
    if target is not None:
        checks.append(_boundary("goal.angle", tip_angle(arm, q[-1]), target, "rad"))
    return checks


def _path_checks(
    arm: PlanarArm, task: PathTask, options: PlannerOptions, t: Array, tip: Array
) -> list[Check]:
    path = task.path
    tol_feas = options.feasibility_tolerance
    sigma, dist = path.project(tip)
    tol = options.path_tolerance
    start_tol = tol if task.q_start is not None else tol_feas * arm.reach
    # Backwards motion: how far the projection falls behind its running maximum.
    back = np.maximum.accumulate(sigma) - sigma
    return [
        _worst("path.deviation", t, dist, tol * (1 + tol_feas), "m"),
        Check("path.start", float(np.linalg.norm(tip[0] - path.start)), start_tol, "m"),
        Check("path.end", float(np.linalg.norm(tip[-1] - path.end)), tol_feas * arm.reach, "m"),
        _worst("path.backtrack", t, back, tol, "m"),
    ]


def _limit_checks(
    arm: PlanarArm, options: PlannerOptions, t: Array, q: Array, qd: Array, qdd: Array
) -> list[Check]:
    lim = arm.limits
    tol_feas = options.feasibility_tolerance
    checks: list[Check] = []
    for name, values, lo, hi, unit in (
        ("limits.q", q, lim.q_min, lim.q_max, "rad"),
        ("limits.qd", qd, None if lim.qd_max is None else -lim.qd_max, lim.qd_max, "rad/s"),
        ("limits.qdd", qdd, None if lim.qdd_max is None else -lim.qdd_max, lim.qdd_max, "rad/s^2"),
    ):
        if lo is None and hi is None:
            continue
        checks.append(_limit(name, t, values, lo, hi, unit, tol_feas))
    if lim.tau_max is not None:
        tau = inverse_dynamics(arm, q, qd, qdd)
        checks.append(_limit("limits.tau", t, tau, -lim.tau_max, lim.tau_max, "N m", tol_feas))
    return checks


def obstacle_checks(scenario: Scenario, basis: TrajectoryBasis, C: Array) -> list[Check]:
    """The dense obstacle checks of a motion with coefficients C (K, n): the exact
    ray-casting test on the dense grid (and every bisection point), and the clearance
    certified between them (:func:`planner.world.certify.certify_clearance`)."""
    obstacles = scenario.obstacle_set
    opts = scenario.options
    t = dense_times(scenario.duration, opts.samples, opts.dense_factor)
    sw = certify_clearance(obstacles, scenario.arm, basis, C, t, opts.margin)
    where = f"t = {sw.time:.4g} s, link {sw.link + 1}, {obstacles.obstacles[sw.obstacle].name}"
    hits = sw.crossings
    return [
        Check("clearance", opts.margin - sw.minimum, 0.0, "m", where, sw.low),
        Check(
            "collisions",
            float(len(hits)),
            0.0,
            "times",
            f"first at t = {hits[0]:.4g} s" if hits else "",
            hits[:12],
        ),
    ]


def plan_checks(scenario: Scenario, basis: TrajectoryBasis, C: Array) -> list[Check]:
    """Every constraint of ``scenario`` re-checked on the dense grid for the motion with
    coefficients C (K, n): :func:`check_motion`, and :func:`obstacle_checks` when the plan
    is to avoid obstacles."""
    checks = check_motion(scenario.arm, scenario.task, scenario.options, basis, C)
    if scenario.obstacles and scenario.options.avoid_obstacles:
        checks += obstacle_checks(scenario, basis, C)
    return checks


def _limit(
    name: str,
    t: Array,
    values: Array,
    lo: Array | None,
    hi: Array | None,
    unit: str,
    tol_feas: float,
) -> Check:
    """A joint limit: the excess over the bound relative to each joint's bound, reported in
    the bound's units for the worst joint."""
    n = values.shape[1]
    lo = np.full(n, -np.inf) if lo is None else np.asarray(lo)
    hi = np.full(n, np.inf) if hi is None else np.asarray(hi)
    with np.errstate(invalid="ignore"):
        excess = np.maximum(values - hi, lo - values)
    bound = np.maximum(
        np.where(np.isfinite(hi), np.abs(hi), 0.0), np.where(np.isfinite(lo), np.abs(lo), 0.0)
    )
    rel = excess / np.where(bound > 0, bound, 1.0)
    c = _worst(name, t, rel, tol_feas, "")
    k = int(np.nanargmax(np.where(np.isnan(rel), np.inf, rel).max(axis=0)))
    scale = bound[k] if bound[k] > 0 else 1.0
    return Check(name, c.measured * scale, tol_feas * scale, unit, c.where, c.times)
