"""Nothing is written where it should not be: scenario names become safe file stems inside
the folder asked for, outputs never replace inputs or files armplan did not write (unless
--force), output problems are found before any work and name the user's path, a run's files
land as one set, only regular files are read, and MuJoCo's log never lands in the user's
folder."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import time

import numpy as np
import pytest
from support import ROOT

from planner import ScenarioError, load_scenario, parse_scenario
from planner.spec.scenario import MAX_STEM, file_stem

ARMPLAN = [sys.executable, "-m", "cli"]
P2P = (ROOT / "scenarios" / "paper_point_to_point.toml").read_text()
SLOW = ROOT / "scenarios" / "inspection_polyline.toml"  # seconds to plan


def run(*args, cwd=None, timeout=600):
    return subprocess.run(
        [*ARMPLAN, *args], capture_output=True, text=True, cwd=cwd or ROOT, timeout=timeout
    )


def named(name: str) -> str:
    """The paper's point-to-point scenario under another name (a TOML basic string)."""
    escaped = "".join(f"\\u{ord(c):04x}" if ord(c) < 32 or c in '"\\' else c for c in name)
    return P2P.replace('name = "paper_point_to_point"', f'name = "{escaped}"')


@pytest.mark.parametrize(
    ("name", "stem"),
    [
        ("../../x", "x"),
        ("/etc/passwd", "etc_passwd"),
        ("a/b\\c", "a_b_c"),
        (".hidden", "hidden"),
        ("-rf", "rf"),
        ("two words", "two_words"),
        ("café", "cafe"),
        ("x" * 180, "x" * MAX_STEM),
    ],
)
def test_names_become_safe_stems(name, stem):
    assert file_stem(name) == stem
    assert parse_scenario(named(name)).file_stem == stem


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("..", "cannot be made into a file name"),
        ("///", "cannot be made into a file name"),
        ("line\nbreak", "must not contain control characters"),
        ("bell\a", "must not contain control characters"),
        ("x" * 300, "name must have at most 200 characters"),
    ],
)
def test_names_that_cannot_be_made_safe_are_refused_naming_the_key(name, message):
    with pytest.raises(ScenarioError, match=message) as info:
        parse_scenario(named(name))
    assert str(info.value).startswith("name")


def test_run_writes_only_inside_the_folder_asked_for(tmp_path):
    out = tmp_path / "a" / "b"
    scenario = tmp_path / "input.toml"
    scenario.write_text(named("../../escape"))
    r = run("run", str(scenario), "--out", str(out), "-q")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["escape.json", "escape.npz", "escape.rrd"]
    assert not list(tmp_path.glob("escape.*")) and not list((tmp_path / "a").glob("escape.*"))


def test_plan_never_overwrites_its_input_or_a_foreign_file(tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text(P2P)
    r = run("plan", str(scenario), "-o", str(scenario), "--force")
    assert r.returncode == 2 and "is an input of this command" in r.stderr
    assert scenario.read_text() == P2P
    foreign = tmp_path / "notes.npz"
    foreign.write_bytes(b"my own data")
    r = run("plan", str(scenario), "-o", str(foreign))
    assert r.returncode == 2 and f"{foreign} exists and is not an armplan trajectory" in r.stderr
    assert foreign.read_bytes() == b"my own data"
    # A trajectory armplan wrote is replaced without asking; --force replaces anything.
    assert run("plan", str(scenario), "-o", str(foreign), "--force").returncode == 0
    assert run("plan", str(scenario), "-o", str(foreign)).returncode == 0


def test_output_problems_are_found_before_solving_and_name_the_users_path(tmp_path):
    folder = tmp_path / "dir.npz"
    folder.mkdir()
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        cases = [
            (folder, f"{folder} is a folder"),
            (tmp_path / "file.txt" / "t.npz", "is not a folder"),
        ]
        if os.geteuid() != 0:  # the superuser may write into a read-only folder
            cases.append(
                (locked / "t.npz", f"cannot write {locked / 't.npz'}: the folder {locked}")
            )
        (tmp_path / "file.txt").write_text("x")
        for target, message in cases:
            t0 = time.perf_counter()
            r = run("plan", str(SLOW), "-o", str(target))
            took = time.perf_counter() - t0
            assert r.returncode == 2 and message in r.stderr, r.stderr
            assert ".tmp" not in r.stderr and "Traceback" not in r.stderr
            # Refused before the seconds-long solve (the process start is most of this).
            assert took < 10
    finally:
        locked.chmod(stat.S_IRWXU)


def test_missing_folders_are_created(tmp_path):
    target = tmp_path / "new" / "deeper" / "t.npz"
    r = run("plan", "scenarios/paper_point_to_point.toml", "-o", str(target), "-q")
    assert r.returncode == 0 and target.exists()
    assert "missing folders are created" in " ".join(run("plan", "--help").stdout.split())


def test_an_interrupted_run_leaves_the_earlier_set_whole(tmp_path, monkeypatch):
    """The recording fails after the trajectory and report are written: none of the three
    files of the earlier run changes, and no temporary file is left."""
    import validate.run

    scenario = load_scenario(ROOT / "scenarios" / "paper_point_to_point.toml")
    validate.run.run_scenario(scenario, tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert len(before) == 3

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(validate.run, "record", interrupted)
    with pytest.raises(KeyboardInterrupt):
        validate.run.run_scenario(scenario, tmp_path)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_a_runs_report_names_its_trajectory(tmp_path):
    import hashlib
    import json

    r = run("run", "scenarios/paper_point_to_point.toml", "--out", str(tmp_path), "-q")
    assert r.returncode == 0
    report = json.loads((tmp_path / "paper_point_to_point.json").read_text())
    digest = hashlib.sha256((tmp_path / "paper_point_to_point.npz").read_bytes()).hexdigest()
    assert report["planner"]["trajectory_sha256"] == digest


@pytest.mark.parametrize("what", ["scenario", "trajectory"])
def test_only_regular_files_are_read(tmp_path, what):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    args = (
        ["plan", str(fifo)]
        if what == "scenario"
        else ["validate", "scenarios/paper_point_to_point.toml", str(fifo)]
    )
    r = run(*args, timeout=60)  # a FIFO read would block until the timeout
    assert r.returncode == 2 and "not a regular file" in r.stderr


def test_mujoco_never_writes_its_log_in_the_working_folder(tmp_path):
    """A trajectory whose simulation blows up makes MuJoCo warn: validation reports it as a
    check, and no MUJOCO_LOG.TXT appears."""
    from planner import plan
    from validate import validate

    scenario = load_scenario(ROOT / "scenarios" / "paper_point_to_point.toml")
    traj = plan(scenario).trajectory
    wild = type(traj)(**{**traj.__dict__, "coefficients": traj.coefficients * 1e6})
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        report = validate(scenario, wild)
    finally:
        os.chdir(cwd)
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    warned = report.check("mujoco.warnings")
    assert warned.measured > 0 and not warned.passed and "Nan, Inf or huge value" in warned.where
    assert np.isfinite(traj.q).all()
