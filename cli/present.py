"""How results read on a terminal: the rows the commands print for a plan, a validation and a
run. Checks are rendered by :meth:`planner.Check.summary`, as in reports and recordings."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .common import count

if TYPE_CHECKING:
    from planner import PlanResult, Scenario
    from validate import RunResult, ValidationReport

__all__ = ["heading", "plan_rows", "run_rows", "validation_rows"]

Rows = list[tuple[str, str]]


def heading(scenario: Scenario) -> str:
    """One line naming the scenario and what it asks."""
    return (
        f"{scenario.name}: {scenario.task.describe()}, {scenario.duration:g} s, "
        f"{scenario.arm.n} joints, {scenario.options.basis} basis"
    )


def plan_rows(result: PlanResult) -> Rows:
    """The plan's summary: outcome, objective, effort, winning start, the goal or path
    error, clearance, the tightest limit, and notes."""
    rows = [
        ("result", "success" if result.success else "FAILED: " + result.message),
        ("objective", f"{result.objective:.6g} {result.unit} ({result.objective_name})"),
        ("solve time", f"{result.wall_time * 1e3:.1f} ms"),
        (
            "iterations",
            f"{result.iterations} ({count(len(result.starts), 'start')}, "
            f"{count(result.refinements, 'refinement')})",
        ),
        ("winning start", result.start),
        ("solver", f"{result.solver}: {result.solver_reason}"),
    ]
    goal = result.check("goal.tip") or result.check("goal.q") or result.check("path.end")
    if goal is not None:
        label = "tip error" if goal.unit == "m" else "goal error"
        rows.append((label, f"{goal.measured:.3g} {goal.unit}"))
    dev = result.check("path.deviation")
    if dev is not None:
        rows.append(
            (
                "path deviation",
                f"{dev.measured:.3g} m (tolerance {dev.tolerance:.3g} m, dense grid)",
            )
        )
    clear = result.check("clearance")
    if clear is not None:
        where = f", least at {clear.where}" if clear.where else ""
        rows.append(
            (
                "clearance",
                f"{-clear.measured:.3g} m beyond the margin, certified over the motion{where}",
            )
        )
    lim = result.tightest_limit()
    if lim is not None:
        margin = -lim.measured
        if margin < -lim.tolerance:
            state = f"violated by {-margin:.3g} {lim.unit}"
        elif margin <= lim.tolerance:
            state = "at the bound"
        else:
            state = f"margin {margin:.3g} {lim.unit}"
        rows.append(("tightest limit", f"{lim.name} {state} ({lim.where})"))
    rows.extend(("note", note) for note in result.notes)
    return rows


def _validation(report: ValidationReport) -> str:
    """The validation's verdict against what the scenario asks."""
    if report.passed:
        return "passed"
    failed = ", ".join(c.name for c in report.failed)
    if report.outcome().ok:
        return f"{failed} failed, as the scenario asks (obstacles ignored while planning)"
    return "FAILED: " + failed


def validation_rows(report: ValidationReport) -> Rows:
    """The verdict, then one row per check."""
    rows = [("validation", _validation(report))]
    rows += [(c.name, c.summary()) for c in report.checks]
    return rows


def run_rows(run: RunResult) -> Rows:
    """The plan's summary, then MuJoCo's verdicts, the run's verdict and its files."""
    rep = run.report
    torque = max(rep.check("torque.samples").measured, rep.check("torque.dense").measured)  # type: ignore[union-attr]
    rows = plan_rows(run.plan)
    rows += [
        ("torque vs MuJoCo", f"{torque:.2g} relative (mj_inverse, samples and dense grid)"),
        (
            "forward simulation",
            f"tracking {rep.check('forward.tracking').measured:.2g} rad, "  # type: ignore[union-attr]
            f"feedback {rep.check('forward.feedback').measured:.2g} of "  # type: ignore[union-attr]
            f"feed-forward",
        ),
    ]
    c = rep.check("contacts")
    if c is not None:
        rows.append(
            ("MuJoCo contacts", f"{int(c.measured)}" + (f" ({c.where})" if c.where else ""))
        )
    rows.append(("validation", _validation(rep)))
    if run.rendering is not None:
        rows.append(("MuJoCo's view", run.rendering.describe()))
    rows.append(("verdict", run.verdict))
    rows.append(("files", f"{run.trajectory_path}, {run.report_path}, {run.recording_path}"))
    return rows
