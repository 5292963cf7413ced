"""Scenario files (TOML): load, validate everything, build a :class:`Scenario`.

Every key is checked before any solve: unknown keys, wrong types, wrong list lengths, NaN or
inf, unknown names, a goal out of reach, a path leaving the workspace, a start off the path.
Each problem raises :class:`~planner.errors.ScenarioError` naming the key path and saying
what is allowed, e.g. ``arm.masses[1] must be > 0, got -1.0``. The keys are documented in
``scenarios/README.md``.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from collections.abc import Callable
from dataclasses import fields
from pathlib import Path as FilePath
from typing import Any

import numpy as np
import shapely

from ._checks import real_number
from .arm import JointLimits, PlanarArm
from .errors import ArmError, ScenarioError
from .kinematics import tip_position
from .obstacles import Obstacle, ObstacleSet, parse_obstacles
from .options import BASES, OBJECTIVES, QUADRATURES, PlannerOptions
from .paths import ArcPath, LinePath, Path, PolylinePath
from .scenario_model import Scenario
from .task import PathTask, PointToPointTask

__all__ = ["load_scenario", "parse_scenario"]


def _fmt(x: Any) -> str:
    return repr(float(x)) if isinstance(x, (int, float)) and not isinstance(x, bool) else repr(x)


class _Table:
    """A TOML table being read: typed getters that name the key path, and a final check
    that no key was left unread (an unknown key)."""

    def __init__(self, data: Any, path: str, known: tuple[str, ...]) -> None:
        if not isinstance(data, dict):
            raise ScenarioError(
                f"{path or 'the scenario'} must be a table, got {type(data).__name__}"
            )
        self.data, self.path, self.known = data, path, known
        for key in data:
            if key not in known:
                hint = difflib.get_close_matches(key, known, n=1)
                did = f"; did you mean '{hint[0]}'?" if hint else ""
                where = f"[{path}]" if path else "the top level"
                raise ScenarioError(
                    f"unknown key '{key}' in {where}{did} known keys: {', '.join(known)}"
                )

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, required: bool = False) -> Any:
        if name not in self.data:
            if required:
                raise ScenarioError(f"{self.key(name)} is required")
            return None
        return self.data[name]

    def number(
        self,
        name: str,
        default: float | None = None,
        *,
        required: bool = False,
        check: Callable[[float], bool] | None = None,
        allowed: str = "",
    ) -> float | None:
        v = self.raw(name, required)
        if v is None:
            return default
        return _number(v, self.key(name), check, allowed)

    def integer(self, name: str, default: int, *, minimum: int, maximum: int | None = None) -> int:
        v = self.raw(name)
        if v is None:
            return default
        if isinstance(v, bool) or not isinstance(v, int):
            raise ScenarioError(f"{self.key(name)} must be an integer, got {_fmt(v)}")
        if v < minimum or (maximum is not None and v > maximum):
            rng = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
            raise ScenarioError(f"{self.key(name)} must be an integer {rng}, got {v}")
        return v

    def boolean(self, name: str, default: bool) -> bool:
        v = self.raw(name)
        if v is None:
            return default
        if not isinstance(v, bool):
            raise ScenarioError(f"{self.key(name)} must be true or false, got {_fmt(v)}")
        return v

    def choice(
        self, name: str, default: str | None, options: tuple[str, ...], required: bool = False
    ) -> str | None:
        v = self.raw(name, required)
        if v is None:
            return default
        if not isinstance(v, str) or v not in options:
            raise ScenarioError(
                f"{self.key(name)} must be one of "
                f"{', '.join(repr(o) for o in options)}, got {_fmt(v)}"
            )
        return v

    def string(self, name: str, default: str) -> str:
        v = self.raw(name)
        if v is None:
            return default
        if not isinstance(v, str) or not v.strip():
            raise ScenarioError(f"{self.key(name)} must be a non-empty string, got {_fmt(v)}")
        return v

    def vector(
        self,
        name: str,
        length: int | None = None,
        *,
        required: bool = False,
        allow_inf: bool = False,
    ) -> np.ndarray | None:
        v = self.raw(name, required)
        if v is None:
            return None
        return _vector(v, self.key(name), length, allow_inf)

    def table(self, name: str, known: tuple[str, ...], required: bool = False) -> _Table | None:
        v = self.raw(name, required)
        if v is None:
            return None
        return _Table(v, self.key(name), known)


def _number(
    v: Any,
    key: str,
    check: Callable[[float], bool] | None = None,
    allowed: str = "",
    allow_inf: bool = False,
) -> float:
    x = real_number(v, key, ScenarioError, allow_inf=allow_inf)
    if check is not None and not check(x):
        raise ScenarioError(f"{key} must be {allowed}, got {_fmt(x)}")
    return x


def _vector(v: Any, key: str, length: int | None, allow_inf: bool = False) -> np.ndarray:
    if not isinstance(v, list):
        raise ScenarioError(f"{key} must be a list of numbers, got {_fmt(v)}")
    if length is not None and len(v) != length:
        raise ScenarioError(f"{key} must have {length} entries, got {len(v)}")
    return np.array([_number(x, f"{key}[{i}]", allow_inf=allow_inf) for i, x in enumerate(v)])


def _points(v: Any, key: str, minimum: int) -> np.ndarray:
    if not isinstance(v, list) or len(v) < minimum:
        raise ScenarioError(f"{key} must be a list of at least {minimum} [x, y] points")
    return np.array([_vector(p, f"{key}[{i}]", 2) for i, p in enumerate(v)])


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
)
_LIMITS = ("q_min", "q_max", "qd_max", "qdd_max", "tau_max")
_TASK = ("type", "q_start", "goal", "goal_angle", "q_goal", "path")
_PATH = {
    "line": ("type", "start", "end"),
    "polyline": ("type", "points"),
    "arc": ("type", "center", "radius", "start_angle", "end_angle"),
}


def _arm(t: _Table) -> PlanarArm:
    lengths = t.vector("lengths", required=True)
    n = len(lengths)  # type: ignore[arg-type]
    if n == 0:
        raise ScenarioError("arm.lengths must have at least one entry (one per link)")

    def per_joint(name: str, table: _Table = t, allow_inf: bool = False) -> np.ndarray | None:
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
        lengths=lengths,
        masses=masses,
        com_fractions=per_joint("com_fractions"),
        inertias=per_joint("inertias"),
        link_radius=t.number("link_radius", 0.0, check=lambda x: x >= 0, allowed=">= 0"),
        gravity=t.number(
            "gravity", 9.81, check=lambda x: x >= 0, allowed=">= 0 (it acts along -y)"
        ),
        base=t.vector("base", 2) if t.has("base") else np.zeros(2),
        limits=limits,
    )


def _options(t: _Table | None) -> PlannerOptions:
    d = PlannerOptions()
    if t is None:
        return d
    pos = dict(check=lambda x: x > 0, allowed="> 0")
    opts = PlannerOptions(
        objective=t.choice("objective", d.objective, OBJECTIVES),  # type: ignore[arg-type]
        basis=t.choice("basis", d.basis, BASES),  # type: ignore[arg-type]
        control_points=t.integer("control_points", d.control_points, minimum=6, maximum=200),
        samples=t.integer("samples", d.samples, minimum=5, maximum=20001),
        quadrature=t.choice("quadrature", d.quadrature, QUADRATURES),  # type: ignore[arg-type]
        rest_acceleration=t.boolean("rest_acceleration", d.rest_acceleration),
        path_tolerance=t.number("path_tolerance", d.path_tolerance, **pos),  # type: ignore[arg-type]
        avoid_obstacles=t.boolean("avoid_obstacles", d.avoid_obstacles),
        margin=t.number("margin", d.margin, check=lambda x: x >= 0, allowed=">= 0"),  # type: ignore[arg-type]
        energy_smoothing=t.number("energy_smoothing", d.energy_smoothing, **pos),  # type: ignore[arg-type]
        starts=t.integer("starts", d.starts, minimum=1, maximum=64),
        max_iterations=t.integer("max_iterations", d.max_iterations, minimum=1),
        tolerance=t.number("tolerance", d.tolerance, **pos),  # type: ignore[arg-type]
        feasibility_tolerance=t.number("feasibility_tolerance", d.feasibility_tolerance, **pos),  # type: ignore[arg-type]
        dense_factor=t.integer("dense_factor", d.dense_factor, minimum=10, maximum=1000),
        refinements=t.integer("refinements", d.refinements, minimum=0, maximum=50),
    )
    return opts  # PlannerOptions checks what involves several keys (Simpson's odd samples)


def _path(t: _Table) -> Path:
    kind = t.data.get("type")
    if kind not in _PATH:
        raise ScenarioError(
            f"task.path.type must be one of 'line', 'polyline', 'arc', got {_fmt(kind)}"
        )
    t = _Table(t.data, t.path, _PATH[kind])
    if kind == "line":
        a, b = t.vector("start", 2, required=True), t.vector("end", 2, required=True)
        if np.allclose(a, b, rtol=0, atol=0):  # type: ignore[arg-type]
            raise ScenarioError("task.path.start and task.path.end must differ")
        return LinePath(a, b)  # type: ignore[arg-type]
    if kind == "polyline":
        pts = _points(t.raw("points", True), "task.path.points", 2)
        for i in range(len(pts) - 1):
            if np.array_equal(pts[i], pts[i + 1]):
                raise ScenarioError(f"task.path.points[{i}] and [{i + 1}] must differ")
        return PolylinePath(pts)
    center = t.vector("center", 2, required=True)
    radius = t.number("radius", required=True, check=lambda x: x > 0, allowed="> 0")
    a0 = t.number("start_angle", required=True)
    a1 = t.number("end_angle", required=True)
    if a0 == a1 or abs(a1 - a0) > 2 * math.pi:  # type: ignore[operator]
        raise ScenarioError(
            f"task.path.end_angle must differ from start_angle by at most "
            f"2 pi, got {_fmt(a0)} and {_fmt(a1)}"
        )
    return ArcPath(center, radius, a0, a1)  # type: ignore[arg-type]


def _check_reach(arm: PlanarArm, point: np.ndarray, key: str) -> None:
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


def _check_joint_limits(arm: PlanarArm, q: np.ndarray, key: str) -> None:
    lo, hi = arm.limits.q_min, arm.limits.q_max
    for j, v in enumerate(q):
        if (lo is not None and v < lo[j]) or (hi is not None and v > hi[j]):
            raise ScenarioError(
                f"{key}[{j}] = {_fmt(v)} is outside the joint limits "
                f"[{_fmt(lo[j] if lo is not None else -math.inf)}, "
                f"{_fmt(hi[j] if hi is not None else math.inf)}]"
            )


def _task(t: _Table, arm: PlanarArm, options: PlannerOptions):
    n = arm.n
    kind = t.choice("type", None, ("point_to_point", "path"), required=True)
    q_start = t.vector("q_start", n)
    if q_start is not None:
        _check_joint_limits(arm, q_start, "task.q_start")
    if kind == "point_to_point":
        for key in ("path",):
            if t.has(key):
                raise ScenarioError(f"task.{key} belongs to task.type = 'path'")
        if q_start is None:
            raise ScenarioError("task.q_start is required for task.type = 'point_to_point'")
        goal, q_goal = t.vector("goal", 2), t.vector("q_goal", n)
        if (goal is None) == (q_goal is None):
            raise ScenarioError(
                "task needs exactly one of goal (a tip target [x, y] m) and "
                "q_goal (joint angles, rad)"
            )
        angle = t.number("goal_angle")
        if angle is not None and goal is None:
            raise ScenarioError("task.goal_angle goes with task.goal, not with task.q_goal")
        if goal is not None:
            _check_reach(arm, goal, "task.goal")
        if q_goal is not None:
            _check_joint_limits(arm, q_goal, "task.q_goal")
        return PointToPointTask(q_start=q_start, goal=goal, goal_angle=angle, q_goal=q_goal)
    for key in ("goal", "goal_angle", "q_goal"):
        if t.has(key):
            raise ScenarioError(
                f"task.{key} belongs to task.type = 'point_to_point'; a path "
                "task ends at the path's end"
            )
    pt = t.table("path", tuple(sorted({k for v in _PATH.values() for k in v})), required=True)
    path = _path(pt)  # type: ignore[arg-type]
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
    if q_start is not None:
        tip = tip_position(arm, q_start)
        off = float(np.linalg.norm(tip - path.start))
        if off > options.path_tolerance:
            raise ScenarioError(
                f"task.q_start is not on the path: it puts the tip at ({tip[0]:.6g}, "
                f"{tip[1]:.6g}) m, {off:.3g} m from the path's start ({path.start[0]:.6g}, "
                f"{path.start[1]:.6g}) m; allowed: planner.path_tolerance = "
                f"{options.path_tolerance:.3g} m"
            )
    return PathTask(path=path, q_start=q_start)


def parse_scenario(text: str, name: str = "scenario", source_path: str = "") -> Scenario:
    """A scenario from TOML text (``name`` is used when the text has no ``name`` key)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"invalid TOML: {exc}") from None
    top = _Table(data, "", _TOP)
    scenario_name = top.string("name", name)
    duration = top.number("duration", required=True, check=lambda x: x > 0, allowed="> 0 [s]")
    try:
        arm = _arm(top.table("arm", _ARM, required=True))  # type: ignore[arg-type]
    except ArmError as exc:
        raise ScenarioError(str(exc)) from None
    options = _options(top.table("planner", tuple(f.name for f in fields(PlannerOptions))))
    task = _task(top.table("task", _TASK, required=True), arm, options)  # type: ignore[arg-type]
    obstacles = _obstacles(top.raw("obstacles"), arm)
    if obstacles and options.avoid_obstacles:
        _check_clear(arm, task, options, ObstacleSet(obstacles))
    return Scenario(
        scenario_name,
        duration,
        arm,
        task,
        options,
        obstacles,  # type: ignore[arg-type]
        source=text,
        path=source_path,
    )


