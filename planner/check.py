"""A measured quantity against its bound: the unit of every verdict armplan gives (the
planner's dense re-checks, MuJoCo's validation), and its one rendering as text."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

__all__ = ["Check"]


@dataclass(frozen=True)
class Check:
    """One measured quantity against its bound.

    Attributes:
        name: what was checked (``limits.qdd``, ``goal.tip``, ``torque.dense``, ...).
        measured: the worst value found (an error or an excess over a bound; NaN fails).
        tolerance: the largest value that passes.
        unit: of both.
        where: where the worst value is (time, joint), for people.
        times: times [s] of local maxima above tolerance (for refinement), not reported.
    """

    name: str
    measured: float
    tolerance: float
    unit: str
    where: str = ""
    times: tuple[float, ...] = field(default=(), repr=False)

    @property
    def passed(self) -> bool:
        # NaN never passes: comparisons with NaN are False.
        return bool(self.measured <= self.tolerance)

    def summary(self) -> str:
        """The measurement, its tolerance, where, and the verdict, e.g.
        ``2.2e-16  (tolerance 1e-09) at t = 0.1 s, joint 1 ok``."""
        verdict = "ok" if self.passed else "FAILED"
        at = f" at {self.where}" if self.where else ""
        return f"{self.measured:.3g} {self.unit} (tolerance {self.tolerance:.3g}){at} {verdict}"

    def describe(self) -> str:
        """``name: summary`` on one line."""
        return f"{self.name}: {self.summary()}"

    def as_dict(self) -> dict[str, object]:
        """Plain data for reports: every field but ``times``, the verdict and the text."""
        d = asdict(self)
        d.pop("times")
        d["passed"] = self.passed
        d["text"] = self.describe()
        return d
