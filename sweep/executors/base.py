"""The executor interface: tasks in, finished rows out."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol

from ..worker import PointTask

__all__ = ["Executor", "Finished"]


@dataclass(frozen=True)
class Finished:
    """A point that ended: its task, its result columns, and the wall time [s] it took in
    the worker (or until it was given up)."""

    task: PointTask
    row: dict[str, Any]
    wall_s: float


class Executor(Protocol):
    """Runs tasks; a context manager that owns its workers."""

    name: str
    workers: int

    def run(self, tasks: Iterable[PointTask]) -> Iterator[Finished]:
        """Yield each task's outcome as it ends; pulls tasks only as workers free up."""
        ...

    def __enter__(self) -> Executor: ...

    def __exit__(self, *exc: object) -> None: ...
