"""Initial guesses for the solver: inverse-kinematics branches of the goal joined to the
start by minimum-jerk joint motion (detouring around obstacles when the straight motion
would hit one), and inverse kinematics tracked along a path.

The arm is redundant, so the plan's objective has local minima; the planner solves from
several of these guesses and keeps the best feasible plan.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import NDArray

from .._text import vector_text
from ..errors import PlanError
from ..model.arm import PlanarArm
from ..model.ik import ik_branches, solve_ik
from ..motion.profiles import along_path, minimum_jerk, minimum_jerk_blend, with_via
from ..nlp.build import build_problem
from ..nlp.constraints.corridor import default_corner_times
from ..nlp.problem import TrajectoryProblem
from ..spec.scenario import Scenario
from ..spec.task import PathTask, PointToPointTask
from ..world.obstacles import ObstacleSet
from ..world.paths import PolylinePath, TipPath
from .rrt import connect

__all__ = ["Guess", "avoided_obstacles", "detours", "initial_guesses", "track_path"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Guess:
    """An initial joint motion: ``q`` (len(t), n) [rad] at times ``t`` [s], and a label."""

    label: str
    t: Array
    q: Array


def avoided_obstacles(scenario: Scenario) -> ObstacleSet | None:
    """The obstacles to plan around, or None (none, or ``avoid_obstacles`` is false)."""
    if scenario.obstacles and scenario.options.avoid_obstacles:
        return scenario.obstacle_set
    return None


def scenario_problem(scenario: Scenario, extra_times: Sequence[float] = ()) -> TrajectoryProblem:
    """The NLP of ``scenario`` (:func:`~planner.nlp.build.build_problem`) on its samples plus
    ``extra_times`` [s], around the obstacles it asks to avoid."""
    return build_problem(
        scenario.arm,
        scenario.task,
        scenario.options,
        scenario.duration,
        extra_times=extra_times,
        obstacles=avoided_obstacles(scenario),
    )


def initial_guesses(scenario: Scenario) -> list[Guess]:
    """The initial joint motions the planner starts from, at most ``options.starts`` (more
    only to give every IK branch one): one per IK branch of the goal (or per start
    configuration of a path), nearest the start first. With obstacles, goal configurations
    in collision are dropped and motions that would hit an obstacle are replaced by detours
    through sampled via points.

    Raises:
        PlanError: when no guess exists (no IK solution clear of the obstacles).
    """
    if isinstance(scenario.task, PointToPointTask):
        return _point_to_point(scenario, scenario.task)
    return _path(scenario, scenario.task)  # type: ignore[arg-type]


def _is_free(scenario: Scenario, q: Array) -> bool:
    """Whether configuration q (n,) keeps the margin from the obstacles to avoid."""
    obstacles = avoided_obstacles(scenario)
    margin = scenario.options.margin
    return obstacles is None or bool(obstacles.clearance(scenario.arm, q).min() >= margin)


def _motions(scenario: Scenario, q0: Array, q1: Array, label: str, k: int) -> list[Guess]:
    """Up to k motions from q0 to q1: the minimum-jerk one, or detours around obstacles."""
    obstacles = avoided_obstacles(scenario)
    if obstacles is None:
        t, q = minimum_jerk(q0, q1, scenario.duration)
        return [Guess(label, t, q)]
    found = detours(scenario.arm, obstacles, q0, q1, scenario.duration, scenario.options.margin, k)
    return [Guess(label + note, t, q) for t, q, _, note in found]


def _point_to_point(scenario: Scenario, task: PointToPointTask) -> list[Guess]:
    arm, count = scenario.arm, scenario.options.starts
    if task.q_goal is not None:
        return _motions(scenario, task.q_start, task.q_goal, "minimum jerk to q_goal", count)
    free = partial(_is_free, scenario)
    goal, angle = task.goal, task.goal_angle
    branches = ik_branches(arm, goal, task.q_start, 2 * count, angle, keep=free)[:count]  # type: ignore[arg-type]
    if not branches:
        raise PlanError(
            "no inverse-kinematics solution reaches task.goal within the joint limits"
            + (" and clear of the obstacles" if avoided_obstacles(scenario) is not None else "")
        )
    per_branch = max(1, count // len(branches))
    guesses: list[Guess] = []
    for i, qg in enumerate(branches):
        label = f"IK branch {i + 1}, q(T) = {vector_text(qg)} rad"
        guesses += _motions(scenario, task.q_start, qg, label, per_branch)
    return guesses[: max(count, len(branches))]


def _path(scenario: Scenario, task: PathTask) -> list[Guess]:
    arm, count, path = scenario.arm, scenario.options.starts, task.path
    if task.q_start is not None:
        starts = [task.q_start]
    else:
        free = partial(_is_free, scenario)
        starts = ik_branches(arm, path.start, np.zeros(arm.n), 2 * count, keep=free)[:count]
        if not starts:
            raise PlanError(
                "no inverse-kinematics solution puts the tip on the path's start"
                + (" clear of the obstacles" if avoided_obstacles(scenario) is not None else "")
            )
    guesses = []
    for q0 in starts:
        tracked = track_path(arm, path, q0, scenario.duration)
        label = f"path tracked from q(0) = {vector_text(q0)} rad"
        if tracked is None:
            # IK lost the path (a singularity or a limit): fall back to a straight motion
            # to the end; the solver pulls it onto the path.
            ends = ik_branches(arm, path.end, q0, 1)
            if not ends:
                continue
            t, q = minimum_jerk(q0, ends[0], scenario.duration)
            label = f"minimum jerk from q(0) = {vector_text(q0)} rad (tracking failed)"
        else:
            t, q = tracked
        guesses.append(Guess(label, t, q))
    if not guesses:
        raise PlanError("no initial guess reaches the path's end")
    return guesses


def path_timing(path: TipPath, t: Array, duration: float) -> Array:
    """Arc length [m] along ``path`` at times ``t`` [s]: minimum-jerk timing from rest to
    rest, on a polyline between consecutive vertices, the tip at rest at each corner when
    the planner's problem passes it (:func:`~planner.nlp.constraints.corridor.
    default_corner_times`), so the guess turns each corner within the corridor."""
    if isinstance(path, PolylinePath) and len(path.points) > 2:
        seg = np.linalg.norm(np.diff(path.points, axis=0), axis=1)
        arc = np.r_[0.0, np.cumsum(seg)]
        knots = np.r_[0.0, default_corner_times(path, duration), duration]
    else:
        arc, knots = np.array([0.0, path.length]), np.array([0.0, duration])
    i = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
    s = (t - knots[i]) / (knots[i + 1] - knots[i])
    return arc[i] + (arc[i + 1] - arc[i]) * minimum_jerk_blend(np.clip(s, 0.0, 1.0))


def track_path(
    arm: PlanarArm, path: TipPath, q_start: Array, duration: float, count: int = 61
) -> tuple[Array, Array] | None:
    """Joint motion whose tip follows ``path`` with the timing of :func:`path_timing`, by IK
    at ``count`` points each seeded with the previous solution: (t, q), or None if IK fails
    on the way."""
    t = np.linspace(0.0, duration, count)
    pts = path.point(path_timing(path, t, duration))
    qs = [np.asarray(q_start, dtype=float)]
    for p in pts[1:]:
        q = solve_ik(arm, p, qs[-1])
        if q is None or np.max(np.abs(q - qs[-1])) > 1.0:
            return None
        qs.append(q)
    return t, np.array(qs)


def detours(
    arm: PlanarArm,
    obstacles: ObstacleSet,
    q0: Array,
    q1: Array,
    duration: float,
    required: float,
    count: int,
    candidates: int = 96,
) -> list[tuple[Array, Array, float, str]]:
    """Up to ``count`` collision-avoiding motions from q0 to q1: the straight minimum-jerk
    motion if it keeps ``required`` clearance [m], else via points found by a quick
    sampling search in joint space around its midpoint (offsets of growing size, seeded
    deterministically), ranked by how much they penetrate and then by the detour's size.
    Each entry is (t, q, penetration, label) with penetration the summed clearance shortfall
    [m] over 41 sample times."""
    t, q = minimum_jerk(q0, q1, duration, 41)
    shortfall = np.maximum(required - obstacles.nearest_clearance(arm, q, required), 0.0).sum()
    if shortfall == 0.0:
        return [(t, q, 0.0, "")]
    rng = np.random.default_rng(2024)
    mid = 0.5 * (np.asarray(q0) + np.asarray(q1))
    scales = np.repeat([0.25, 0.5, 1.0, 1.5], candidates // 4)
    offsets = rng.normal(size=(len(scales), arm.n)) * scales[:, None]
    vias = mid + offsets
    t, qs = with_via(q0, q1, vias, duration, 41)  # (C, 41, n)
    c = obstacles.nearest_clearance(arm, qs, required)  # (C, 41, n)
    pen = np.maximum(required - c, 0.0).sum(axis=(1, 2))
    size = np.abs(offsets).sum(axis=1)
    order = np.lexsort((size, pen))
    out = [
        (
            t,
            qs[i],
            float(pen[i]),
            f", detour via {vector_text(vias[i])} rad"
            + (" (this initial guess itself still collides)" if pen[i] > 0 else ""),
        )
        for i in order[:count]
    ]
    if pen[order[0]] > 0:
        # No single via point clears the obstacles: search joint space for a free path,
        # with room to spare for the smoothing that fitting it into the basis does.
        spare = 0.5 * max(arm.link_radius, 0.01 * arm.reach)
        path = connect(arm, obstacles, q0, q1, required + spare)
        if path is not None:
            tp, qp = along_path(path, duration, 81)
            out.insert(0, (tp, qp, 0.0, f", sampled joint-space path ({len(path)} waypoints)"))
    return out[:count]
