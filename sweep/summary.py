"""The text summary ``armplan sweep`` ends with: counts by status, the best point, the best
at each value of each axis, and where the files are."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from .labels import fmt_value, unit_of
from .progress import format_duration
from .row import GOOD_VERDICTS, STATUSES
from .run import SweepOutcome
from .spec import Axis, SweepSpec

__all__ = ["summary_lines"]

#: Axes with more distinct values than this get no per-value list.
MAX_VALUES = 20


def _values(row: dict[str, Any], keys: tuple[str, ...], skip: str = "") -> str:
    parts = []
    for k in keys:
        if k == skip:
            continue
        u = unit_of(k) if row[k] is not None else ""
        parts.append(f"{k} = {fmt_value(row[k])}" + (f" {u}" if u else ""))
    return ", ".join(parts)


def _best(rows: list[dict[str, Any]]) -> dict[str, Any] | None:
    solved = [r for r in rows if r["status"] == "solved" and _finite(r["objective"])]
    return min(solved, key=lambda r: r["objective"]) if solved else None


def _finite(x: Any) -> bool:
    return isinstance(x, float) and math.isfinite(x)


def summary_lines(outcome: SweepOutcome) -> list[str]:
    """The summary, one string per line."""
    rows = outcome.table.to_pylist()
    lines = [*_counts(outcome), *_failures(outcome.spec, rows), *_validation(rows)]
    lines += _best_lines(outcome.spec, rows)
    return lines + _files(outcome)


def _counts(outcome: SweepOutcome) -> list[str]:
    """Rows per status, and what this run did."""
    counts = outcome.counts()
    by_status = ", ".join(f"{counts[s]} {s}" for s in STATUSES if counts.get(s))
    total = f"sweep {outcome.spec.name}: {outcome.spec.count()} points, {by_status or 'no rows'}"
    rate = outcome.ran / outcome.elapsed_s if outcome.elapsed_s > 0 else 0.0
    run = (
        f"  this run: {outcome.ran} points in {format_duration(outcome.elapsed_s)} on "
        f"{outcome.workers} {outcome.executor} worker{'s' if outcome.workers != 1 else ''}"
        f" ({rate:.3g} points/s)"
    )
    if outcome.skipped:
        run += f"; {outcome.skipped} found done in {outcome.out_dir}"
    if outcome.duplicates:
        run += f"; {outcome.duplicates} repeat an earlier point's scenario (one row each)"
    return [total, run]


def _failures(spec: SweepSpec, rows: list[dict[str, Any]]) -> list[str]:
    """One line per failed status: how many, and the first such point with its message."""
    lines = []
    for status in STATUSES[1:]:
        failed = [r for r in rows if r["status"] == status]
        if failed:
            example = failed[0]
            lines.append(
                f"  {status} ({len(failed)}), e.g. {_values(example, spec.columns)}: "
                f"{example['message']}"
            )
    return lines


def _validation(rows: list[dict[str, Any]]) -> list[str]:
    """How many validated points passed in MuJoCo (nothing without ``--validate``)."""
    validated = [r for r in rows if r["validation"] is not None]
    if not validated:
        return []
    good = [r for r in validated if r["validation"] in GOOD_VERDICTS]
    solved = [r for r in validated if r["status"] == "solved"]
    note = ""
    if solved and all(r["validation"] in GOOD_VERDICTS for r in solved):
        note = " (every solved plan)"
    return [f"  validation in MuJoCo: {len(good)} of {len(validated)} passed{note}"]


def _best_lines(spec: SweepSpec, rows: list[dict[str, Any]]) -> list[str]:
    """The best point, then the best at each value of each axis with a few values."""
    best = _best(rows)
    if best is None:
        return ["  no point solved"]
    lines = [
        f"best: J = {best['objective']:.6g} {best['unit']} at {_values(best, spec.columns)} "
        f"(peak power {best['peak_power_w']:.4g} W, scenario {best['scenario_hash'][:12]})"
    ]
    for axis in spec.axes:
        lines += _best_per_value(spec, axis, rows)
    return lines


def _best_per_value(spec: SweepSpec, axis: Axis, rows: list[dict[str, Any]]) -> list[str]:
    """The best point at each value of ``axis`` (values as printed, in the file's order),
    aligned; nothing for a range, a single value or more than :data:`MAX_VALUES`."""
    if axis.values is None:
        return []
    distinct = {fmt_value(v) for v in axis.values}
    if len(distinct) < 2 or len(distinct) > MAX_VALUES:
        return []
    lines = [f"best at each {axis.name}:"]
    width = max(len(x) for x in distinct)
    others = tuple(a.name for a in spec.axes)
    for label in dict.fromkeys(fmt_value(v) for v in axis.values):
        b = _best([r for r in rows if fmt_value(r[axis.name]) == label])
        if b is None:
            lines.append(f"  {label:>{width}}  no point solved")
            continue
        rest = _values(b, others, skip=axis.name)
        lines.append(
            f"  {label:>{width}}  J = {b['objective']:<10.5g} {b['unit']}"
            + (f"  at {rest}" if rest else "")
        )
    return lines


def _files(outcome: SweepOutcome) -> list[str]:
    """Where the table, the plots and the trajectories are."""
    lines = [f"table: {outcome.results_path}"]
    if outcome.plots:
        names = ", ".join(Path(p).name for p in outcome.plots)
        lines.append(f"plots in {outcome.out_dir}: {names}")
    if outcome.spec.save_trajectories:
        lines.append(f"trajectories in {outcome.out_dir / 'trajectories'}")
    return lines
