"""Sweeps on the local process pool: the Parquet table read back, its metrics against the
planner run directly, resume after an interruption or a crash, and faults as rows."""

from __future__ import annotations

import dataclasses
import shutil
import time

import numpy as np
import pyarrow.parquet as pq
import pytest
import sweep_hooks
from sweep_cases import FAST, FAULT_ROWS, FAULTS, write_sweep
from threadpoolctl import threadpool_limits

import planner
import sweep
from sweep.row import RESULT_COLUMNS, schema
from sweep.table import ResultStore

COLUMNS = [name for name, _ in RESULT_COLUMNS]


@pytest.fixture(scope="module")
def fast_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fast")
    path = write_sweep(folder, FAST, head="save_trajectories = true")
    return sweep.run(path, out=folder / "out", workers=2, plots=False)


def test_table_on_disk_is_the_returned_table(fast_run):
    table = pq.read_table(fast_run.results_path)
    assert table.column_names == ["duration", "arm.masses[1]", *COLUMNS]
    assert table.equals(fast_run.table)
    assert table.num_rows == 6 and fast_run.ok and fast_run.counts() == {"solved": 6}
    # Rows in point order: the grid's last axis fastest.
    pairs = list(
        zip(table["duration"].to_pylist(), table["arm.masses[1]"].to_pylist(), strict=True)
    )
    assert pairs == [(t, m) for t in (5.0, 10.0, 15.0) for m in (1.0, 2.0)]
    assert not (fast_run.out_dir / ".journal").exists()


def test_metrics_match_the_planner_run_directly(fast_run):
    base = planner.load_scenario(fast_run.spec.base_path)
    rows = [r for r in fast_run.table.to_pylist() if r["arm.masses[1]"] == 2.0]  # the base's
    assert len(rows) == 3
    for row in rows:
        with threadpool_limits(1):
            result = planner.plan(dataclasses.replace(base, duration=row["duration"]))
        tr = result.trajectory
        assert row["objective"] == pytest.approx(result.objective, rel=1e-12, abs=0)
        assert row["iterations"] == result.iterations
        assert row["unit"] == result.unit == "W^2 s"
        assert row["tip_error_m"] == pytest.approx(result.check("goal.tip").measured, abs=1e-15)
        assert row["max_abs_tau"] == pytest.approx(np.abs(tr.tau).max(axis=0), rel=1e-12)
        peak = np.max(np.sum(np.abs(tr.qd * tr.tau), axis=1))
        assert row["peak_power_w"] == pytest.approx(peak, rel=1e-12)
        assert row["min_clearance_m"] is None and row["validation"] is None
        saved = planner.load_trajectory(fast_run.out_dir / row["trajectory"])
        assert saved.objective_value == row["objective"]
        assert planner.parse_scenario(saved.scenario_text).duration == row["duration"]


def test_rerun_skips_every_done_point_and_extends_a_grown_sweep(fast_run, tmp_path):
    again = sweep.run(fast_run.spec.path, out=fast_run.out_dir, workers=1, plots=False)
    assert (again.ran, again.skipped) == (0, 6)
    assert again.table.equals(fast_run.table)
    grown = write_sweep(tmp_path, FAST.replace("15.0]", "15.0, 20.0]"))
    more = sweep.run(grown, out=fast_run.out_dir, workers=1, plots=False)
    assert (more.ran, more.skipped) == (2, 6)
    assert more.table.slice(0, 6).drop(["trajectory"]).equals(fast_run.table.drop(["trajectory"]))
    assert more.table["duration"].to_pylist()[6:] == [20.0, 20.0]


def test_resuming_with_validate_validates_what_was_planned_without(fast_run, tmp_path):
    folder = tmp_path / "out"
    shutil.copytree(fast_run.out_dir, folder)
    checked = sweep.run(fast_run.spec.path, out=folder, workers=2, validate=True, plots=False)
    assert (checked.ran, checked.skipped) == (6, 0)
    ours = checked.table.slice(0, 6)  # the sweep's own points first (a grown sweep's after)
    assert ours["validation"].to_pylist() == ["passed"] * 6
    assert ours["objective"].to_pylist() == fast_run.table["objective"].to_pylist()
    again = sweep.run(fast_run.spec.path, out=folder, workers=1, validate=True, plots=False)
    assert (again.ran, again.skipped) == (0, 6)


