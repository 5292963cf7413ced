"""Feedback on long work: on a terminal, one status line rewritten in place; otherwise a line
on stderr every few seconds once the work has taken more than a couple of seconds; nothing
with ``--quiet``. Every line says how long the work has run."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """A callback for progress messages.

    Args:
        stream: where to write (stderr by default).
        quiet: say nothing.
        delay: [s] silence before the first line when the stream is not a terminal.
        period: [s] least time between lines when the stream is not a terminal.
    """

    def __init__(
        self,
        stream: TextIO | None = None,
        *,
        quiet: bool = False,
        delay: float = 2.0,
        period: float = 5.0,
    ) -> None:
        self.out = stream or sys.stderr
        self.quiet = quiet
        self.terminal = self.out.isatty()
        self.delay, self.period = delay, period
        self.t0 = time.monotonic()
        self.last = -float("inf")
        self.width = 0

    def __call__(self, message: str) -> None:
        if self.quiet:
            return
        now = time.monotonic()
        elapsed = now - self.t0
        text = f"[{elapsed:5.1f} s] {message}"
        if self.terminal:
            if now - self.last < 0.1:
                return
            text = text[:150]
            self.out.write("\r" + text + " " * max(0, self.width - len(text)))
            self.width = len(text)
        else:
            if elapsed < self.delay or now - self.last < self.period:
                return
            self.out.write(text + "\n")
        self.out.flush()
        self.last = now

    def done(self) -> None:
        """Clear the status line (on a terminal) before the results are printed."""
        if self.terminal and not self.quiet and self.width:
            self.out.write("\r\033[K")
            self.out.flush()
            self.width = 0
