"""What runs in a worker process for each point: load, plan, optionally validate, save.

The same function runs under every executor, so a point gives the same row whichever ran
it. BLAS is held to one thread per worker process (threadpoolctl): the workers are the
parallelism, and a multi-threaded BLAS on busy cores slows SLSQP many times over.

A point's timeout is kept in the worker itself by a real-time interval timer (SIGALRM):
at the limit the plan is interrupted where it stands, the point becomes a ``timeout`` row,
and the worker goes on with the next point. Code that does not return to the interpreter
(a hang inside a C extension) does not see the signal; the executors therefore also kill a
worker that overruns its timeout by a grace period.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import planner
import validate

from .row import failure_row, plan_row

__all__ = [
    "PlanFunction",
    "PointTask",
    "PointTimeout",
    "limit_blas",
    "run_point",
    "run_points",
    "timeout_message",
]

#: Plans a scenario: :func:`planner.plan` unless the caller gives another.
PlanFunction = Callable[[planner.Scenario], planner.PlanResult]

_BLAS_LIMITED = [False]


@dataclass(frozen=True)
class PointTask:
    """One point sent to a worker.

    Attributes:
        index: the point's place in the sweep. scenario_hash: its hash.
        text: the scenario's TOML. name: the scenario's name. source: where the base came from.
        validate: also replay the plan in MuJoCo (:func:`validate.validate`).
        trajectory_path: where to save the plan (absolute), or None; trajectory_name: the
            same, as the table records it (relative to the sweep's folder).
    """

    index: int
    scenario_hash: str
    text: str
    name: str
    source: str = ""
    validate: bool = False
    trajectory_path: str | None = None
    trajectory_name: str | None = None


class PointTimeout(BaseException):
    """Raised in a worker when a point reaches its timeout (a BaseException, so that no
    ``except Exception`` on the way swallows it)."""


def timeout_message(seconds: float) -> str:
    return f"stopped after {seconds:g} s (the timeout)"


@contextmanager
def _alarm(seconds: float | None) -> Iterator[None]:
    """Raise :class:`PointTimeout` in this (main) thread after ``seconds`` [s]."""
    if not seconds or threading.current_thread() is not threading.main_thread():
        yield
        return

    def fire(_signum: int, _frame: object) -> None:
        raise PointTimeout

    previous = signal.signal(signal.SIGALRM, fire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def limit_blas() -> None:
    """Hold BLAS and OpenMP pools in this process to one thread (once per process)."""
    if not _BLAS_LIMITED[0]:
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=1)
        _BLAS_LIMITED[0] = True


def _verdict(scenario: planner.Scenario, report: Any) -> str:
    failed = [c.name for c in report.failed]
    if not failed:
        return "passed"
    if scenario.obstacles and not scenario.options.avoid_obstacles and failed == ["contacts"]:
        return "collides, as asked (obstacles ignored)"
    return "FAILED: " + ", ".join(failed)


def _error(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def run_point(task: PointTask, plan: PlanFunction | None = None) -> dict[str, Any]:
    """The result columns of ``task`` (see :mod:`sweep.row`); never raises for a point's
    own problems: they become its ``status`` and ``message``."""
    limit_blas()
    try:
        scenario = validate.parse_scenario(task.text, name=task.name, source_path=task.source)
    except planner.ArmplanError as exc:
        return failure_row("invalid", str(exc))
    try:
        result = (plan or planner.plan)(scenario)
    except planner.PlanError as exc:
        return failure_row("infeasible", str(exc))
    except Exception as exc:
        return failure_row("error", _error(exc))
    row = plan_row(result, scenario)
    if task.validate:
        try:
            row["validation"] = _verdict(scenario, validate.validate(scenario, result.trajectory))
        except Exception as exc:
            row["validation"] = "error: " + _error(exc)
    if task.trajectory_path is not None:
        try:
            Path(task.trajectory_path).parent.mkdir(parents=True, exist_ok=True)
            result.trajectory.save(task.trajectory_path)
            row["trajectory"] = task.trajectory_name
        except OSError as exc:
            row["message"] += f"; trajectory not saved: {exc.strerror or exc}"
    return row


def run_points(
    tasks: Sequence[PointTask], plan: PlanFunction | None = None, timeout: float | None = None
) -> list[tuple[int, dict[str, Any], float]]:
    """(index, result columns, wall time [s]) of each task, in order; each task stopped
    after ``timeout`` [s] if given."""
    out = []
    for task in tasks:
        t0 = time.perf_counter()
        try:
            with _alarm(timeout):
                row = run_point(task, plan)
        except PointTimeout:
            row = failure_row("timeout", timeout_message(timeout or 0.0))
        out.append((task.index, row, time.perf_counter() - t0))
    return out
