"""The results table's columns, and a row from a plan's outcome.

Columns, in order: the swept and derived keys (named as in the sweep file), then
:data:`RESULT_COLUMNS`. Metrics come from the plan's public result:

* ``objective`` [``unit``], ``solve_s`` (the plan's wall time [s]), ``iterations``
  (SLSQP iterations over every start and refinement);
* ``tip_error_m``: the final tip's distance from the goal [m] (from the plan's dense
  ``goal.tip`` or ``path.end`` check; for a joint-space goal, from the goal's tip);
* ``max_abs_tau``: max |tau_i| over the samples, per joint [N m];
* ``peak_power_w``: max over the samples of sum_i |qd_i tau_i| [W];
* ``min_clearance_m``: the least clearance of any link from any obstacle over the motion
  [m] (beyond the link radius, certified between samples; null without obstacle checks);
* ``validation``: MuJoCo's verdict with ``--validate`` (``passed``, ``collides, as asked
  (obstacles ignored)`` or ``FAILED: check, ...``);
* ``trajectory``: the saved ``.npz``, relative to the sweep's folder.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pyarrow as pa

import planner

from .spec import SweepSpec

__all__ = [
    "FAILED_STATUSES",
    "RESULT_COLUMNS",
    "STATUSES",
    "TIMING_COLUMNS",
    "failure_row",
    "plan_row",
    "schema",
]

STATUSES = ("solved", "infeasible", "invalid", "error", "timeout")
FAILED_STATUSES = STATUSES[1:]
#: Columns that measure time and so differ between runs.
TIMING_COLUMNS = ("solve_s",)
#: Validation verdicts that count as the point ending as asked.
GOOD_VERDICTS = ("passed", "collides, as asked (obstacles ignored)")

RESULT_COLUMNS: tuple[tuple[str, pa.DataType], ...] = (
    ("status", pa.string()),
    ("message", pa.string()),
    ("objective", pa.float64()),
    ("unit", pa.string()),
    ("solve_s", pa.float64()),
    ("iterations", pa.int64()),
    ("tip_error_m", pa.float64()),
    ("max_abs_tau", pa.list_(pa.float64())),
    ("peak_power_w", pa.float64()),
    ("min_clearance_m", pa.float64()),
    ("validation", pa.string()),
    ("scenario_hash", pa.string()),
    ("trajectory", pa.string()),
)

_KIND_TYPES = {
    "int": pa.int64(),
    "float": pa.float64(),
    "bool": pa.bool_(),
    "str": pa.string(),
    "list": pa.list_(pa.float64()),
    "json": pa.string(),
}


def schema(spec: SweepSpec) -> pa.Schema:
    """The table's schema for ``spec``."""
    keys = [pa.field(a.name, _KIND_TYPES[a.kind]) for a in spec.axes]
    keys += [pa.field(d.name, pa.float64()) for d in spec.derived]
    return pa.schema([*keys, *(pa.field(n, t) for n, t in RESULT_COLUMNS)])


def failure_row(status: str, message: str, **extra: Any) -> dict[str, Any]:
    """The result columns of a point that has no plan (every metric null)."""
    row: dict[str, Any] = dict.fromkeys(n for n, _ in RESULT_COLUMNS)
    row.update(status=status, message=message, **extra)
    return row


def _tip_error(result: planner.PlanResult, scenario: planner.Scenario) -> float | None:
    for name in ("goal.tip", "path.end"):
        c = result.check(name)
        if c is not None:
            return float(c.measured)
    q_goal = getattr(scenario.task, "q_goal", None)
    if q_goal is not None and len(result.trajectory.tip):
        goal = planner.tip_position(scenario.arm, np.asarray(q_goal, dtype=float))
        return float(np.linalg.norm(result.trajectory.tip[-1] - goal))
    return None


def plan_row(result: planner.PlanResult, scenario: planner.Scenario) -> dict[str, Any]:
    """The result columns of a plan (feasible or not); ``validation`` and ``trajectory``
    are filled in by the caller."""
    tr = result.trajectory
    tau, qd = np.asarray(tr.tau), np.asarray(tr.qd)
    clear = result.check("clearance")
    return failure_row(
        "solved" if result.success else "infeasible",
        result.message,
        objective=float(result.objective),
        unit=result.unit,
        solve_s=float(result.wall_time),
        iterations=int(result.iterations),
        tip_error_m=_tip_error(result, scenario),
        max_abs_tau=[float(x) for x in np.max(np.abs(tau), axis=0)] if len(tau) else None,
        peak_power_w=float(np.max(np.sum(np.abs(qd * tau), axis=1))) if len(tau) else None,
        min_clearance_m=(
            None if clear is None else float(scenario.options.margin - clear.measured)
        ),
    )
