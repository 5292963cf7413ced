"""One exit-status rule for every command: 0 when the outcome is what the scenario asks, 1 when
not, 2 for bad input (for demo: after the other cases have run), 130 when interrupted, with
one line; and feedback on long work (none with --quiet)."""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import time

import pytest
from support import ROOT

ARMPLAN = [sys.executable, "-m", "cli"]
NO_AVOIDANCE = ROOT / "scenarios" / "paper_p2p_no_avoidance.toml"


def run(*args, cwd=None, timeout=900):
    return subprocess.run(
        [*ARMPLAN, *args], capture_output=True, text=True, cwd=cwd or ROOT, timeout=timeout
    )


def test_a_collision_the_scenario_asks_for_is_exit_0_everywhere(tmp_path):
    traj = tmp_path / "hit.npz"
    assert run("plan", str(NO_AVOIDANCE), "-o", str(traj), "-q").returncode == 0
    v = run("validate", str(NO_AVOIDANCE), str(traj), "-q")
    assert v.returncode == 0 and "contacts failed, as the scenario asks" in v.stdout
    r = run("run", str(NO_AVOIDANCE), "--out", str(tmp_path / "run"), "-q")
    assert r.returncode == 0 and "collides, as asked" in r.stdout
    assert "FAILED" not in r.stdout
    # The same motion checked against the scene that asks for avoidance is exit 1.
    avoid = ROOT / "scenarios" / "paper_p2p_obstacles.toml"
    assert run("validate", str(avoid), str(traj), "-q").returncode == 1


def test_demo_shows_a_bad_case_as_a_row_and_runs_the_others(tmp_path):
    cases = tmp_path / "cases"
    cases.mkdir()
    shutil.copy(ROOT / "scenarios" / "paper_point_to_point.toml", cases)
    (cases / "paper_zz_bad.toml").write_text(
        (ROOT / "scenarios" / "paper_point_to_point.toml")
        .read_text()
        .replace("masses = [1.0, 2.0, 1.0]", "masses = [1.0, -2.0, 1.0]")
    )
    r = run("demo", "--scenarios", str(cases), "--out", str(tmp_path / "out"), "-q")
    assert r.returncode == 2
    rows = {line.split()[0]: line for line in r.stdout.splitlines()[1:] if line.startswith("paper")}
    assert rows["paper_point_to_point"].rstrip().endswith("ok")
    assert (
        "INVALID:" in rows["paper_zz_bad"] and "arm.masses[1] must be > 0" in rows["paper_zz_bad"]
    )
    assert (tmp_path / "out" / "paper_point_to_point.rrd").exists()


def test_long_work_reports_progress_unless_quiet(tmp_path):
    """Off a terminal: a line every few seconds once the work has taken two; --quiet: none."""
    slow = ROOT / "scenarios" / "inspection_polyline.toml"
    r = run("plan", str(slow))
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert lines and all(line.startswith("[") and " s] " in line for line in lines)
    assert any("iteration" in line and "worst violation" in line for line in lines)
    quiet = run("plan", str(slow), "--quiet")
    assert quiet.stderr == "" and quiet.stdout == r.stdout.replace(
        _solve_time(r.stdout), _solve_time(quiet.stdout)
    )


def _solve_time(stdout: str) -> str:
    return next(line for line in stdout.splitlines() if "solve time" in line)


@pytest.mark.parametrize("delay", [0.3, 0.8, 1.5, 3.0])
def test_an_interrupt_at_any_moment_is_exit_130_and_one_line(delay):
    """From the moment armplan's own code runs (the interpreter's start-up, before it, is
    Python's): during imports, loading, planning."""
    p = subprocess.Popen(
        [*ARMPLAN, "plan", "scenarios/paper_p2p_obstacles.toml", "-q"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    if p.returncode == 0 or "winning start" in out:
        pytest.skip("the plan finished before the interrupt")
    assert p.returncode == 130, err
    assert err.strip().splitlines() == [err.strip()] and err.strip().endswith("interrupted")
