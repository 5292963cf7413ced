"""The armplan command: exit 0 on success, 1 when no feasible plan exists, 2 on bad input
with a one-line message and no traceback."""

from __future__ import annotations

import subprocess
import sys

import pytest
from support import ROOT, toml_dumps

from planner import load_trajectory

ARMPLAN = [sys.executable, "-m", "cli"]


def run(*args, cwd=None):
    return subprocess.run(
        [*ARMPLAN, *args], capture_output=True, text=True, cwd=cwd or ROOT, timeout=600
    )


def test_plan_prints_summary_and_writes_trajectory(tmp_path):
    out = tmp_path / "p2p.npz"
    r = run("plan", "scenarios/paper_point_to_point.toml", "-o", str(out))
    assert r.returncode == 0, r.stderr
    for label in ("objective", "solve time", "iterations", "winning start", "tip error"):
        assert label in r.stdout
    assert load_trajectory(out).success
    assert r.stderr == ""  # progress is shown on terminals only


def test_infeasible_plan_exits_1_and_marks_the_file(tmp_path):
    scenario = {
        "duration": 0.5,
        "arm": {
            "lengths": [0.4, 0.3, 0.2],
            "masses": [1.0, 2.0, 1.0],
            "limits": {"qdd_max": [0.05, 0.05, 0.05]},
        },
        "task": {"type": "point_to_point", "q_start": [0.0, 0.5, 0.5], "goal": [0.1, 0.6]},
        "planner": {"starts": 1, "max_iterations": 100},
    }
    (tmp_path / "slow.toml").write_text(toml_dumps(scenario))
    out = tmp_path / "slow.npz"
    r = run("plan", str(tmp_path / "slow.toml"), "-o", str(out))
    assert r.returncode == 1, r.stdout + r.stderr
    assert "FAILED" in r.stdout and "violated by" in r.stdout
    traj = load_trajectory(out)
    assert not traj.success and "violated by" in traj.message


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (
            "duration = 1.0\n[arm]\nlengths = [0.4]\nmasses = [-1.0]\n",
            "arm.masses[0] must be > 0, got -1.0",
        ),
        ("duration = = 1", "invalid TOML"),
        ("durashun = 1.0", "unknown key 'durashun'"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, content, message):
    (tmp_path / "bad.toml").write_text(content)
    r = run("plan", str(tmp_path / "bad.toml"))
    assert r.returncode == 2
    assert message in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_missing_file_and_bad_arguments_exit_2(tmp_path):
    r = run("plan", str(tmp_path / "none.toml"))
    assert r.returncode == 2 and "no such file" in r.stderr and "Traceback" not in r.stderr
    r = run("plan")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    r = run("frobnicate")
    assert r.returncode == 2


def test_every_kind_of_bad_scenario_exits_2_naming_the_key(tmp_path, capsys):
    """The loader's refusals (see test_scenario.py) reach the command line as exit 2 with
    the key in a one-line message."""
    from test_scenario import GOOD, PATH, with_

    from cli import main

    cases = [
        (GOOD, "arm.masses", [1.0, -1.0, 1.0], "arm.masses[1] must be > 0, got -1.0"),
        (GOOD, "arm.lenghts", [0.4, 0.3, 0.2], "unknown key 'lenghts' in [arm]"),
        (GOOD, "planner.objective", "speed", "planner.objective must be one of"),
        (GOOD, "planner.basis", "spline", "planner.basis must be one of"),
        (GOOD, "task.goal", [2.0, 0.0], "task.goal is out of reach"),
        (GOOD, "task.q_start", [0.1, 0.5], "task.q_start must have 3 entries"),
        (GOOD, "arm.limits.q_min", [-3.0, 4.0, -3.0], "arm.limits.q_min[1] must be <"),
        (GOOD, "duration", float("nan"), "duration must be a finite number, got nan"),
        (GOOD, "arm.gravity", float("inf"), "arm.gravity must be finite, got inf"),
        (PATH, "task.path", {"type": "curve"}, "task.path.type must be one of"),
        (
            PATH,
            "task.path",
            {"type": "line", "start": [0.5, 0.2], "end": [1.5, 0.2]},
            "task.path leaves the workspace",
        ),
        (PATH, "task.q_start", [0.0, 0.0, 0.0], "task.q_start is not on the path"),
    ]
    for i, (base, key, value, message) in enumerate(cases):
        f = tmp_path / f"bad{i}.toml"
        f.write_text(toml_dumps(with_(base, key, value)))
        assert main(["plan", str(f)]) == 2, key
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1, (key, err)


def test_version_prints_the_package_version():
    from importlib.metadata import version

    r = run("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"armplan {version('armplan')}"


def test_run_writes_the_recording_where_asked(tmp_path):
    rrd = tmp_path / "elsewhere" / "mine.rrd"
    r = run("run", "scenarios/paper_point_to_point.toml", "--out", str(tmp_path), "--rrd", str(rrd))
    assert r.returncode == 0, r.stdout + r.stderr
    assert rrd.stat().st_size > 0
    assert not (tmp_path / "paper_point_to_point.rrd").exists()
    assert (tmp_path / "paper_point_to_point.npz").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["model", "-o", "x.xml"], "give a scenario file or --paper-arm"),
        (
            ["model", "scenarios/paper_point_to_point.toml", "--paper-arm", "-o", "x.xml"],
            "give a scenario file or --paper-arm, not both",
        ),
        (["model", "--paper-arm"], "the following arguments are required: -o/--output"),
        (["model", "scenarios/missing.toml", "-o", "x.xml"], "no such file"),
    ],
)
def test_model_argument_errors_exit_2(tmp_path, args, message):
    r = run(*args, cwd=ROOT)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr
    assert not (ROOT / "x.xml").exists()


def test_demo_on_a_folder_without_paper_scenarios_exits_2(tmp_path):
    (tmp_path / "other.toml").write_text("name = 'x'\n")
    r = run("demo", "--scenarios", str(tmp_path), "--out", str(tmp_path / "out"))
    assert r.returncode == 2
    assert f"--scenarios {tmp_path}: no paper_*.toml scenarios there" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "out").exists()
    missing = tmp_path / "nowhere"
    r = run("demo", "--scenarios", str(missing), "--out", str(tmp_path / "out"))
    assert (
        r.returncode == 2
        and r.stderr == f"armplan demo: error: --scenarios {missing}: does not exist\n"
    )


@pytest.mark.parametrize(
    ("args", "suffix"),
    [
        (["plan", "scenarios/paper_point_to_point.toml", "-o", "{d}/traj.json"], ".npz"),
        (["plan", "scenarios/paper_point_to_point.toml", "-o", "{d}/traj"], ".npz"),
        (["model", "--paper-arm", "-o", "{d}/arm.mjcf"], ".xml"),
    ],
)
def test_an_output_named_for_another_format_is_refused(tmp_path, args, suffix):
    args = [a.replace("{d}", str(tmp_path)) for a in args]
    r = run(*args, cwd=ROOT)
    assert r.returncode == 2 and f"give a name ending in {suffix}" in r.stderr
    assert len(r.stderr.splitlines()) == 1 and list(tmp_path.iterdir()) == []
