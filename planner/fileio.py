"""Files in and out.

Out: every file is written to a temporary file in the target's folder, flushed to disk, then
renamed over the target, so an interrupted run never leaves a half-written file; a set of
files that belong together (a run's trajectory, report and recording) is renamed into place
together with interrupts held off, so it is never left mixed with an earlier run's. Errors
name the user's path, never the temporary one.

In: only regular files are read (a FIFO or a device would block or never end), up to a
stated size.
"""

from __future__ import annotations

import errno
import os
import signal
import stat
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO

__all__ = [
    "atomic_path",
    "atomic_paths",
    "atomic_write_bytes",
    "atomic_write_text",
    "interrupts_held",
    "read_text",
    "regular_file",
]

PathLike = str | os.PathLike[str]


def regular_file(path: PathLike, error: type[Exception], what: str = "file") -> Path:
    """``path`` as a Path, if it names an existing regular file; else ``error`` saying what
    it is instead."""
    p = Path(path)
    try:
        mode = p.stat().st_mode
    except FileNotFoundError:
        raise error(f"{p}: no such file") from None
    except OSError as exc:
        raise error(f"{p}: cannot read: {exc.strerror or exc}") from None
    if stat.S_ISDIR(mode):
        raise error(f"{p}: is a directory, not a {what}")
    if not stat.S_ISREG(mode):
        raise error(f"{p}: not a regular file (a FIFO, socket or device); give a {what}")
    return p


def read_text(path: PathLike, error: type[Exception], what: str, max_bytes: int) -> str:
    """The UTF-8 text of the regular file ``path``, at most ``max_bytes`` long."""
    p = regular_file(path, error, what)
    size = p.stat().st_size
    if size > max_bytes:
        raise error(f"{p}: {size} bytes; a {what} may be at most {max_bytes // 2**20} MiB")
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise error(f"{p}: cannot read: {exc.strerror or exc}") from None


def _named(exc: OSError, target: Path) -> OSError:
    """``exc`` as it concerns ``target`` (not a temporary file next to it)."""
    return OSError(exc.errno or errno.EIO, exc.strerror or str(exc), str(target))


def _temporary(target: Path, suffix: str) -> Path:
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(
            prefix=f".{target.name}.", suffix=suffix + ".tmp", dir=target.parent
        )
    except OSError as exc:
        raise _named(exc, target) from None
    os.close(fd)
    return Path(tmp)


def _commit(tmp: Path, target: Path) -> None:
    try:
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        # mkstemp makes the file private (0600); give it the mode a plain open would.
        os.chmod(tmp, _mode_for(target))
        os.replace(tmp, target)
    except OSError as exc:
        raise _named(exc, target) from None


@contextmanager
def atomic_path(path: PathLike, suffix: str = "") -> Iterator[Path]:
    """A temporary path next to ``path``; renamed onto ``path`` if the block succeeds,
    deleted if it raises. For writers that want a file name rather than a stream
    (``numpy.savez``, Rerun's file sink). ``suffix`` keeps writers that add an extension
    happy."""
    with atomic_paths([path], [suffix]) as (tmp,):
        yield tmp


@contextmanager
def atomic_paths(
    paths: Sequence[PathLike], suffixes: Sequence[str] | None = None
) -> Iterator[list[Path]]:
    """Temporary paths next to each of ``paths``, all renamed onto their targets if the block
    succeeds (with SIGINT and SIGTERM held off meanwhile, so the set lands whole), all
    deleted if it raises."""
    targets = [Path(p) for p in paths]
    tmps: list[Path] = []
    try:
        for target, suffix in zip(targets, suffixes or [""] * len(targets), strict=True):
            tmps.append(_temporary(target, suffix))
        yield tmps
        with interrupts_held():
            for tmp, target in zip(tmps, targets, strict=True):
                _commit(tmp, target)
    finally:
        for tmp in tmps:
            tmp.unlink(missing_ok=True)


@contextmanager
def interrupts_held() -> Iterator[None]:
    """SIGINT and SIGTERM are delivered after the block, not during it (a signal that
    arrives meanwhile is raised as soon as the block ends)."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not a POSIX thread
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _mode_for(target: Path) -> int:
    """The target's current permissions, or 0666 less the process umask for a new file."""
    try:
        return target.stat().st_mode & 0o777
    except FileNotFoundError:
        mask = os.umask(0)
        os.umask(mask)
        return 0o666 & ~mask


def _write(path: PathLike, mode: str, emit: Callable[[IO], None]) -> None:
    encoding = None if "b" in mode else "utf-8"
    with atomic_path(path) as tmp, open(tmp, mode, encoding=encoding) as fh:
        emit(fh)


def atomic_write_bytes(path: PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    _write(path, "wb", lambda fh: fh.write(data))


def atomic_write_text(path: PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    _write(path, "w", lambda fh: fh.write(text))
