"""A pool of worker processes on this machine, with per-point timeouts that really stop a
runaway plan.

Each worker is a separate process (started with ``spawn``, so no state is inherited from
the parent, and only once a point needs it) holding one point at a time, so at most
``workers`` points are in flight and the parent pulls the next point only when a worker
is free. A point past its timeout has its
worker killed (SIGKILL) and replaced; a worker that dies (killed, out of memory, a crash in
C code) is noticed through its process sentinel and replaced; either way the point becomes
a row. Workers ignore SIGINT: Ctrl-C reaches the parent, which stops them all.
"""

from __future__ import annotations

import itertools
import multiprocessing as mp
import os
import pickle
import signal
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any

from ..errors import SweepError
from ..row import failure_row
from ..worker import PlanFunction, PointTask, limit_blas, run_points, timeout_message
from .base import Finished

__all__ = ["LocalPool", "default_workers"]


def default_workers() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _worker_main(conn: Connection, plan: PlanFunction | None, timeout: float | None) -> None:
    """A worker's loop: a list of tasks in, their rows out, until ``None``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    limit_blas()
    import planner  # noqa: F401 (imported before "ready", so no task pays for it)

    conn.send(("ready", os.getpid()))
    while True:
        try:
            tasks = conn.recv()
        except EOFError:
            return
        if tasks is None:
            return
        conn.send(("done", run_points(tasks, plan, timeout)))


@dataclass
class _Worker:
    process: Any
    conn: Connection
    ready: bool = False
    task: PointTask | None = None
    started: float = 0.0
    pid: int = 0
    _closed: bool = field(default=False, repr=False)

    def stop(self, kill: bool) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            if kill:
                self.process.kill()
            else:
                self.conn.send(None)
        except (OSError, ValueError):
            pass
        self.process.join(timeout=None if kill else 5.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()
        self.process.close()


def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit status {exitcode}"


class LocalPool:
    """``workers`` processes on this machine.

    Args:
        workers: processes (default: the CPUs this process may use).
        timeout: the most a point may take [s] (load, plan, validation, saving), or None;
            kept by the worker, and by killing a worker that overruns it by ``grace`` [s].
        plan: the planning function the workers call (default :func:`planner.plan`); it
            must be importable by name (a module-level function), as the workers are
            separate interpreters.
    """

    name = "local"

    def __init__(
        self,
        workers: int | None = None,
        timeout: float | None = None,
        plan: PlanFunction | None = None,
        grace: float = 2.0,
    ) -> None:
        self.workers = workers or default_workers()
        self.grace = grace
        if self.workers < 1:
            raise ValueError("workers must be >= 1")
        self.timeout = timeout
        if plan is not None:
            try:
                pickle.dumps(plan)
            except (pickle.PicklingError, AttributeError, TypeError) as exc:
                raise SweepError(
                    f"plan: {plan!r} cannot be sent to worker processes ({exc}); give a "
                    "module-level function"
                ) from None
        self.plan = plan
        self._ctx = mp.get_context("spawn")
        self._pool: list[_Worker] = []
        self._entered = False
        self._exhausted = False

    @property
    def pids(self) -> list[int]:
        """The process ids of the running workers."""
        return [w.process.pid for w in self._pool]

    def _start(self) -> _Worker:
        parent, child = self._ctx.Pipe(duplex=True)
        process = self._ctx.Process(
            target=_worker_main,
            args=(child, self.plan, self.timeout),
            name="armplan-sweep-worker",
            daemon=True,
        )
        process.start()
        child.close()
        return _Worker(process, parent)

    def __enter__(self) -> LocalPool:
        self._entered = True
        return self

    def __exit__(self, *exc: object) -> None:
        interrupted = exc[0] is not None
        for w in self._pool:
            w.stop(kill=interrupted or w.task is not None)
        self._pool = []
        self._entered = False

    def _replace(self, w: _Worker) -> None:
        """Kill ``w``; start another in its place while points may still come."""
        w.stop(kill=True)
        if self._exhausted:
            self._pool.remove(w)
        else:
            self._pool[self._pool.index(w)] = self._start()

    def run(self, tasks: Iterable[PointTask]) -> Iterator[Finished]:
        """See :class:`~sweep.executors.base.Executor`."""
        if not self._entered:
            raise RuntimeError("LocalPool.run outside its with-block")
        source = iter(tasks)
        first = next(source, None)
        if first is None:
            return  # nothing to plan: no worker is started
        source = itertools.chain([first], source)
        while len(self._pool) < self.workers:
            self._pool.append(self._start())
        self._exhausted = False
        while True:
            if not self._exhausted:
                for w in self._pool:
                    if w.ready and w.task is None:
                        task = next(source, None)
                        if task is None:
                            self._exhausted = True
                            break
                        w.conn.send([task])
                        w.task, w.started = task, time.perf_counter()
            busy = [w for w in self._pool if w.task is not None]
            if self._exhausted and not busy:
                return
            wait_s = None
            if self.timeout is not None and busy:
                now = time.perf_counter()
                limit = self.timeout + self.grace
                wait_s = max(0.0, min(w.started + limit - now for w in busy))
            handles = {}
            for w in self._pool:
                handles[w.conn] = w
                handles[w.process.sentinel] = w
            ready = wait(list(handles), timeout=wait_s)
            seen: set[int] = set()
            for h in ready:
                w = handles[h]
                if id(w) in seen:
                    continue
                seen.add(id(w))
                yield from self._collect(w)
            if self.timeout is not None:
                now = time.perf_counter()
                for w in list(self._pool):
                    if w.task is not None and now - w.started > self.timeout + self.grace:
                        # The worker did not stop itself (a hang in C code): kill it.
                        task, wall = w.task, now - w.started
                        self._replace(w)
                        row = failure_row("timeout", timeout_message(self.timeout))
                        row["message"] += "; its worker did not respond and was killed"
                        yield Finished(task, row, wall)

    def _collect(self, w: _Worker) -> Iterator[Finished]:
        """What worker ``w`` has to say: ready, a result, or its death."""
        while w.conn.poll():
            try:
                kind, payload = w.conn.recv()
            except (EOFError, OSError):
                break
            if kind == "ready":
                w.ready, w.pid = True, payload
            elif kind == "done" and w.task is not None:
                task = w.task
                w.task = None
                for _index, row, wall in payload:
                    yield Finished(task, row, wall)
                return
        if not w.process.is_alive():
            task, code = w.task, w.process.exitcode
            wall = time.perf_counter() - w.started
            self._replace(w)
            if task is not None:
                message = f"the worker process died while planning this point ({_death(code)})"
                yield Finished(task, failure_row("error", message), wall)
            elif not w.ready:
                raise RuntimeError(f"a sweep worker failed to start ({_death(code)})")
