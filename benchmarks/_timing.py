"""Timing helper shared by the benchmarks: the median of repeated runs."""

from __future__ import annotations

import statistics
import time
import tracemalloc
from collections.abc import Callable


def median_time(fn: Callable[[], object], *, repeats: int = 7, min_time: float = 0.05) -> float:
    """Median wall time of one call of ``fn`` [s]: each of ``repeats`` rounds runs ``fn``
    enough times to last at least ``min_time`` and records the mean; one warm-up call."""
    fn()
    t0 = time.perf_counter()
    fn()
    once = max(time.perf_counter() - t0, 1e-7)
    loops = max(1, int(min_time / once))
    rounds = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        rounds.append((time.perf_counter() - t0) / loops)
    return statistics.median(rounds)


def fmt_time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:8.1f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:8.2f} ms"
    return f"{seconds:8.2f} s "


def peak_memory(fn: Callable[[], object]) -> int:
    """Peak bytes allocated through Python's allocators (numpy's included) during one call
    of ``fn`` (memory MuJoCo allocates in C is not seen)."""
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def fmt_bytes(n: int) -> str:
    if n < 2**20:
        return f"{n / 2**10:7.1f} KiB"
    return f"{n / 2**20:7.1f} MiB"
