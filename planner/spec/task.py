"""What the arm has to do: reach a goal (point to point) or follow a path."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._text import vector_text
from ..errors import ScenarioError
from ..ranges import check_range
from ..world.paths import TipPath

__all__ = ["PathTask", "PointToPointTask", "Task", "unwrap_goal_angle"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class PointToPointTask:
    """Rest to rest from ``q_start`` (n,) [rad] to a goal: the tip at ``goal`` (2,) [m]
    (optionally with the last link at absolute angle ``goal_angle`` [rad]), or the joints at
    ``q_goal`` (n,) [rad]. Exactly one of ``goal`` and ``q_goal`` is set."""

    q_start: Array
    goal: Array | None = None
    goal_angle: float | None = None
    q_goal: Array | None = None

    def __post_init__(self) -> None:
        if (self.goal is None) == (self.q_goal is None):
            raise ValueError("a point-to-point task needs exactly one of goal and q_goal")
        if self.goal_angle is not None and self.goal is None:
            raise ValueError("goal_angle goes with a tip goal, not with q_goal")
        for name in ("q_start", "goal", "q_goal"):
            v = getattr(self, name)
            if v is not None:
                object.__setattr__(self, name, _checked(v, f"task.{name}"))
        if self.goal_angle is not None:
            check_range("task.goal_angle", float(self.goal_angle), ScenarioError)

    kind = "point_to_point"

    def goal_angle_target(self) -> float | None:
        """The tip angle to reach at T [rad]: ``goal_angle`` plus the whole turns that bring
        it nearest the start's tip angle (None without a goal angle)."""
        if self.goal_angle is None:
            return None
        return unwrap_goal_angle(self.goal_angle, float(np.sum(self.q_start)))

    def describe(self) -> str:
        if self.q_goal is not None:
            return "joints to " + vector_text(self.q_goal, ".4g") + " rad"
        text = "tip to " + vector_text(self.goal, ".4g") + " m"  # type: ignore[arg-type]
        if self.goal_angle is not None:
            text += f" at {self.goal_angle:.4g} rad"
        return text


@dataclass(frozen=True, eq=False)
class PathTask:
    """The tip along ``path`` from its start to its end, never backwards, within the planner's
    ``path_tolerance``; from rest at ``q_start`` (n,) [rad] or, when that is None, from a rest
    configuration the planner chooses."""

    path: TipPath
    q_start: Array | None = None

    def __post_init__(self) -> None:
        if self.q_start is not None:
            object.__setattr__(self, "q_start", _checked(self.q_start, "task.q_start"))

    kind = "path"

    def describe(self) -> str:
        return "tip along " + self.path.describe()


Task = PointToPointTask | PathTask


def _checked(v: object, key: str) -> Array:
    """``v`` as a read-only float array, each entry within the range of ``key``."""
    a = np.array(v, dtype=float)
    for i, x in enumerate(a.reshape(-1)):
        check_range(f"{key}[]", float(x), ScenarioError, f"{key}[{i}]")
    a.flags.writeable = False
    return a


def unwrap_goal_angle(goal_angle: float, reference: float) -> float:
    """The goal angle plus the whole number of turns that brings it nearest ``reference``
    [rad] (the tip angle at the start): the tip turns by less than half a turn more than it
    must."""
    return goal_angle + 2 * np.pi * round((reference - goal_angle) / (2 * np.pi))
