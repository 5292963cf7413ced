"""Points as Ray tasks: on a local Ray instance bound to 127.0.0.1, or on a cluster.

One task per point (or per small batch, ``batch``), each asking for ``num_cpus=1``; at most
``in_flight`` tasks are submitted at a time (back-pressure: the sweep's points are
generated only as tasks finish). A task whose worker process or node dies is submitted
again, up to ``max_retries`` times (the executor retries rather than Ray, so that each
attempt is timed on its own); then the point becomes an ``error`` row. The timeout is kept
in the worker (:mod:`sweep.worker`); a task that does not stop itself is cancelled with
``force=True``, which kills its worker process, ``grace`` seconds past its timeout counted
from when it is assumed to start (tasks are taken to run in submission order, as many at
once as the cluster has CPUs). A batch that dies or is cancelled is run again one point
per task, so each point gets its own row.

Workers on a cluster need armplan installed (the same version as here).
"""

from __future__ import annotations

import os
import sys
import time
from collections import deque
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any

from ..errors import SweepError
from ..row import failure_row
from ..worker import PlanFunction, PointTask, run_points, timeout_message
from .base import Finished

__all__ = ["RayCluster", "start_local_ray"]


def _import_ray(local: bool) -> Any:
    """Import Ray; for a local instance, first make it use the loopback address."""
    if local:
        # Ray picks the node's address from its first network interface unless cluster
        # mode is off; with it off, every Ray server of the instance listens on 127.0.0.1.
        os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
        os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    try:
        import ray
    except ImportError:
        raise SweepError(
            "--ray needs Ray: pip install 'armplan[ray]' (or pip install ray)"
        ) from None
    if local and "ray._private.ray_constants" in sys.modules:
        # Ray imported before this call read the variable already.
        sys.modules["ray._private.ray_constants"].ENABLE_RAY_CLUSTER = False
    return ray


def start_local_ray(num_cpus: int) -> Any:
    """Start a local Ray instance of ``num_cpus`` CPUs bound to 127.0.0.1 (no dashboard);
    returns the ``ray`` module. Raises :class:`SweepError` if Ray would listen elsewhere."""
    ray = _import_ray(local=True)
    ray.init(
        num_cpus=num_cpus,
        include_dashboard=False,
        log_to_driver=False,
        logging_level="WARNING",
        _node_ip_address="127.0.0.1",
    )
    ip = ray.util.get_node_ip_address()
    if ip != "127.0.0.1":
        ray.shutdown()
        raise SweepError(f"the local Ray instance would listen on {ip}, not 127.0.0.1")
    return ray


@dataclass
class _InFlight:
    tasks: list[PointTask]
    submitted: float
    attempt: int = 1
    started: float | None = None