def test_a_folder_of_another_sweep_is_refused(fast_run, tmp_path):
    other = write_sweep(tmp_path, "[axes]\nduration = [5.0]")
    with pytest.raises(sweep.SweepError, match="holds the results of a sweep with other columns"):
        sweep.run(other, out=fast_run.out_dir, plots=False)


def test_rows_of_a_crashed_run_are_kept(fast_run, tmp_path):
    """A run killed mid-way leaves its journal (the last row maybe cut short): the next run
    keeps every whole row and plans only the rest."""
    full = fast_run
    spec = full.spec
    store = ResultStore(tmp_path / "crashed", schema(spec))
    store.open()
    rows = full.table.to_pylist()
    for row in rows[:3]:
        store.append(row)
    store.close()  # no merge: as if the process had died here
    journal = next((tmp_path / "crashed" / ".journal").glob("run-*.arrows"))
    with open(journal, "ab") as fh:  # and died while writing the fourth row
        fh.write(b"\xff\xff\xff\xff\x10\x02\x00\x00partial")
    store.release()
    resumed = sweep.run(spec, out=tmp_path / "crashed", workers=2, plots=False)
    assert (resumed.ran, resumed.skipped) == (3, 3)
    assert resumed.table.num_rows == 6
    # The same rows as the uninterrupted run, apart from the timing and the saved files.
    drop = ["solve_s", "trajectory"]
    assert resumed.table.drop(drop).equals(full.table.drop(drop))


def test_faults_become_rows_and_the_sweep_goes_on(tmp_path):
    path = write_sweep(tmp_path, FAULTS)
    t0 = time.perf_counter()
    outcome = sweep.run(
        path,
        out=tmp_path / "out",
        workers=2,
        timeout=2.0,
        plan=sweep_hooks.plan_with_faults,
        plots=False,
    )
    elapsed = time.perf_counter() - t0
    rows = {r["duration"]: r for r in outcome.table.to_pylist()}
    assert set(rows) == set(FAULT_ROWS)
    for duration, (status, message) in FAULT_ROWS.items():
        assert rows[duration]["status"] == status, (duration, rows[duration]["message"])
        assert rows[duration]["message"].startswith(message), rows[duration]["message"]
    assert "SIGKILL" in rows[7.0]["message"]
    assert rows[8.0]["message"] == "stopped after 2 s (the timeout)"  # by the worker itself
    assert rows[5.0]["objective"] > 0 and rows[11.0]["objective"] is None
    assert not outcome.ok
    assert elapsed < 30  # the hung point is stopped, not waited for
    # A rerun plans the error and timeout points again (here with the plain planner) and
    # keeps the rest.
    again = sweep.run(path, out=tmp_path / "out", workers=2, plots=False)
    assert (again.ran, again.skipped) == (4, 3)
    status = {r["duration"]: r["status"] for r in again.table.to_pylist()}
    assert status == {
        5.0: "solved",
        6.0: "solved",
        7.0: "solved",
        8.0: "solved",
        9.0: "solved",
        10.0: "invalid",
        11.0: "invalid",
    }
    assert again.table.num_rows == 7


def test_bad_options_are_refused_before_any_work(tmp_path):
    path = write_sweep(tmp_path, FAST)
    with pytest.raises(sweep.SweepError, match="timeout must be > 0"):
        sweep.run(path, out=tmp_path / "o", timeout=0)
    with pytest.raises(sweep.SweepError, match="executor must be 'local' or 'ray'"):
        sweep.run(path, out=tmp_path / "o", executor="dask")
    assert not (tmp_path / "o" / "results.parquet").exists()
