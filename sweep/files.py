"""Atomic file output for the sweep layer: a temporary file in the target's folder, then a
rename over the target, so a reader never sees a half-written table or plot."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path"]


@contextmanager
def atomic_path(target: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path next to ``target`` (same suffix), renamed onto ``target`` when the
    block succeeds and removed when it raises."""
    final = Path(target)
    final.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{final.name}.", suffix=final.suffix, dir=final.parent)
    os.close(fd)
    path = Path(tmp)
    try:
        yield path
        with open(path, "rb+") as fh:
            os.fsync(fh.fileno())
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(path, 0o666 & ~mask)
        os.replace(path, final)
    except BaseException:
        path.unlink(missing_ok=True)
        raise
