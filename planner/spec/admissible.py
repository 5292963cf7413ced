"""Checks that a task can be attempted at all, made when a scenario is read: goals and paths
within the arm's workspace, start and goal configurations within the joint limits and clear
of the obstacles. Each failure is a :class:`~planner.errors.ScenarioError` naming the key."""

from __future__ import annotations

import math

import numpy as np
import shapely

from ..errors import ScenarioError
from ..model.arm import PlanarArm
from ..model.kinematics import tip_position
from ..world.obstacles import ObstacleSet
from ..world.paths import TipPath
from .options import PlannerOptions
from .task import PathTask, PointToPointTask, Task
from .toml_table import shown

__all__ = [
    "check_clear",
    "check_joint_limits",
    "check_path_in_workspace",
    "check_reach",
    "check_start_on_path",
]


def check_reach(arm: PlanarArm, point: np.ndarray, key: str) -> None:
    """``point`` (2,) [m] lies between the arm's inner reach and its reach."""
    d = float(np.linalg.norm(point - arm.base))
    if d > arm.reach:
        raise ScenarioError(
            f"{key} is out of reach: ({point[0]:.6g}, {point[1]:.6g}) m is "
            f"{d:.6g} m from the base, the arm reaches {arm.reach:.6g} m"
        )
    if d < arm.inner_reach:
        raise ScenarioError(
            f"{key} is out of reach: ({point[0]:.6g}, {point[1]:.6g}) m is "
            f"{d:.6g} m from the base, closer than the arm's inner reach "
            f"{arm.inner_reach:.6g} m"
        )


def check_joint_limits(arm: PlanarArm, q: np.ndarray, key: str) -> None:
    """``q`` (n,) [rad] lies within the joint position limits."""
    lo, hi = arm.limits.q_min, arm.limits.q_max
    for j, v in enumerate(q):
        if (lo is not None and v < lo[j]) or (hi is not None and v > hi[j]):
            raise ScenarioError(
                f"{key}[{j}] = {shown(v)} is outside the joint limits "
                f"[{shown(lo[j] if lo is not None else -math.inf)}, "
                f"{shown(hi[j] if hi is not None else math.inf)}]"
            )


def check_path_in_workspace(arm: PlanarArm, path: TipPath) -> None:
    """Every point of ``path`` lies between the inner reach and the reach."""
    pts = path.samples(max(200, int(path.length / max(arm.reach, 1e-12) * 2000)))
    dist = np.linalg.norm(pts - arm.base, axis=1)
    far, near = int(np.argmax(dist)), int(np.argmin(dist))
    if dist[far] > arm.reach or dist[near] < arm.inner_reach:
        i = far if dist[far] > arm.reach else near
        bound = (
            f"beyond the reach {arm.reach:.6g} m"
            if i == far
            else f"inside the inner reach {arm.inner_reach:.6g} m"
        )
        raise ScenarioError(
            f"task.path leaves the workspace: its point ({pts[i][0]:.6g}, "
            f"{pts[i][1]:.6g}) m is {dist[i]:.6g} m from the base, {bound}"
        )


def check_start_on_path(
    arm: PlanarArm, path: TipPath, q_start: np.ndarray, options: PlannerOptions
) -> None:
    """``q_start`` puts the tip within the path tolerance of the path's start."""
    tip = tip_position(arm, q_start)
    off = float(np.linalg.norm(tip - path.start))
    if off > options.path_tolerance:
        raise ScenarioError(
            f"task.q_start is not on the path: it puts the tip at ({tip[0]:.6g}, "
            f"{tip[1]:.6g}) m, {off:.3g} m from the path's start ({path.start[0]:.6g}, "
            f"{path.start[1]:.6g}) m; allowed: planner.path_tolerance = "
            f"{options.path_tolerance:.3g} m"
        )


def check_clear(
    arm: PlanarArm, task: Task, options: PlannerOptions, obstacles: ObstacleSet
) -> None:
    """Refuse a start, a goal or a path that is already in collision (or closer than the
    margin): no plan could avoid it."""
    if task.q_start is not None:
        _configuration_clear(arm, task.q_start, "task.q_start", options.margin, obstacles)
    if isinstance(task, PointToPointTask):
        if task.q_goal is not None:
            _configuration_clear(arm, task.q_goal, "task.q_goal", options.margin, obstacles)
        else:
            _points_clear(arm, np.asarray(task.goal)[None], "task.goal", options, obstacles)
    elif isinstance(task, PathTask):
        _points_clear(arm, task.path.samples(400), "task.path", options, obstacles)


def _configuration_clear(
    arm: PlanarArm, q: np.ndarray, key: str, margin: float, obstacles: ObstacleSet
) -> None:
    names = [o.name for o in obstacles.obstacles]
    c = obstacles.clearance(arm, q)  # (n, O)
    link, k = np.unravel_index(int(np.argmin(c)), c.shape)
    worst = float(c[link, k])
    if worst < margin:
        what = (
            f"inside {names[k]} by {-worst:.3g} m"
            if worst < 0
            else f"{worst:.3g} m from {names[k]}, less than planner.margin = {margin:.3g} m"
        )
        raise ScenarioError(
            f"{key} puts link {link + 1} {what} (clearance beyond the link "
            f"radius {arm.link_radius:.3g} m)"
        )


def _points_clear(
    arm: PlanarArm, pts: np.ndarray, key: str, options: PlannerOptions, obstacles: ObstacleSet
) -> None:
    """The tip at the points ``pts`` (P, 2) [m] (a goal, or samples of a path) keeps the link
    radius plus the margin from every obstacle."""
    need = arm.link_radius + options.margin
    for o in obstacles.obstacles:
        poly = shapely.Polygon(o.vertices)
        d = shapely.distance(shapely.points(pts), poly)
        inside = shapely.contains_xy(poly, pts[:, 0], pts[:, 1])
        if not (inside.any() or np.any(d < need)):
            continue
        i = int(np.argmax(inside)) if inside.any() else int(np.argmin(d))
        at = f"({pts[i][0]:.6g}, {pts[i][1]:.6g}) m"
        if key == "task.goal":
            what = f"{key} {at} is " + ("inside" if inside[i] else f"{d[i]:.3g} m from")
            what += f" {o.name}"
        else:
            what = f"{key} " + ("passes through" if inside[i] else f"comes within {d[i]:.3g} m of")
            what += f" {o.name} at {at}"
        too_near = f", less than the link radius plus planner.margin, {need:.3g} m"
        raise ScenarioError(what + ("" if inside[i] else too_near))
