"""Run a sweep: points in, plans on an executor, rows to disk, the table and plots out.

:func:`run_sweep` is the one call for scripts and notebooks (it returns the table);
:func:`run` returns a :class:`SweepOutcome` with the counts and files as well (the
``armplan sweep`` command prints it). Both give the same rows whichever executor runs the
points, and both resume: points whose ``scenario_hash`` is already in the output folder are
skipped.
"""

from __future__ import annotations

import contextlib
import json
import signal
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TextIO

import pyarrow as pa

from .errors import SweepError
from .executors.base import Executor, Finished
from .points import Point, generate_points
from .progress import Progress
from .row import GOOD_VERDICTS, failure_row, schema
from .spec import SweepSpec, load_sweep
from .table import ResultStore
from .worker import PlanFunction, PointTask

__all__ = ["SweepInterrupted", "SweepOutcome", "run", "run_sweep"]


@dataclass(frozen=True, eq=False)
class SweepOutcome:
    """A finished (or interrupted) sweep.

    Attributes:
        spec: the sweep. table: every row in ``results_path``, in point order.
        out_dir: the folder of the table, plots and trajectories; plots: the figures
            written. executor, workers: what ran the points.
        ran: points finished in this run; skipped: points found done in ``out_dir``;
            duplicates: points whose scenario equals an earlier point's (one row for both).
        elapsed_s: wall time of this run [s].
    """

    spec: SweepSpec
    table: pa.Table
    out_dir: Path
    results_path: Path
    plots: tuple[Path, ...]
    executor: str
    workers: int
    ran: int
    skipped: int
    duplicates: int
    elapsed_s: float

    def counts(self) -> dict[str, int]:
        """Rows per status."""
        out: dict[str, int] = {}
        for s in self.table.column("status").to_pylist():
            out[s] = out.get(s, 0) + 1
        return out

    @property
    def ok(self) -> bool:
        """Every point solved, and with validation every verdict passed (or collides as
        its scenario asks)."""
        status = self.table.column("status").to_pylist()
        verdicts = self.table.column("validation").to_pylist()
        return all(s == "solved" for s in status) and all(
            v is None or v in GOOD_VERDICTS for v in verdicts
        )


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep: the finished rows are in :attr:`outcome`'s table on disk."""

    def __init__(self, outcome: SweepOutcome) -> None:
        rows, path = outcome.table.num_rows, outcome.results_path
        super().__init__(f"interrupted: {rows} rows kept in {path}")
        self.outcome = outcome


def _column_value(kind: str, value: Any) -> Any:
    if value is None:
        return None
    if kind == "float":
        return float(value)
    if kind == "list":
        return [float(x) for x in value]
    if kind == "json":
        return json.dumps(value)
    return value


def _make_executor(
    executor: str,
    workers: int | None,
    ray_address: str | None,
    timeout: float | None,
    plan: PlanFunction | None,
    batch: int,
) -> Executor:
    if executor == "local":
        from .executors.local import LocalPool

        return LocalPool(workers, timeout, plan)
    if executor == "ray":
        from .executors.ray_cluster import RayCluster

        return RayCluster(ray_address, workers, timeout, plan, batch=batch)
    raise SweepError(f"executor must be 'local' or 'ray', got {executor!r}")


def run(
    spec_or_path: SweepSpec | str | Path,
    *,
    out: str | Path | None = None,
    executor: Literal["local", "ray"] | Executor = "local",
    workers: int | None = None,
    ray_address: str | None = None,
    timeout: float | None = None,
    validate: bool = False,
    quiet: bool = True,
    stream: TextIO | None = None,
    plan: PlanFunction | None = None,
    batch: int = 1,
    plots: bool = True,
) -> SweepOutcome:
    """Run every point of a sweep not already in ``out`` and return the outcome.

    Args:
        spec_or_path: a sweep file or a :class:`SweepSpec`.
        out: the output folder (default ``out/NAME``).
        executor: ``local`` (processes on this machine), ``ray``, or an executor already
            entered (``with LocalPool(2) as pool: run(a, executor=pool); run(b,
            executor=pool)`` keeps its workers for both sweeps; ``workers``, ``timeout``,
            ``plan`` and ``batch`` are then the executor's own).
        workers: local processes, or the CPUs of a local Ray instance (default: this
            machine's CPUs).
        ray_address: a Ray cluster to join (default: start a local instance).
        timeout: the most one point may take [s] (None: no limit).
        validate: replay every plan in MuJoCo and record the verdict.
        quiet: no progress output; stream: where progress goes (stderr by default).
        plan: the planning function (default :func:`planner.plan`), importable by name.
        batch: points per Ray task.
        plots: write the figures next to the table.

    Raises:
        SweepError: a bad sweep file or folder, before any plan runs.
        SweepInterrupted: on Ctrl-C, after the finished rows are merged into the table.
    """
    t0 = time.perf_counter()
    spec = spec_or_path if isinstance(spec_or_path, SweepSpec) else load_sweep(spec_or_path)
    _check_options(timeout, workers)
    out_dir = Path(out) if out is not None else Path("out") / spec.name
    store = ResultStore(out_dir, schema(spec))
    owned = isinstance(executor, str)
    ex = (
        _make_executor(executor, workers, ray_address, timeout, plan, batch)
        if isinstance(executor, str)
        else executor
    )
    done = store.open(validated=validate)
    progress = Progress(spec.name, spec.count(), stream=stream, quiet=quiet)
    feed = _Feed(spec, out_dir, validate, done, store, progress, t0)
    table = _execute(feed, ex, owned, store)
    figures: tuple[Path, ...] = ()
    if plots:
        from .plots import write_plots

        figures = tuple(write_plots(table, spec, out_dir))
    return feed.outcome(table, figures, ex)


