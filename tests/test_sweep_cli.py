"""``armplan sweep``: exit 2 naming the key for a bad sweep file, before any work; a summary
and exit 0 or 1; Ctrl-C exits 130 with one line, keeps the finished rows, and a rerun
finishes the rest."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pyarrow.parquet as pq
from sweep_cases import SHELF, write_sweep

from cli import main

ARMPLAN = [sys.executable, "-m", "cli"]


def run(*args, **kw):
    return subprocess.run([*ARMPLAN, *args], capture_output=True, text=True, timeout=300, **kw)


def test_bad_sweep_files_exit_2_naming_the_key(tmp_path, capsys):
    cases = {
        '[axes]\n"arm.lenghts[0]" = [0.3]': 'axes."arm.lenghts[0]": the base scenario has no',
        "[axes]\nduration = { low = 1, high = 2 }": 'axes."duration": a range { low, high } needs',
        '[axes]\nduration = [2.0]\n[derived]\n"arm.masses[0]" = "open(1)"': (
            'derived."arm.masses[0]": only numbers, scenario keys'
        ),
    }
    for i, (body, message) in enumerate(cases.items()):
        path = write_sweep(tmp_path, body, base=SHELF, name=f"bad{i}")
        assert main(["sweep", str(path), "--out", str(tmp_path / f"out{i}")]) == 2
        out, err = capsys.readouterr()
        assert err.startswith(f"armplan sweep: error: {path}: {message}"), err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert out == ""
        assert not (tmp_path / f"out{i}").exists()
    assert main(["sweep", str(tmp_path / "missing.toml")]) == 2
    assert "missing.toml: no such file" in capsys.readouterr().err
    # Option errors are argparse's: exit 2 with its usage line.
    r = run("sweep", str(path), "--workers", "0")
    assert r.returncode == 2 and "--workers: expected an integer >= 1, got 0" in r.stderr


def test_an_out_that_is_a_file_exits_2_naming_out(tmp_path, capsys):
    path = write_sweep(tmp_path, "[axes]\nduration = [2.0]", base=SHELF, name="f")
    taken = tmp_path / "taken.toml"
    taken.write_text("keep")
    assert main(["sweep", str(path), "--out", str(taken), "-q"]) == 2
    _, err = capsys.readouterr()
    assert err == (
        f"armplan sweep: error: --out {taken} is not a folder; give a folder for the sweep's "
        "table and figures (missing folders are created)\n"
    )
    assert taken.read_text() == "keep"


def test_ctrl_c_keeps_rows_and_a_rerun_finishes(tmp_path, capsys):
    # 25 short plans; the first point's derived mass divides by zero (an invalid row).
    body = (
        "[axes]\nduration = { start = 5.0, stop = 15.0, num = 25 }\n[derived]\n"
        '"arm.masses[0]" = "1.0 + 0.0 / (duration - 5.0)"'
    )
    path = write_sweep(tmp_path, body, name="p2p")
    out = tmp_path / "out"
    args = [*ARMPLAN, "sweep", str(path), "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(
        args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    journal = out / ".journal"
    deadline = time.monotonic() + 120
    # Ctrl-C once some rows are on disk (a journal holds a schema header of about 2 KB,
    # then a record batch per row).
    while time.monotonic() < deadline and proc.poll() is None:
        files = list(journal.glob("run-*.arrows")) if journal.exists() else []
        if files and files[0].stat().st_size > 8000:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    # Progress lines (stderr is no terminal here), then one line for the interruption.
    lines = stderr.strip().splitlines()
    assert lines[-1].startswith("armplan sweep: interrupted; "), stderr
    assert all(line.startswith("sweep p2p: ") for line in lines[:-1]), stderr
    kept = pq.read_table(out / "results.parquet")
    assert 2 <= kept.num_rows < 25
    assert f"{kept.num_rows} finished rows kept in {out / 'results.parquet'}" in lines[-1]
    # The rerun in this process (the same command, without a second interpreter's start-up).
    assert main(["sweep", str(path), "--out", str(out), "--workers", "2"]) == 1  # invalid point
    summary = capsys.readouterr().out
    final = pq.read_table(out / "results.parquet")
    assert final.num_rows == 25
    assert final["status"].to_pylist() == ["invalid"] + ["solved"] * 24
    assert final.slice(0, kept.num_rows).equals(kept)
    assert "sweep p2p: 25 points, 24 solved, 1 invalid" in summary
    assert f"{kept.num_rows} found done in {out}" in summary
    assert (
        'invalid (1), e.g. duration = 5 s, arm.masses[0] = None: derived."arm.masses[0]"' in summary
    )
    assert "best: J = " in summary and "at duration = 15 s" in summary
    assert f"table: {out / 'results.parquet'}" in summary
    assert "objective_vs_duration.png" in summary and (out / "objective_vs_duration.png").exists()
