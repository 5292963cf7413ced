"""The ranges every input must fall in, in one table: sane physical magnitudes for the
arm, the task, the obstacles and the motion, and the largest problems armplan takes on.

Values outside them are refused where they enter (a scenario file or a parameter type) with
a message naming the key and the range, before any work. They are wide: a centimetre arm
and a hundred-metre crane, a millisecond flick and a three-hour crawl all fit; what they
keep out is input that can only overflow, underflow or run for hours (lengths of 1e308, a
duration of 1e-9 s, 100,000-vertex obstacles). ``scenarios/README.md`` lists them.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LIMITS", "MEMORY_BUDGET", "Range", "check_range"]


@dataclass(frozen=True)
class Range:
    """A closed interval [low, high] (``low_open``: (low, high]) in ``unit``."""

    low: float
    high: float
    unit: str = ""
    low_open: bool = False

    def contains(self, x: float) -> bool:
        # NaN is in no range: both comparisons are False.
        above = x > self.low if self.low_open else x >= self.low
        return bool(above and x <= self.high)

    def describe(self) -> str:
        left = "(" if self.low_open else "["
        unit = f" {self.unit}" if self.unit else ""
        return f"in {left}{self.low:g}, {self.high:g}]{unit}"


#: Ranges by key; a key ending in ``[]`` applies to every entry of a list.
LIMITS: dict[str, Range] = {
    "duration": Range(1e-3, 1e4, "s"),
    "arm.lengths[]": Range(1e-4, 100.0, "m"),
    "arm.masses[]": Range(1e-6, 1e6, "kg", low_open=True),
    "arm.inertias[]": Range(0.0, 1e8, "kg m^2"),
    "arm.link_radius": Range(0.0, 10.0, "m"),
    "arm.gravity": Range(0.0, 100.0, "m/s^2"),
    "arm.base[]": Range(-1e3, 1e3, "m"),
    "arm.limits.q_min[]": Range(-1e3, 1e3, "rad"),
    "arm.limits.q_max[]": Range(-1e3, 1e3, "rad"),
    "arm.limits.qd_max[]": Range(0.0, 1e4, "rad/s", low_open=True),
    "arm.limits.qdd_max[]": Range(0.0, 1e6, "rad/s^2", low_open=True),
    "arm.limits.tau_max[]": Range(0.0, 1e9, "N m", low_open=True),
    "task.q_start[]": Range(-1e3, 1e3, "rad"),
    "task.q_goal[]": Range(-1e3, 1e3, "rad"),
    "task.goal[]": Range(-1e4, 1e4, "m"),
    "task.goal_angle": Range(-1e3, 1e3, "rad"),
    "task.path.points[]": Range(-1e4, 1e4, "m"),
    "task.path.radius": Range(1e-6, 1e4, "m"),
    "task.path.length": Range(1e-6, 1e5, "m"),
    "task.path.start_angle": Range(-1e3, 1e3, "rad"),
    "task.path.end_angle": Range(-1e3, 1e3, "rad"),
    "obstacles.vertices[]": Range(-1e4, 1e4, "m"),
    # Sizes.
    "arm.links": Range(1, 50),
    "obstacles.count": Range(0, 100),
    "obstacles.vertices": Range(3, 1000),
    "obstacles.pieces": Range(0, 256),
    # Every piece is padded to the largest piece's vertex count in the distance arrays.
    "obstacles.piece_slots": Range(0, 4096),
    "planner.dense_points": Range(2, 200_001),
}

#: The largest working memory [bytes] a plan may need by its own estimate
#: (:func:`planner.spec.budget.check_budget`); beyond it the scenario is refused, naming
#: what drives the size.
MEMORY_BUDGET = 512 * 2**20


def check_range(key: str, x: float, error: type[Exception], name: str | None = None) -> None:
    """Raise ``error`` naming ``name`` (default ``key``) unless x lies in ``LIMITS[key]``."""
    r = LIMITS[key]
    if not r.contains(x):
        shown = repr(float(x)) if isinstance(x, float) else repr(x)
        raise error(f"{name or key} must be {r.describe()}, got {shown}")