def _check_options(timeout: float | None, workers: int | None) -> None:
    if timeout is not None and not timeout > 0:
        raise SweepError(f"timeout must be > 0 [s], got {timeout!r}")
    if workers is not None and workers < 1:
        raise SweepError(f"workers must be >= 1, got {workers!r}")


class _Feed:
    """The points of one run on their way to the executor, and their rows on the way back.

    Points already done in the folder are skipped, repeats of an earlier point's scenario
    counted and skipped, invalid points written at once as ``invalid`` rows; the rest are
    sent as tasks (generated lazily, as the executor asks for them).
    """

    def __init__(
        self,
        spec: SweepSpec,
        out_dir: Path,
        validate: bool,
        done: set[str],
        store: ResultStore,
        progress: Progress,
        t0: float,
    ) -> None:
        self.spec, self.out_dir, self.validate = spec, out_dir, validate
        self.done, self.store, self.progress, self.t0 = done, store, progress, t0
        self.kinds = {a.name: a.kind for a in spec.axes} | {d.name: "float" for d in spec.derived}
        #: scenario hash -> point index, for every point met (the table's row order).
        self.order: dict[str, int] = {}
        #: points sent to the executor and not yet back, by index.
        self.pending: dict[int, Point] = {}
        self.counts = {"ran": 0, "skipped": 0, "duplicates": 0}

    def tasks(self) -> Iterator[PointTask]:
        """The tasks of the points still to plan, one at a time."""
        for p in generate_points(self.spec):
            if self._skipped(p):
                continue
            if p.error:
                self.write(p, failure_row("invalid", p.error))
                continue
            self.pending[p.index] = p
            yield self._task(p)

    def _skipped(self, p: Point) -> bool:
        """Whether ``p`` repeats an earlier point's scenario or is done in the folder."""
        if p.scenario_hash in self.order:
            self.counts["duplicates"] += 1
        else:
            self.order[p.scenario_hash] = p.index
            if p.scenario_hash not in self.done:
                return False
            self.counts["skipped"] += 1
        self.progress.done += 1
        return True

    def _task(self, p: Point) -> PointTask:
        spec = self.spec
        traj = f"trajectories/{p.scenario_hash[:16]}.npz" if spec.save_trajectories else None
        return PointTask(
            p.index,
            p.scenario_hash,
            p.text,
            spec.name,
            str(spec.base_path),
            self.validate,
            str((self.out_dir / traj).resolve()) if traj else None,
            traj,
        )

    def finished(self, fin: Finished) -> None:
        """A task came back: write its row."""
        self.write(self.pending.pop(fin.task.index), fin.row)

    def write(self, point: Point, row: dict[str, Any]) -> None:
        values = {k: _column_value(self.kinds[k], v) for k, v in point.values.items()}
        self.store.append({**values, **row, "scenario_hash": point.scenario_hash})
        self.counts["ran"] += 1
        self.progress.update(failed=row["status"] != "solved")

    def outcome(self, table: pa.Table, figures: tuple[Path, ...], ex: Executor) -> SweepOutcome:
        return SweepOutcome(
            self.spec,
            table,
            self.out_dir,
            self.store.results_path,
            figures,
            ex.name,
            ex.workers,
            self.counts["ran"],
            self.counts["skipped"],
            self.counts["duplicates"],
            time.perf_counter() - self.t0,
        )


def _execute(feed: _Feed, ex: Executor, owned: bool, store: ResultStore) -> pa.Table:
    """Run ``feed``'s tasks on ``ex`` (entering it if ``owned``) and merge the table; on
    Ctrl-C, merge the finished rows (further Ctrl-C held off) and raise
    :class:`SweepInterrupted`. The folder is released either way."""
    try:
        try:
            with ex if owned else contextlib.nullcontext(ex):
                feed.progress.show(force=True)
                for fin in ex.run(feed.tasks()):
                    feed.finished(fin)
        except KeyboardInterrupt:
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
            try:
                feed.progress.close()
                table = store.merge(feed.order)
            finally:
                signal.signal(signal.SIGINT, previous)
            raise SweepInterrupted(feed.outcome(table, (), ex)) from None
        feed.progress.close()
        return store.merge(feed.order)
    finally:
        store.release()


def run_sweep(spec_or_path: SweepSpec | str | Path, **options: Any) -> pa.Table:
    """Run a sweep (see :func:`run` for the options) and return its table: one row per
    point, the columns of :mod:`sweep.row`. ``table.to_pandas()`` gives a DataFrame."""
    return run(spec_or_path, **options).table
