"""Plan, validate and record a scenario in one go (``armplan run`` and ``armplan demo``).

A run's three files (trajectory, report, recording) are written as one set: all into
temporary files first, then moved into place together (:func:`planner.fileio.atomic_paths`),
so an interrupted run never leaves its new trajectory beside an earlier run's report. The
report names the SHA-256 of its trajectory file, and the recording's id carries it too.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planner import PlanResult, Scenario, plan
from planner.fileio import atomic_paths

from .recording import record
from .render import Rendering, render_replay
from .replay import validate
from .report import ValidationReport, write_report

__all__ = ["RunResult", "expected_collision", "run_paths", "run_scenario"]


def expected_collision(scenario: Scenario, report: ValidationReport) -> bool:
    """A plan made to ignore its obstacles that collides with them and fails nothing else."""
    return report.outcome().verdict.startswith("collides")


@dataclass
class RunResult:
    """A scenario planned, validated and recorded, and where its files are."""

    scenario: Scenario
    plan: PlanResult
    report: ValidationReport
    trajectory_path: Path
    report_path: Path
    recording_path: Path
    rendering: Rendering | None = None

    @property
    def verdict(self) -> str:
        return self.report.outcome().verdict

    @property
    def ok(self) -> bool:
        """Whether the run ended as its scenario asks."""
        return self.report.outcome().ok


def run_paths(
    scenario: Scenario, out_dir: str | Path, recording_path: str | Path | None = None
) -> tuple[Path, Path, Path]:
    """The run's files: ``STEM.npz``, ``STEM.json`` and ``STEM.rrd`` in ``out_dir`` (the
    recording at ``recording_path`` if given), STEM the scenario's file stem."""
    out, stem = Path(out_dir), scenario.file_stem
    rrd = Path(recording_path) if recording_path is not None else out / f"{stem}.rrd"
    return out / f"{stem}.npz", out / f"{stem}.json", rrd


def run_scenario(
    scenario: Scenario,
    out_dir: str | Path,
    progress: Callable[[str], None] | None = None,
    recording_path: str | Path | None = None,
    render: bool = True,
) -> RunResult:
    """Plan ``scenario``, validate the plan in MuJoCo and record it; writes the files of
    :func:`run_paths` as one set, the recording with MuJoCo's view of the forward simulation
    unless ``render`` is false or no OpenGL context can be made (:mod:`validate.render`; the
    report says which)."""
    say = progress or (lambda _m: None)
    name = scenario.name
    say(f"{name}: planning")
    result = plan(scenario, progress=lambda m: say(f"{name}: {m}"))
    say(f"{name}: validating in MuJoCo")
    report = validate(scenario, result.trajectory, progress=lambda m: say(f"{name}: {m}"))
    say(f"{name}: rendering MuJoCo's view")
    rendering = render_replay(report) if render else Rendering.skip("rendering turned off")
    say(f"{name}: recording")
    paths = run_paths(scenario, out_dir, recording_path)
    with atomic_paths(paths, ["", "", ".rrd"]) as (npz, js, rrd):
        result.trajectory.save(npz)
        digest = hashlib.sha256(npz.read_bytes()).hexdigest()
        summary = {**_plan_summary(result), "trajectory_sha256": digest}
        write_report(report, js, summary, rendering)
        rid = f"armplan-{scenario.file_stem}-{digest[:16]}"
        record(report, rrd, recording_id=rid, rendering=rendering)
    return RunResult(scenario, result, report, *paths, rendering)


def _plan_summary(result: PlanResult) -> dict[str, Any]:
    """What the report's ``planner`` section adds from the plan itself."""
    return {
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
    }
