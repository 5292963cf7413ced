"""Progress of a sweep: a bar on a terminal, a line every few seconds otherwise.

On a terminal (stderr by default)::

    shelf_power_duration [##########..........]  60/120  50%  3.1 plans/s  ETA 19 s  2 not solved

Elsewhere (a log, CI), the same facts as a plain line every ``interval`` seconds.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress", "format_duration"]


def format_duration(seconds: float) -> str:
    """``42 s``, ``3 min 05 s``, ``2 h 07 min``."""
    s = round(seconds)
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


class Progress:
    """Counts finished points and shows them.

    Args:
        name: the sweep's name. total: its points. done: points finished by earlier runs.
        stream: where to write (stderr by default); quiet: write nothing.
        interval: seconds between plain lines when ``stream`` is not a terminal.
    """

    def __init__(
        self,
        name: str,
        total: int,
        done: int = 0,
        stream: TextIO | None = None,
        quiet: bool = False,
        interval: float = 5.0,
        width: int = 24,
    ) -> None:
        self.name, self.total, self.done = name, total, done
        self.failed = 0
        self.out = stream or sys.stderr
        self.quiet = quiet
        self.tty = not quiet and self.out.isatty()
        self.interval, self.width = interval, width
        self._finished_here = 0
        self._first: float | None = None
        self._last = 0.0 if self.tty else time.perf_counter()
        self._shown = 0

    def _line(self) -> str:
        # The rate from the first finished point on: workers' start-up is not planning.
        elapsed = time.perf_counter() - (self._first or 0.0)
        n = self._finished_here - 1
        rate = n / elapsed if self._first is not None and n > 0 and elapsed > 0 else 0.0
        left = self.total - self.done
        eta = f"ETA {format_duration(left / rate)}" if rate > 0 and left > 0 else "ETA -"
        pct = 100.0 * self.done / self.total if self.total else 100.0
        fail = f"  {self.failed} not solved" if self.failed else ""
        counts = f"{self.done}/{self.total}  {pct:3.0f}%  {rate:.3g} plans/s  {eta}{fail}"
        if self.tty:
            full = int(self.width * self.done / self.total) if self.total else self.width
            bar = "#" * full + "." * (self.width - full)
            return f"{self.name} [{bar}] {counts}"
        return f"sweep {self.name}: {counts}"

    def update(self, failed: bool) -> None:
        """One more point finished (``failed``: not solved)."""
        self.done += 1
        self._finished_here += 1
        if self._first is None:
            self._first = time.perf_counter()
        self.failed += bool(failed)
        self.show()

    def show(self, force: bool = False) -> None:
        if self.quiet:
            return
        now = time.perf_counter()
        if self.tty:
            if force or now - self._last >= 0.1 or self.done == self.total:
                text = self._line()
                self.out.write("\r" + text + " " * max(0, self._shown - len(text)))
                self.out.flush()
                self._shown, self._last = len(text), now
        elif force or now - self._last >= self.interval:
            self.out.write(self._line() + "\n")
            self.out.flush()
            self._last = now

    def close(self) -> None:
        """End the bar's line (a terminal) so what follows starts on a fresh one."""
        if self.tty and self._shown:
            self.out.write("\r\033[K")
            self.out.flush()
            self._shown = 0
