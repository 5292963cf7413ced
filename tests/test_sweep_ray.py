"""Sweeps on a real local Ray instance (2 CPUs, bound to 127.0.0.1, started once for the
session): the same table as the local pool, faults as rows (a worker that kills itself is
retried by Ray, then given up), timeouts that stop the task."""

from __future__ import annotations

import time

import pyarrow.parquet as pq
import pytest
import sweep_hooks
from sweep_cases import FAST, FAULT_ROWS, FAULTS, write_sweep

import sweep
from sweep.executors.ray_cluster import RayCluster

ray = pytest.importorskip("ray")


@pytest.fixture(scope="session")
def ray_instance():
    from sweep.executors.ray_cluster import start_local_ray

    started = not ray.is_initialized()
    if started:
        start_local_ray(num_cpus=2)
    # The test hooks travel by value: Ray's workers need not import the tests folder.
    ray.cloudpickle.register_pickle_by_value(sweep_hooks)
    yield ray
    if started:
        ray.shutdown()


def test_the_instance_listens_on_loopback_only(ray_instance):
    assert ray.util.get_node_ip_address() == "127.0.0.1"
    assert ray.get_runtime_context().gcs_address.startswith("127.0.0.1:")
    assert ray.cluster_resources()["CPU"] == 2


def test_ray_and_local_tables_are_equal(ray_instance, tmp_path):
    path = write_sweep(tmp_path, FAST)
    local = sweep.run(path, out=tmp_path / "local", workers=2, plots=False)
    on_ray = sweep.run(path, out=tmp_path / "ray", executor="ray", plots=False)
    batched = sweep.run(path, out=tmp_path / "batched", executor="ray", batch=4, plots=False)
    assert on_ray.executor == "ray" and on_ray.workers == 2
    for other in (on_ray, batched):
        table = pq.read_table(other.results_path)
        assert table.drop(["solve_s"]).equals(local.table.drop(["solve_s"]))
        assert table.column("solve_s").null_count == 0


def test_faults_on_ray_become_rows(ray_instance, tmp_path):
    path = write_sweep(tmp_path, FAULTS)
    t0 = time.perf_counter()
    # A short grace (default 30 s) for the point that ignores its timeout; a timeout of 4 s,
    # not the local tests' 2 s: on a loaded host Ray takes seconds to report a killed worker.
    with RayCluster(timeout=4.0, plan=sweep_hooks.plan_with_faults, grace=3.0) as cluster:
        outcome = sweep.run(path, out=tmp_path / "out", executor=cluster, plots=False)
    assert time.perf_counter() - t0 < 45
    rows = {r["duration"]: r for r in outcome.table.to_pylist()}
    for duration, (status, expected) in FAULT_ROWS.items():
        message = expected.replace("after 2 s", "after 4 s")
        assert rows[duration]["status"] == status, (duration, rows[duration]["message"])
        assert rows[duration]["message"].startswith(message), rows[duration]["message"]
    assert "WorkerCrashedError" in rows[7.0]["message"]
    # The instance is still usable after its workers were killed.
    assert ray.get(ray.remote(lambda: 1).remote()) == 1
