"""The scenario: everything a plan needs, as one immutable value."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from ..errors import ScenarioError
from ..model.arm import PlanarArm
from ..world.obstacles import Obstacle, ObstacleSet
from .options import PlannerOptions
from .task import PathTask, PointToPointTask, Task

__all__ = ["Scenario"]


@dataclass(frozen=True, eq=False)
class Scenario:
    """A planning problem: the arm, the task, the motion's duration [s], obstacles, and the
    planner's options. ``source`` is the TOML text it was read from (empty when built in
    code) and ``path`` the file."""

    name: str
    duration: float
    arm: PlanarArm
    task: Task
    options: PlannerOptions = field(default_factory=PlannerOptions)
    obstacles: tuple[Obstacle, ...] = ()
    source: str = ""
    path: str = ""

    def __post_init__(self) -> None:
        if not (
            isinstance(self.duration, (int, float))
            and self.duration > 0
            and self.duration < float("inf")
        ):
            raise ScenarioError(f"duration must be a finite number > 0 [s], got {self.duration!r}")
        if not isinstance(self.task, (PointToPointTask, PathTask)):
            raise ScenarioError("task must be a PointToPointTask or a PathTask")
        n = self.arm.n
        for key in ("q_start", "q_goal"):
            v = getattr(self.task, key, None)
            if v is not None and len(v) != n:
                raise ScenarioError(
                    f"task.{key} must have {n} entries (one per joint), got {len(v)}"
                )
        object.__setattr__(self, "obstacles", tuple(self.obstacles))

    @cached_property
    def obstacle_set(self) -> ObstacleSet:
        """The obstacles with their convex pieces packed (built once)."""
        return ObstacleSet(self.obstacles)
