"""Plan, validate and record a scenario in one go (``armplan run`` and ``armplan demo``)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from planner import PlanResult, Scenario, plan

from .recording import record
from .replay import validate
from .report import ValidationReport, write_report

__all__ = ["RunResult", "expected_collision", "run_scenario"]


def expected_collision(scenario: Scenario, report: ValidationReport) -> bool:
    """A plan made to ignore its obstacles (``avoid_obstacles = false``) that collides with
    them and fails nothing else: the outcome the scenario asks for."""
    failed = {c.name for c in report.failed}
    return (
        bool(scenario.obstacles) and not scenario.options.avoid_obstacles and failed == {"contacts"}
    )


@dataclass
class RunResult:
    scenario: Scenario
    plan: PlanResult
    report: ValidationReport
    trajectory_path: Path
    report_path: Path
    recording_path: Path

    @property
    def verdict(self) -> str:
        if expected_collision(self.scenario, self.report):
            return "collides, as asked (obstacles ignored)"
        if self.plan.success and self.report.passed:
            return "ok"
        failed = ([] if self.plan.success else ["plan"]) + [c.name for c in self.report.failed]
        return "FAILED: " + ", ".join(failed)

    @property
    def ok(self) -> bool:
        return self.verdict == "ok" or expected_collision(self.scenario, self.report)


def run_scenario(
    scenario: Scenario,
    out_dir: str | Path,
    progress: Callable[[str], None] | None = None,
    recording_path: str | Path | None = None,
) -> RunResult:
    """Plan ``scenario``, validate the plan in MuJoCo and record it: writes
    ``NAME.npz`` (trajectory), ``NAME.json`` (report) and ``NAME.rrd`` (recording) in
    ``out_dir`` (the recording at ``recording_path`` if given)."""
    say = progress or (lambda _m: None)
    out = Path(out_dir)
    name = scenario.name
    say(f"{name}: planning")
    result = plan(scenario, progress=lambda m: say(f"{name}: {m}"))
    traj_path = out / f"{name}.npz"
    result.trajectory.save(traj_path)
    say(f"{name}: validating in MuJoCo")
    report = validate(scenario, result.trajectory, progress=lambda m: say(f"{name}: {m}"))
    report_path = out / f"{name}.json"
    write_report(
        report,
        report_path,
        {
            "solve_time": result.wall_time,
            "iterations_total": result.iterations,
            "winning_start": result.start,
            "starts": [s.as_dict() for s in result.starts],
            "refinements": result.refinements,
            "nodes": result.nodes,
            "counts": result.counts,
            "notes": list(result.notes),
            "residuals": [
                {
                    "constraint": v.name,
                    "violation": v.amount,
                    "unit": v.unit,
                    "time": v.time,
                    v.per: None if v.joint is None else v.joint + 1,
                }
                for v in result.residuals
            ],
        },
    )
    say(f"{name}: recording")
    rrd = Path(recording_path) if recording_path is not None else out / f"{name}.rrd"
    record(report, rrd)
    return RunResult(scenario, result, report, traj_path, report_path, rrd)