class RayCluster:
    """Ray as the executor.

    Args:
        address: a cluster to join (``ray.init(address=...)``, e.g. ``ray://head:10001`` or
            ``auto``); None starts a local instance (stopped again at the end) unless Ray is
            already initialised in this process, which is then used as it is.
        workers: CPUs of the local instance (default: this machine's).
        timeout: the most a point may take [s], or None.
        plan: the planning function (default :func:`planner.plan`).
        batch: points per task (1: one task per point).
        max_retries: times a point whose worker died is submitted again.
        in_flight: tasks submitted at once (default: twice the cluster's CPUs).
        grace: [s] beyond its timeout before a task that did not stop itself (a hang in C
            code) is cancelled, its worker killed; generous, as a task's start is estimated.
    """

    name = "ray"

    def __init__(
        self,
        address: str | None = None,
        workers: int | None = None,
        timeout: float | None = None,
        plan: PlanFunction | None = None,
        batch: int = 1,
        max_retries: int = 2,
        in_flight: int | None = None,
        grace: float = 30.0,
    ) -> None:
        if batch < 1:
            raise ValueError("batch must be >= 1")
        self.address = address
        self.timeout = timeout
        self.plan = plan
        self.batch = batch
        self.max_retries = max_retries
        self.grace = grace
        self._in_flight = in_flight
        self._requested = workers
        self.workers = 0
        self._ray: Any = None
        self._started = False

    def __enter__(self) -> RayCluster:
        from .local import default_workers

        if self.address is None:
            ray = _import_ray(local=True)
            if not ray.is_initialized():
                ray = start_local_ray(self._requested or default_workers())
                self._started = True
        else:
            ray = _import_ray(local=False)
            if not ray.is_initialized():
                try:
                    ray.init(address=self.address, log_to_driver=False, logging_level="WARNING")
                except (ConnectionError, RuntimeError, ValueError) as exc:
                    raise SweepError(f"--ray {self.address}: cannot join: {exc}") from None
                self._started = True
        self._ray = ray
        self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self._remote = ray.remote(num_cpus=1, max_retries=0)(run_points)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._started and self._ray is not None:
            self._ray.shutdown()
        self._ray = None

    def run(self, tasks: Iterable[PointTask]) -> Iterator[Finished]:
        """See :class:`~sweep.executors.base.Executor`."""
        ray = self._ray
        if ray is None:
            raise RuntimeError("RayCluster.run outside its with-block")
        errors = ray.exceptions
        limit = self._in_flight or 2 * self.workers
        source = iter(tasks)
        retry: deque[tuple[PointTask, int]] = deque()
        flights: dict[Any, _InFlight] = {}  # insertion order = submission order
        exhausted = False
        lost = (errors.WorkerCrashedError, errors.NodeDiedError, errors.ObjectLostError)
        try:
            while True:
                exhausted = self._submit(source, retry, flights, limit, exhausted)
                if not flights and exhausted and not retry:
                    return
                now = time.perf_counter()
                self._assume_started(flights, now)
                wait_s = self._wait_time(flights, now)
                ready, _ = ray.wait(list(flights), num_returns=1, timeout=wait_s)
                for ref in ready:
                    yield from self._collect(ray, ref, flights.pop(ref), retry, lost)
                if self.timeout is not None:
                    yield from self._expire(flights, retry)
        finally:
            for ref in flights:
                ray.cancel(ref, force=True)

    def _submit(
        self,
        source: Iterator[PointTask],
        retry: deque[tuple[PointTask, int]],
        flights: dict[Any, _InFlight],
        limit: int,
        exhausted: bool,
    ) -> bool:
        """Submit tasks until ``limit`` are in ``flights``: points to retry first (one per
        task, with their attempt numbers), then batches from ``source``; whether ``source``
        is exhausted (``exhausted``: it already was)."""
        while len(flights) < limit:
            attempt = 1
            if retry:
                task, attempt = retry.popleft()
                batch = [task]
            else:
                batch = [] if exhausted else self._take(source)
            if not batch:
                exhausted = True
                break
            ref = self._remote.remote(batch, self.plan, self.timeout)
            flights[ref] = _InFlight(batch, time.perf_counter(), attempt)
        return exhausted

    def _assume_started(self, flights: dict[Any, _InFlight], now: float) -> None:
        """Take the first ``workers`` tasks in submission order to have started by ``now``
        (``time.perf_counter()`` [s]) if they had not."""
        for f in list(flights.values())[: self.workers]:
            if f.started is None:
                f.started = now

    def _wait_time(self, flights: dict[Any, _InFlight], now: float) -> float:
        """How long to wait for a task to finish [s]: 1 s, or less if a started task's
        deadline (its timeout per point and ``grace`` past its start) comes first."""
        wait_s = 1.0
        if self.timeout is not None:
            ends = [
                f.started + self.timeout * len(f.tasks) + self.grace
                for f in flights.values()
                if f.started is not None
            ]
            wait_s = max(0.0, min([wait_s, *(e - now for e in ends)]))
        return wait_s

    def _collect(
        self,
        ray: Any,
        ref: Any,
        f: _InFlight,
        retry: deque[tuple[PointTask, int]],
        lost: tuple[type[BaseException], ...],
    ) -> Iterator[Finished]:
        """The rows of the finished task ``ref`` (``f`` its flight, ``ray`` the module), one
        per point; when Ray reports it failed, a batch's points go to ``retry`` one by one, a
        point whose worker was ``lost`` goes there again while attempts remain, else it
        becomes an error row."""
        try:
            results = ray.get(ref)
        except ray.exceptions.RayError as exc:
            if len(f.tasks) > 1:
                retry.extend((t, 1) for t in f.tasks)
                return
            if isinstance(exc, lost) and f.attempt <= self.max_retries:
                retry.append((f.tasks[0], f.attempt + 1))
                return
            wall = time.perf_counter() - (f.started or f.submitted)
            row = failure_row("error", _lost(exc, lost, f.attempt))
            yield Finished(f.tasks[0], row, wall)
            return
        for task, (_index, row, wall) in zip(f.tasks, results, strict=True):
            yield Finished(task, row, wall)

    def _take(self, source: Iterator[PointTask]) -> list[PointTask]:
        batch = []
        for task in source:
            batch.append(task)
            if len(batch) == self.batch:
                break
        return batch

    def _expire(
        self, flights: dict[Any, _InFlight], retry: deque[tuple[PointTask, int]]
    ) -> Iterator[Finished]:
        now = time.perf_counter()
        timeout = self.timeout or 0.0
        for ref, f in list(flights.items()):
            if f.started is not None and now - f.started > timeout * len(f.tasks) + self.grace:
                del flights[ref]
                self._ray.cancel(ref, force=True)
                if len(f.tasks) > 1:
                    retry.extend((t, 1) for t in f.tasks)
                else:
                    row = failure_row("timeout", timeout_message(timeout))
                    row["message"] += "; its worker did not respond and was killed"
                    yield Finished(f.tasks[0], row, now - f.started)


def _lost(exc: BaseException, lost: tuple[type, ...], attempts: int) -> str:
    if isinstance(exc, lost):
        tries = f"{attempts} attempt{'s' if attempts != 1 else ''}"
        return f"the worker process died while planning this point ({tries}; {type(exc).__name__})"
    first = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {first[0] if first else ''}".rstrip(": ")
