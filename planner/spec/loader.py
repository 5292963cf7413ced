"""Scenario files (TOML): load, validate everything, build a :class:`~.scenario.Scenario`.

Every key is checked before any solve: unknown keys, wrong types, wrong list lengths, NaN or
inf, unknown names, a goal out of reach, a path leaving the workspace, a start off the path,
a start or goal in collision (:mod:`.admissible`). Each problem raises
:class:`~planner.errors.ScenarioError` naming the key path and saying what is allowed, e.g.
``arm.masses[1] must be > 0, got -1.0``. The keys are documented in ``scenarios/README.md``.

``[arm] mjcf = "FILE.xml"`` (with an optional ``body``) takes the arm's keys from an MJCF
file through an ``arm_reader(path, body) -> dict`` the caller supplies (the planner reads
no MuJoCo files; ``validate.load_scenario`` supplies one); ``path`` is relative to the
scenario file, and keys given in ``[arm]`` and ``[arm.limits]`` override the file's.
"""

from __future__ import annotations

import os
import tomllib
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ArmError, ScenarioError
from ..fileio import read_text
from ..model.arm import JointLimits, PlanarArm
from ..ranges import LIMITS
from ..world.obstacles import ObstacleSet, parse_obstacles
from ..world.paths import ArcPath, LinePath, PolylinePath, TipPath
from .admissible import (
    check_clear,
    check_joint_limits,
    check_path_in_workspace,
    check_reach,
    check_start_on_path,
)
from .options import PlannerOptions
from .scenario import Scenario, check_obstacle_sizes
from .task import PathTask, PointToPointTask, Task
from .toml_table import Table, points_value, shown

__all__ = ["ArmReader", "load_scenario", "parse_scenario"]

#: Reads an arm from an MJCF file: ``(path, body or None) -> [arm] keys``.
ArmReader = Callable[[str, str | None], dict[str, Any]]

_TOP = ("name", "duration", "arm", "task", "planner", "obstacles")
_ARM = (
    "lengths",
    "masses",
    "com_fractions",
    "inertias",
    "link_radius",
    "gravity",
    "base",
    "limits",
    "mjcf",
    "body",
)
_LIMITS = ("q_min", "q_max", "qd_max", "qdd_max", "tau_max")
_TASK = ("type", "q_start", "goal", "goal_angle", "q_goal", "path")
_PATH = {
    "line": ("type", "start", "end"),
    "polyline": ("type", "points"),
    "arc": ("type", "center", "radius", "start_angle", "end_angle"),
}


#: The largest scenario file read [bytes].
MAX_FILE = 8 * 2**20


def load_scenario(path: str | Path, arm_reader: ArmReader | None = None) -> Scenario:
    """Read and validate a scenario file (a regular file of UTF-8 TOML, at most 8 MiB);
    errors are prefixed with the file's path (``arm_reader`` as for :func:`parse_scenario`)."""
    p = Path(path)
    text = read_text(p, ScenarioError, "scenario file (.toml)", MAX_FILE)
    try:
        return parse_scenario(text, name=p.stem, source_path=str(p), arm_reader=arm_reader)
    except ScenarioError as exc:
        raise ScenarioError(f"{p}: {exc}") from None


