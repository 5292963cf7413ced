"""Planning on one BLAS thread.

The planner's matrices are small (tens of columns): a multi-threaded BLAS only adds
synchronisation, and on a busy machine its threads fight each other and their neighbours
(measured: SLSQP's own routine from 0.1 ms to 6 ms per call on two loaded cores; B1 from
268 ms to 33 ms). So :func:`planner.plan` holds BLAS to one thread while it runs, and gives
the caller's setting back afterwards.

Finding the loaded BLAS libraries costs 0.3 to 2 ms (it walks the process's shared objects),
so the answer is kept until something may have loaded another: a module imported since, or a
backend that loaded its compiled code itself (:func:`libraries_changed`).
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache

from threadpoolctl import ThreadpoolController

__all__ = ["libraries_changed", "one_blas_thread"]

_loads = 0


def libraries_changed() -> None:
    """Say that compiled code was just loaded outside the import system (a backend's
    library through ctypes or by file), so that the next block looks for BLAS afresh."""
    global _loads
    _loads += 1


@lru_cache(maxsize=1)
def _controller(key: tuple[int, int]) -> ThreadpoolController:
    return ThreadpoolController()


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Every loaded BLAS limited to one thread inside the block."""
    with _controller((len(sys.modules), _loads)).limit(limits=1, user_api="blas"):
        yield
