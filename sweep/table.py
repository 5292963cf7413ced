"""The results table on disk: ``results.parquet`` and the journals of runs under way.

While a sweep runs, each finished row is appended to the run's journal
(``.journal/run-*.arrows``, an Arrow IPC stream, one record batch per row, flushed at
once), so a crash or Ctrl-C loses no finished row: a journal cut short mid-row reads back
up to its last whole row. At the end of a run (and on Ctrl-C) the journals and any earlier
``results.parquet`` are merged into a new ``results.parquet`` (written atomically), rows in
the sweep's point order, one per ``scenario_hash``, and the journals are removed. A later
run into the same folder reads the table and any journals left by a crash, and skips the
points they hold, except those that ended in ``error`` or ``timeout``: those are planned
again (with a longer ``--timeout``, say) and their new rows replace the old.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import IO, Any

import pyarrow as pa
import pyarrow.parquet as pq

from planner.fileio import atomic_path

from .errors import SweepError

__all__ = ["RESULTS_NAME", "ResultStore"]

RESULTS_NAME = "results.parquet"
#: Statuses of rows that say how a run went rather than what the scenario gives: a later
#: run into the same folder plans these points again.
RETRIED = ("error", "timeout")
#: What :meth:`ResultStore.done` reads of each row.
_DONE_COLUMNS = ("scenario_hash", "status", "validation", "objective")
_JOURNALS = ".journal"


def _read_journal(path: Path) -> list[pa.RecordBatch]:
    """The whole rows of a journal (a tail cut short by a crash is left out)."""
    batches: list[pa.RecordBatch] = []
    try:
        with pa.OSFile(str(path)) as f:
            reader = pa.ipc.open_stream(f)
            while True:
                try:
                    batches.append(reader.read_next_batch())
                except StopIteration:
                    break
    except (pa.ArrowInvalid, OSError):
        pass  # empty, or cut short by an interrupted run: keep what was read
    return batches


class ResultStore:
    """``out_dir``'s results for one schema.

    Use: :meth:`open` (returns the hashes already done), :meth:`append` per finished row,
    :meth:`merge` at the end.
    """

    def __init__(self, out_dir: str | os.PathLike[str], schema: pa.Schema) -> None:
        self.out = Path(out_dir)
        self.schema = schema
        self.results_path = self.out / RESULTS_NAME
        self._journal: Path | None = None
        self._file: IO[bytes] | None = None
        self._writer: pa.ipc.RecordBatchStreamWriter | None = None
        self.rows_written = 0
        self._lock: IO[bytes] | None = None

    def _check_schema(self, found: pa.Schema, where: Path) -> None:
        if not found.equals(self.schema):
            mine = ", ".join(self.schema.names)
            raise SweepError(
                f"{where} holds the results of a sweep with other columns "
                f"({', '.join(found.names)}; this sweep: {mine}); choose another --out "
                "folder or remove it"
            )

    def _journals(self) -> list[Path]:
        return sorted((self.out / _JOURNALS).glob("run-*.arrows"))

    def done(self, validated: bool = False) -> set[str]:
        """The hashes of the rows already on disk (table and journals) whose outcome is
        the scenario's own (every status but ``error`` and ``timeout``, which a rerun
        tries again); with ``validated``, a plan's row only once it holds MuJoCo's verdict
        (a sweep resumed with ``--validate`` validates what an earlier run without it
        planned). Checks that the folder holds this sweep's columns."""
        hashes: set[str] = set()

        def add(batch: pa.RecordBatch | pa.Table) -> None:
            for h, s, verdict, objective in zip(
                *(batch.column(c).to_pylist() for c in _DONE_COLUMNS), strict=True
            ):
                unchecked = validated and verdict is None and objective is not None
                if s in RETRIED or unchecked:
                    hashes.discard(h)
                else:
                    hashes.add(h)

        if self.results_path.exists():
            try:
                found = pq.read_schema(self.results_path)
            except (pa.ArrowInvalid, OSError) as exc:
                where = self.results_path
                raise SweepError(f"{where}: not a readable Parquet file: {exc}") from None
            self._check_schema(found, self.results_path)
            add(pq.read_table(self.results_path, columns=list(_DONE_COLUMNS)))
        for j in self._journals():
            for b in _read_journal(j):
                self._check_schema(b.schema, j)
                add(b)
        return hashes

    def open(self, validated: bool = False) -> set[str]:
        """Take the folder (one run at a time), start this run's journal; returns
        :meth:`done` (``validated`` as there)."""
        self.out.mkdir(parents=True, exist_ok=True)
        lock = open(self.out / ".lock", "wb")  # noqa: SIM115 (held until close())
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.close()
            raise SweepError(f"{self.out}: another sweep is writing into this folder") from None
        self._lock = lock
        try:
            hashes = self.done(validated)
        except BaseException:
            self.release()
            raise
        folder = self.out / _JOURNALS
        folder.mkdir(parents=True, exist_ok=True)
        self._journal = folder / f"run-{time.time_ns()}-{os.getpid()}.arrows"
        self._file = open(self._journal, "wb")  # noqa: SIM115 (closed in close())
        self._writer = pa.ipc.new_stream(self._file, self.schema)
        self._file.flush()
        return hashes

    def append(self, row: Mapping[str, Any]) -> None:
        """Write one finished row to the journal, at once."""
        if self._writer is None or self._file is None:
            raise RuntimeError("ResultStore.append before open")
        self._writer.write_batch(pa.RecordBatch.from_pylist([dict(row)], schema=self.schema))
        self._file.flush()
        self.rows_written += 1

    def close(self) -> None:
        """Close this run's journal (it stays on disk until :meth:`merge`)."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self._file is not None:
            self._file.close()
            self._file = None

    def release(self) -> None:
        """Close the journal and let another run use the folder."""
        self.close()
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def merge(self, order: Mapping[str, int]) -> pa.Table:
        """Merge the table and every journal into ``results.parquet`` and return it: one
        row per hash (the last written wins: a rerun's row replaces an ``error`` or
        ``timeout`` row), sorted by ``order`` (hash -> point index;
        rows of hashes not in it come last, by hash)."""
        self.close()
        journals = self._journals()
        parts: list[pa.Table] = []
        if self.results_path.exists():
            parts.append(pq.read_table(self.results_path))
        for j in journals:
            batches = _read_journal(j)
            if batches:
                parts.append(pa.Table.from_batches(batches, self.schema))
        table = pa.concat_tables(parts) if parts else self.schema.empty_table()
        hashes = table.column("scenario_hash").to_pylist()
        last = {h: i for i, h in enumerate(hashes)}
        unknown = len(order)
        keys = sorted(last, key=lambda h: (order.get(h, unknown), h))
        table = table.take(pa.array([last[h] for h in keys], type=pa.int64()))
        with atomic_path(self.results_path) as tmp:
            pq.write_table(table, tmp)
        for j in journals:
            j.unlink(missing_ok=True)
        with contextlib.suppress(OSError):  # not empty: another run's journal is there
            (self.out / _JOURNALS).rmdir()
        return table
