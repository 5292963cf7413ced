"""Progress lines for long work: shown on a terminal, silent otherwise."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TextIO

__all__ = ["progress_printer"]


def progress_printer(stream: TextIO | None = None) -> Callable[[str], None] | None:
    """A callback that rewrites one status line on ``stream`` (stderr by default), or None
    when the stream is not a terminal."""
    out = stream or sys.stderr
    if not out.isatty():
        return None
    width = [0]

    def show(message: str) -> None:
        text = message[:120]
        out.write("\r" + text + " " * max(0, width[0] - len(text)))
        out.flush()
        width[0] = len(text)

    return show


def clear_line(stream: TextIO | None = None) -> None:
    out = stream or sys.stderr
    if out.isatty():
        out.write("\r\033[K")
        out.flush()
