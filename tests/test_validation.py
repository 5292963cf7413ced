"""Validation catches what it should: each kind of wrong trajectory fails the right check,
through the CLI with exit status 1; a good plan passes everything; RK4 is fourth order."""

from __future__ import annotations

import io
import json
import subprocess
import sys

import numpy as np
import pytest
from support import ROOT, toml_dumps

from planner import load_scenario, load_trajectory, plan
from validate.forward import simulate

ARMPLAN = [sys.executable, "-m", "cli"]
SCENARIO = ROOT / "scenarios" / "paper_point_to_point.toml"


def run(*args):
    return subprocess.run([*ARMPLAN, *args], capture_output=True, text=True, cwd=ROOT, timeout=600)


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    d = tmp_path_factory.mktemp("validation")
    scenario = load_scenario(SCENARIO)
    result = plan(scenario)
    path = d / "good.npz"
    result.trajectory.save(path)
    return d, path


def rewrite(src, dst, **changes):
    """A copy of trajectory file ``src`` with some arrays replaced."""
    with np.load(src) as data:
        arrays = {k: data[k] for k in data.files}
    for k, f in changes.items():
        arrays[k] = f(arrays[k])
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    dst.write_bytes(buf.getvalue())
    return dst


def failed_checks(report_path):
    data = json.loads(report_path.read_text())
    return {c["name"] for c in data["checks"] if not c["passed"]}, data


def test_good_plan_passes_every_check(good):
    d, path = good
    r = run("validate", str(SCENARIO), str(path), "--report", str(d / "good.json"))
    assert r.returncode == 0, r.stdout + r.stderr
    failed, data = failed_checks(d / "good.json")
    assert failed == set() and data["passed"]
    names = {c["name"] for c in data["checks"]}
    assert {
        "torque.samples",
        "torque.dense",
        "forward.tracking",
        "forward.feedback",
        "energy",
        "trajectory.consistency",
        "scenario.match",
        "plan.goal.tip",
    } <= names
    assert data["versions"]["mujoco"] and data["versions"]["armplan"]
    torque = next(c for c in data["checks"] if c["name"] == "torque.samples")
    assert torque["measured"] <= 1e-12  # measured agreement, far inside the 1e-9 tolerance


def test_scaled_torques_fail_the_torque_check(good, tmp_path):
    _d, path = good
    bad = rewrite(path, tmp_path / "scaled.npz", tau=lambda a: a * 1.001)
    r = run("validate", str(SCENARIO), str(bad), "--report", str(tmp_path / "r.json"))
    assert r.returncode == 1
    failed, _ = failed_checks(tmp_path / "r.json")
    assert failed == {"torque.samples"}


def test_a_different_arm_fails_the_torque_check(good, tmp_path):
    _d, path = good
    text = SCENARIO.read_text().replace("masses = [1.0, 2.0, 1.0]", "masses = [1.0, 2.2, 1.0]")
    other = tmp_path / "heavier.toml"
    other.write_text(text)
    r = run("validate", str(other), str(path), "--report", str(tmp_path / "r.json"))
    assert r.returncode == 1
    failed, data = failed_checks(tmp_path / "r.json")
    # The file's torques were computed for the planned arm; MuJoCo's model is the scenario's.
    # (torque.dense compares the planner and MuJoCo on the scenario's arm: they still agree.)
    assert failed == {"torque.samples", "scenario.match"}
    match = next(c for c in data["checks"] if c["name"] == "scenario.match")
    assert "arm.masses" in match["where"]
    assert match["text"].startswith("scenario.match: 2 differences (tolerance 0) at arm.masses")


def test_inconsistent_velocities_fail_the_consistency_check(good, tmp_path):
    _d, path = good
    bad = rewrite(
        path,
        tmp_path / "qd.npz",
        qd=lambda a: a + 1e-3 * np.sin(np.arange(a.size)).reshape(a.shape),
    )
    r = run("validate", str(SCENARIO), str(bad), "--report", str(tmp_path / "r.json"))
    assert r.returncode == 1
    failed, data = failed_checks(tmp_path / "r.json")
    assert "trajectory.consistency" in failed
    c = next(c for c in data["checks"] if c["name"] == "trajectory.consistency")
    assert "qd differs from its basis" in c["where"]


def test_a_plan_that_hits_an_obstacle_fails_the_contact_check(tmp_path):
    scenario = ROOT / "scenarios" / "paper_p2p_no_avoidance.toml"
    traj = tmp_path / "hit.npz"
    assert run("plan", str(scenario), "-o", str(traj)).returncode == 0
    r = run(
        "validate",
        str(scenario),
        str(traj),
        "--report",
        str(tmp_path / "r.json"),
        "--rrd",
        str(tmp_path / "r.rrd"),
    )
    # The scenario asks to ignore the obstacle: colliding is its outcome, so exit 0.
    assert r.returncode == 0, r.stdout + r.stderr
    assert "contacts failed, as the scenario asks" in r.stdout
    failed, data = failed_checks(tmp_path / "r.json")
    assert failed == {"contacts"}
    assert data["contacts_total"] > 0 and data["contacts"][0]["obstacle"] == "box"
    assert (tmp_path / "r.rrd").stat().st_size > 0
    # The same motion against the scene that asks for avoidance fails the planner's own
    # obstacle checks too.
    avoid = ROOT / "scenarios" / "paper_p2p_obstacles.toml"
    r = run("validate", str(avoid), str(traj), "--report", str(tmp_path / "r2.json"))
    assert r.returncode == 1
    failed, _ = failed_checks(tmp_path / "r2.json")
    assert {"contacts", "plan.clearance", "plan.collisions", "scenario.match"} <= failed


def test_bad_input_exits_2(good, tmp_path):
    _d, path = good
    r = run("validate", str(SCENARIO), str(tmp_path / "missing.npz"))
    assert r.returncode == 2 and "no such file" in r.stderr and "Traceback" not in r.stderr
    r = run("validate", str(SCENARIO), str(path), "--tolerance", "torque.dense=abc")
    assert r.returncode == 2 and "'abc' is not a number" in r.stderr
    r = run("validate", str(SCENARIO), str(path), "--tolerance", "speed=1")
    assert r.returncode == 2 and "NAME one of" in r.stderr
    two = tmp_path / "two.toml"
    two.write_text(
        toml_dumps(
            {
                "duration": 10.0,
                "arm": {"lengths": [0.01, 0.01], "masses": [1.0, 1.0]},
                "task": {"type": "point_to_point", "q_start": [0.0, 0.5], "goal": [0.01, 0.01]},
            }
        )
    )
    r = run("validate", str(two), str(path))
    assert r.returncode == 2 and "3 joints" in r.stderr


def test_tolerances_can_be_set(good, tmp_path):
    _d, path = good
    r = run(
        "validate",
        str(SCENARIO),
        str(path),
        "--tolerance",
        "forward.tracking=1e-14",
        "--report",
        str(tmp_path / "r.json"),
    )
    assert r.returncode == 1
    failed, _ = failed_checks(tmp_path / "r.json")
    assert failed == {"forward.tracking"}


def test_rk4_simulation_is_fourth_order(good):
    _, path = good
    scenario = load_scenario(SCENARIO)
    traj = load_trajectory(path)
    e1 = np.abs(simulate(scenario.arm, traj, 2000).q - traj.q).max()
    e2 = np.abs(simulate(scenario.arm, traj, 4000).q - traj.q).max()
    assert 10 < e1 / e2 < 24  # 16 for a fourth-order method
