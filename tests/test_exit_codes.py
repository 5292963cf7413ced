"""One exit-status rule for every command: 0 when the outcome is what the scenario asks, 1 when
not, 2 for bad input (for demo: after the other cases have run), 130 when interrupted, with
one line; and feedback on long work (none with --quiet)."""

from __future__ import annotations

import os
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


def test_long_work_reports_progress_unless_quiet():
    """Off a terminal: a line every few seconds once the work has taken two (a 30 s plan,
    read for 9 s and then interrupted); --quiet: none, and the same summary."""
    p = subprocess.Popen(
        [*ARMPLAN, "plan", "scenarios/polyline_5r.toml"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    time.sleep(9.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    lines = [line for line in err.splitlines() if line.strip()][:-1]  # the last: interrupted
    assert len(lines) >= 2 and all(line.startswith("[") and " s] " in line for line in lines)
    assert any("iteration" in line and "worst violation" in line for line in lines), lines
    case = ROOT / "scenarios" / "paper_p2p_obstacles.toml"
    loud, quiet = run("plan", str(case)), run("plan", str(case), "--quiet")
    assert quiet.stderr == "" and quiet.stdout == loud.stdout.replace(
        _solve_time(loud.stdout), _solve_time(quiet.stdout)
    )


def _solve_time(stdout: str) -> str:
    return next(line for line in stdout.splitlines() if "solve time" in line)


@pytest.mark.parametrize("delay", [0.3, 0.8, 1.5, 3.0])
def test_an_interrupt_at_any_moment_is_exit_130_and_one_line(delay):
    """From the moment armplan's own code runs (the interpreter's start-up, before it, is
    Python's): during imports, loading, planning."""
    p = subprocess.Popen(
        [*ARMPLAN, "plan", "scenarios/polyline_5r.toml", "-q"],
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


#: This checkout's cli, whatever is installed.
THIS_CHECKOUT = {**os.environ, "PYTHONPATH": str(ROOT)}


def run_launcher(tmp_path, body: str, cwd) -> subprocess.CompletedProcess:
    """Run a console script named ``armplan`` that imports cli, then runs ``body``."""
    launcher = tmp_path / "armplan"
    launcher.write_text("import os, signal, sys, time\nimport cli\n" + body)
    return subprocess.run(
        [sys.executable, str(launcher)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=THIS_CHECKOUT,
        timeout=120,
    )


def test_an_interrupt_after_armplans_first_line_is_held_until_main(tmp_path):
    """A console script named armplan that interrupts itself right after ``import cli`` (the
    moment before main() runs): exit 130, one line; imported by another program, cli holds
    nothing."""
    r = run_launcher(
        tmp_path,
        "os.kill(os.getpid(), signal.SIGINT)\n"
        "time.sleep(0.05)  # held: not raised here\n"
        "sys.exit(cli.main(['--help']))\n",
        cwd=ROOT,
    )
    assert r.returncode == 130 and r.stderr == "armplan: interrupted\n" and r.stdout == ""
    probe = "import signal, cli; print(sorted(signal.pthread_sigmask(signal.SIG_BLOCK, [])))"
    r = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, env=THIS_CHECKOUT
    )
    assert r.returncode == 0 and r.stdout.strip() == "[]"


def test_an_early_interrupt_never_shows_a_traceback_through_armplan():
    """SIGINT 0 to 40 ms after spawning the console script, inside CPython's own start-up
    and just after it: whatever CPython does with it before armplan's first line, no
    traceback ever passes through armplan's files, and once armplan reports the interrupt it
    is exit 130 with one line."""
    exe = shutil.which("armplan", path=os.path.dirname(sys.executable))
    if exe is None:
        pytest.skip("no armplan console script beside this Python")
    ours = tuple(str(ROOT / p) + os.sep for p in ("cli", "planner", "validate", "sweep"))
    cmd = [exe, "plan", "scenarios/paper_point_to_point.toml", "-q"]
    for delay_ms in range(0, 41, 2):
        p = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT
        )
        time.sleep(delay_ms / 1e3)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
        assert not any(path in err for path in ours), (delay_ms, err)
        if "interrupted" in err and "Traceback" not in err:
            assert err.strip().endswith(": interrupted") and len(err.strip().splitlines()) == 1
            assert p.returncode == 130, (delay_ms, p.returncode)


def test_an_interrupt_after_the_command_has_finished_keeps_its_status(tmp_path):
    """Once main() has returned (the work done and reported), an interrupt while Python
    unloads its libraries is held: the process ends with the command's own status."""
    r = run_launcher(
        tmp_path,
        "status = cli.main(['validate', 'no-such.toml', 'no-such.npz'])\n"
        "os.kill(os.getpid(), signal.SIGINT)\n"
        "time.sleep(0.05)\n"
        "sys.exit(status)\n",
        cwd=tmp_path,
    )
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "interrupted" not in r.stderr


@pytest.mark.parametrize(
    ("argv", "command"),
    [
        (["py", "-m", "cli", "plan"], True),
        (["py", "-mcli"], True),
        (["py", "-X", "importtime", "-W", "ignore", "-m", "cli"], True),
        (["py", "-I", "/venv/bin/armplan", "plan"], True),
        (["py", "-c", "armplan"], False),
        (["py", "-m", "pytest"], False),
        (["py", "-"], False),
        (["py", "tool.py", "armplan"], False),
    ],
)
def test_the_command_is_told_from_the_interpreters_command_line(argv, command, monkeypatch):
    import cli

    monkeypatch.setattr(sys, "orig_argv", argv)
    assert cli._run_as_the_command() is command
