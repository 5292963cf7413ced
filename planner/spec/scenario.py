"""The scenario: everything a plan needs, as one immutable value, and the rule that turns its
name into a safe file stem."""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass, field
from functools import cached_property

from ..errors import ScenarioError
from ..model.arm import PlanarArm
from ..ranges import LIMITS, check_range
from ..world.obstacles import Obstacle, ObstacleSet
from .budget import check_budget
from .options import PlannerOptions
from .task import PathTask, PointToPointTask, Task

__all__ = ["MAX_NAME", "MAX_STEM", "Scenario", "file_stem"]

#: The longest scenario name [characters].
MAX_NAME = 200
#: The longest file stem made from a name [characters].
MAX_STEM = 100


def file_stem(name: str) -> str:
    """The file stem of the outputs of a scenario called ``name``: accented letters lose their
    accents (Unicode NFKD), other non-ASCII characters are dropped, every remaining character
    that is not an ASCII letter, digit, ``.``, ``_`` or ``-`` (path separators, spaces,
    control characters) becomes ``_``, runs of ``_`` collapse, leading dots, dashes and
    underscores go (no hidden files, no option-like names, no ``..``), and the stem is cut to
    :data:`MAX_STEM` characters. Outputs then always land inside the folder asked for.

    Raises:
        ScenarioError: naming ``name`` when nothing usable is left (``..``, ``///``).
    """
    ascii_name = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode()
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", ascii_name)
    stem = re.sub(r"_+", "_", stem).lstrip("._-")[:MAX_STEM].rstrip("._")
    if not stem:
        raise ScenarioError(
            f"name {name!r} cannot be made into a file name: it needs at least one letter or "
            "digit (output files are named after the scenario)"
        )
    return stem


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
        _check_name(self.name)
        if not (
            isinstance(self.duration, (int, float))
            and self.duration > 0
            and self.duration < float("inf")
        ):
            raise ScenarioError(f"duration must be a finite number > 0 [s], got {self.duration!r}")
        check_range("duration", float(self.duration), ScenarioError)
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
        check_obstacle_sizes(self.obstacles)
        check_budget(self.arm.n, self.options, len(self.obstacles))

    @property
    def file_stem(self) -> str:
        """The stem of this scenario's output files (:func:`file_stem`)."""
        return file_stem(self.name)

    @cached_property
    def obstacle_set(self) -> ObstacleSet:
        """The obstacles with their convex pieces packed (built once)."""
        return ObstacleSet(self.obstacles)


def _check_name(name: object) -> None:
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(f"name must be a non-empty string, got {name!r}")
    if len(name) > MAX_NAME:
        raise ScenarioError(f"name must have at most {MAX_NAME} characters, got {len(name)}")
    bad = [c for c in name if unicodedata.category(c).startswith("C")]
    if bad:
        raise ScenarioError(f"name must not contain control characters, got {bad[0]!r} in {name!r}")
    file_stem(name)


def check_obstacle_sizes(obstacles: tuple[Obstacle, ...]) -> None:
    """Refuse more obstacles, or more convex pieces in all, than the documented maxima
    (:data:`~planner.ranges.LIMITS`), naming the obstacle with the most pieces.

    Raises:
        ScenarioError: over a maximum.
    """
    count, pieces = LIMITS["obstacles.count"], LIMITS["obstacles.pieces"]
    if len(obstacles) > count.high:
        raise ScenarioError(
            f"obstacles: at most {count.high:g} are supported, got {len(obstacles)}"
        )
    total = sum(len(o.pieces) for o in obstacles)
    if total > pieces.high:
        worst = max(obstacles, key=lambda o: len(o.pieces))
        raise ScenarioError(
            f"obstacles split into {total} convex pieces; at most {pieces.high:g} are supported "
            f"({worst.name} alone has {len(worst.pieces)}: simplify its outline)"
        )
    sizes = [(len(p), o.name) for o in obstacles for p in o.pieces]
    slots = total * max(sizes, default=(0, ""))[0]
    most = LIMITS["obstacles.piece_slots"].high
    if slots > most:
        largest, name = max(sizes)
        raise ScenarioError(
            f"obstacles split into {total} convex pieces of up to {largest} vertices ({name}), "
            f"{slots} vertex slots in the distance arrays; at most {most:g} are supported "
            f"(simplify the outline of {name})"
        )
