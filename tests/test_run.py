"""``armplan run`` on every committed scenario: the plan validates in MuJoCo, except the
no-avoidance case, which fails the contact check and nothing else; ``armplan demo`` tabulates
the paper cases."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from support import ROOT

from validate import load_scenario
from validate.run import expected_collision, run_scenario

ALL = sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))


@pytest.mark.parametrize("name", ALL)
def test_run_every_scenario(name, tmp_path):
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    run = run_scenario(scenario, tmp_path)
    for path in (run.trajectory_path, run.report_path, run.recording_path):
        assert path.exists() and path.stat().st_size > 0
    report = json.loads(run.report_path.read_text())
    failed = {c["name"] for c in report["checks"] if not c["passed"]}
    assert run.plan.success, run.plan.message
    if name == "paper_p2p_no_avoidance":
        assert failed == {"contacts"} and expected_collision(scenario, run.report)
        assert run.verdict.startswith("collides")
    else:
        assert failed == set(), failed
        assert run.verdict == "ok"
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temporaries


def test_run_cli_prints_one_table(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "cli",
            "run",
            "scenarios/paper_point_to_point.toml",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    for label in ("objective", "torque vs MuJoCo", "forward simulation", "validation", "verdict"):
        assert label in r.stdout
    assert (tmp_path / "paper_point_to_point.rrd").exists()


def test_demo_runs_the_paper_cases_leaving_committed_files_alone():
    """The README's first command: ``armplan demo`` as given (its default folder,
    recordings/latest/, is ignored by git), so the committed recordings do not change."""
    committed = {p: p.read_bytes() for p in (ROOT / "recordings").glob("paper_*")}
    r = subprocess.run(
        [sys.executable, "-m", "cli", "demo"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].split()[:2] == ["case", "objective"]
    body = {line.split()[0]: line for line in lines[1:] if line.startswith("paper_")}
    assert set(body) == {p.stem for p in (ROOT / "scenarios").glob("paper_*.toml")}
    assert "collides, as asked" in body["paper_p2p_no_avoidance"]
    assert all(body[k].rstrip().endswith("ok") for k in body if k != "paper_p2p_no_avoidance")
    latest = ROOT / "recordings" / "latest"
    assert all((latest / f"{k}.rrd").exists() for k in body)
    assert {p: p.read_bytes() for p in (ROOT / "recordings").glob("paper_*")} == committed
    ignored = subprocess.run(["git", "check-ignore", "-q", str(latest / "x.rrd")], cwd=ROOT)
    assert ignored.returncode == 0