def _obstacles(raw: Any, arm: PlanarArm) -> tuple[Obstacle, ...]:
    return () if raw is None else parse_obstacles(raw)


def _check_clear(
    arm: PlanarArm, task: Any, options: PlannerOptions, obstacles: ObstacleSet
) -> None:
    """Refuse a start, a goal or a path that is already in collision (or closer than the
    margin): no plan could avoid it."""
    margin = options.margin
    names = [o.name for o in obstacles.obstacles]

    def config(q: np.ndarray, key: str) -> None:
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

    def points(pts: np.ndarray, key: str) -> None:
        need = arm.link_radius + margin
        for k, o in enumerate(obstacles.obstacles):
            poly = shapely.Polygon(o.vertices)
            d = shapely.distance(shapely.points(pts), poly)
            inside = shapely.contains_xy(poly, pts[:, 0], pts[:, 1])
            if not (inside.any() or np.any(d < need)):
                continue
            i = int(np.argmax(inside)) if inside.any() else int(np.argmin(d))
            at = f"({pts[i][0]:.6g}, {pts[i][1]:.6g}) m"
            if key == "task.goal":
                what = f"{key} {at} is " + ("inside" if inside[i] else f"{d[i]:.3g} m from")
            else:
                what = (
                    f"{key} "
                    + ("passes through" if inside[i] else f"comes within {d[i]:.3g} m of")
                    + f" {names[k]} at {at}"
                )
                raise ScenarioError(
                    what
                    + (
                        ""
                        if inside[i]
                        else f", less than the link radius plus planner.margin, {need:.3g} m"
                    )
                )
            raise ScenarioError(
                f"{what} {names[k]}"
                + (
                    ""
                    if inside[i]
                    else f", less than the link radius plus planner.margin, {need:.3g} m"
                )
            )

    if task.q_start is not None:
        config(task.q_start, "task.q_start")
    if isinstance(task, PointToPointTask):
        if task.q_goal is not None:
            config(task.q_goal, "task.q_goal")
        else:
            points(np.asarray(task.goal)[None], "task.goal")
    else:
        points(task.path.samples(400), "task.path")


def load_scenario(path: str | FilePath) -> Scenario:
    """Read and validate a scenario file."""
    p = FilePath(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{p}: cannot read: {exc}") from None
    try:
        return parse_scenario(text, name=p.stem, source_path=str(p))
    except ScenarioError as exc:
        raise ScenarioError(f"{p}: {exc}") from None
