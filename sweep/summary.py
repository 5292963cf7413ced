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
    spec, table = outcome.spec, outcome.table
    rows = table.to_pylist()
    counts = outcome.counts()
    total = spec.count()
    lines = []
    by_status = ", ".join(f"{counts[s]} {s}" for s in STATUSES if counts.get(s))
    lines.append(f"sweep {spec.name}: {total} points, {by_status or 'no rows'}")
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
    lines.append(run)
    keys = spec.columns
    for status in STATUSES[1:]:
        failed = [r for r in rows if r["status"] == status]
        if failed:
            example = failed[0]
            lines.append(
                f"  {status} ({len(failed)}), e.g. {_values(example, keys)}: {example['message']}"
            )
    validated = [r for r in rows if r["validation"] is not None]
    if validated:
        good = [r for r in validated if r["validation"] in GOOD_VERDICTS]
        solved = [r for r in validated if r["status"] == "solved"]
        note = ""
        if solved and all(r["validation"] in GOOD_VERDICTS for r in solved):
            note = " (every solved plan)"
        lines.append(f"  validation in MuJoCo: {len(good)} of {len(validated)} passed{note}")
    best = _best(rows)
    if best is None:
        lines.append("  no point solved")
    else:
        lines.append(
            f"best: J = {best['objective']:.6g} {best['unit']} at {_values(best, keys)} "
            f"(peak power {best['peak_power_w']:.4g} W, scenario {best['scenario_hash'][:12]})"
        )
        for axis in spec.axes:
            if axis.values is None:
                continue
            distinct = {fmt_value(v) for v in axis.values}
            if len(distinct) < 2 or len(distinct) > MAX_VALUES:
                continue
            lines.append(f"best at each {axis.name}:")
            seen: list[str] = []
            width = max(len(x) for x in distinct)
            for v in axis.values:
                label = fmt_value(v)
                if label in seen:
                    continue
                seen.append(label)
                group = [r for r in rows if fmt_value(r[axis.name]) == label]
                b = _best(group)
                if b is None:
                    lines.append(f"  {label:>{width}}  no point solved")
                    continue
                rest = _values(b, tuple(a.name for a in spec.axes), skip=axis.name)
                lines.append(
                    f"  {label:>{width}}  J = {b['objective']:<10.5g} {b['unit']}"
                    + (f"  at {rest}" if rest else "")
                )
    lines.append(f"table: {outcome.results_path}")
    if outcome.plots:
        names = ", ".join(Path(p).name for p in outcome.plots)
        lines.append(f"plots in {outcome.out_dir}: {names}")
    if spec.save_trajectories:
        lines.append(f"trajectories in {outcome.out_dir / 'trajectories'}")
    return lines