def parse_scenario(
    text: str,
    name: str = "scenario",
    source_path: str = "",
    arm_reader: ArmReader | None = None,
) -> Scenario:
    """A scenario from TOML text (``name`` is used when the text has no ``name`` key;
    ``arm_reader`` reads ``arm.mjcf``, relative to ``source_path``'s folder)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"invalid TOML: {exc}") from None
    top = Table(data, "", _TOP)
    scenario_name = top.string("name", name)
    duration = top.number("duration", required=True, check=lambda x: x > 0, allowed="> 0 [s]")
    try:
        arm_table = top.table("arm", _ARM, required=True)
        arm = _arm(_from_mjcf(arm_table, arm_reader, source_path))  # type: ignore[arg-type]
    except ArmError as exc:
        raise ScenarioError(str(exc)) from None
    options = _options(top.table("planner", tuple(f.name for f in fields(PlannerOptions))))
    task = _task(top.table("task", _TASK, required=True), arm, options)  # type: ignore[arg-type]
    raw_obstacles = top.raw("obstacles")
    obstacles = () if raw_obstacles is None else parse_obstacles(raw_obstacles)
    # Sizes first: the start's clearance check builds every convex piece.
    check_obstacle_sizes(obstacles)
    if obstacles and options.avoid_obstacles:
        check_clear(arm, task, options, ObstacleSet(obstacles))
    return Scenario(
        scenario_name,
        duration,  # type: ignore[arg-type]
        arm,
        task,
        options,
        obstacles,
        source=text,
        path=source_path,
    )


def _from_mjcf(t: Table, arm_reader: ArmReader | None, source_path: str) -> Table:
    """``[arm]`` with the keys of its ``mjcf`` file under the ones it gives itself."""
    if not t.has("mjcf"):
        if t.has("body"):
            raise ScenarioError("arm.body names the chain's root body in arm.mjcf; give arm.mjcf")
        return t
    mjcf, body = t.raw("mjcf"), t.raw("body")
    for key, v in (("mjcf", mjcf), ("body", body)):
        if v is not None and (not isinstance(v, str) or not v.strip()):
            raise ScenarioError(f"arm.{key} must be a non-empty string, got {shown(v)}")
    if arm_reader is None:
        raise ScenarioError(
            "arm.mjcf needs an MJCF reader: load the scenario with validate.load_scenario "
            "(the planner reads no MuJoCo files)"
        )
    # Joined, not normalised: "scenarios/../models" must follow a symlinked folder as the
    # operating system does.
    path = mjcf if os.path.isabs(mjcf) else os.path.join(os.path.dirname(source_path), mjcf)
    keys = dict(arm_reader(path, body))
    given = {k: v for k, v in t.data.items() if k not in ("mjcf", "body")}
    merged = {**keys, **given}
    if isinstance(keys.get("limits"), dict) and isinstance(given.get("limits"), dict):
        merged["limits"] = {**keys["limits"], **given["limits"]}
    return Table(merged, t.path, t.known)


def _arm(t: Table) -> PlanarArm:
    lengths = t.vector("lengths", required=True)
    n = len(lengths)  # type: ignore[arg-type]
    if n == 0:
        raise ScenarioError("arm.lengths must have at least one entry (one per link)")
    most = int(LIMITS["arm.links"].high)
    if n > most:
        raise ScenarioError(f"arm.lengths must have at most {most} entries (links), got {n}")

    def per_joint(name: str, table: Table = t, allow_inf: bool = False) -> np.ndarray | None:
        v = table.raw(name)
        if v is None:
            return None
        if isinstance(v, list) and len(v) != n:
            raise ScenarioError(
                f"{table.key(name)} must have {n} entries (one per joint), got {len(v)}"
            )
        return table.vector(name, allow_inf=allow_inf)

    masses = per_joint("masses")
    if masses is None:
        raise ScenarioError("arm.masses is required")
    lim_t = t.table("limits", _LIMITS)
    limits = JointLimits()
    if lim_t is not None:
        limits = JointLimits(**{k: per_joint(k, lim_t, allow_inf=True) for k in _LIMITS})
    return PlanarArm(
        lengths=lengths,  # type: ignore[arg-type]
        masses=masses,
        com_fractions=per_joint("com_fractions"),
        inertias=per_joint("inertias"),
        link_radius=t.number("link_radius", 0.0, check=lambda x: x >= 0, allowed=">= 0"),  # type: ignore[arg-type]
        gravity=t.number(  # type: ignore[arg-type]
            "gravity", 9.81, check=lambda x: x >= 0, allowed=">= 0 (it acts along -y)"
        ),
        base=t.vector("base", 2) if t.has("base") else np.zeros(2),  # type: ignore[arg-type]
        limits=limits,
    )


def _options(t: Table | None) -> PlannerOptions:
    """The ``[planner]`` table: its values go to :class:`PlannerOptions` as written, which
    checks each against its rule (:mod:`.options`)."""
    if t is None:
        return PlannerOptions()
    return PlannerOptions(**t.data)


def _path(t: Table) -> TipPath:
    kind = t.data.get("type")
    if kind not in _PATH:
        raise ScenarioError(
            f"task.path.type must be one of 'line', 'polyline', 'arc', got {shown(kind)}"
        )
    t = Table(t.data, t.path, _PATH[kind])
    if kind == "line":
        a, b = t.vector("start", 2, required=True), t.vector("end", 2, required=True)
        if np.allclose(a, b, rtol=0, atol=0):  # type: ignore[arg-type]
            raise ScenarioError("task.path.start and task.path.end must differ")
        return LinePath(a, b)  # type: ignore[arg-type]
    if kind == "polyline":
        pts = points_value(t.raw("points", True), "task.path.points", 2)
        for i in range(len(pts) - 1):
            if np.array_equal(pts[i], pts[i + 1]):
                raise ScenarioError(f"task.path.points[{i}] and [{i + 1}] must differ")
        return PolylinePath(pts)
    center = t.vector("center", 2, required=True)
    radius = t.number("radius", required=True, check=lambda x: x > 0, allowed="> 0")
    a0 = t.number("start_angle", required=True)
    a1 = t.number("end_angle", required=True)
    return ArcPath(center, radius, a0, a1)  # type: ignore[arg-type]


def _task(t: Table, arm: PlanarArm, options: PlannerOptions) -> Task:
    kind = t.choice("type", None, ("point_to_point", "path"), required=True)
    q_start = t.vector("q_start", arm.n)
    if q_start is not None:
        check_joint_limits(arm, q_start, "task.q_start")
    if kind == "point_to_point":
        return _point_to_point(t, arm, q_start)
    for key in ("goal", "goal_angle", "q_goal"):
        if t.has(key):
            raise ScenarioError(
                f"task.{key} belongs to task.type = 'point_to_point'; a path "
                "task ends at the path's end"
            )
    pt = t.table("path", tuple(sorted({k for v in _PATH.values() for k in v})), required=True)
    path = _path(pt)  # type: ignore[arg-type]
    check_path_in_workspace(arm, path)
    if q_start is not None:
        check_start_on_path(arm, path, q_start, options)
    return PathTask(path=path, q_start=q_start)


def _point_to_point(t: Table, arm: PlanarArm, q_start: np.ndarray | None) -> PointToPointTask:
    if t.has("path"):
        raise ScenarioError("task.path belongs to task.type = 'path'")
    if q_start is None:
        raise ScenarioError("task.q_start is required for task.type = 'point_to_point'")
    goal, q_goal = t.vector("goal", 2), t.vector("q_goal", arm.n)
    if (goal is None) == (q_goal is None):
        raise ScenarioError(
            "task needs exactly one of goal (a tip target [x, y] m) and q_goal (joint angles, rad)"
        )
    angle = t.number("goal_angle")
    if angle is not None and goal is None:
        raise ScenarioError("task.goal_angle goes with task.goal, not with task.q_goal")
    if goal is not None:
        check_reach(arm, goal, "task.goal")
    if q_goal is not None:
        check_joint_limits(arm, q_goal, "task.q_goal")
    return PointToPointTask(q_start=q_start, goal=goal, goal_angle=angle, q_goal=q_goal)
