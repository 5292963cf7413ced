"""Planning on one BLAS thread.

The planner's matrices are small (tens of columns): a multi-threaded BLAS only adds
synchronisation, and on a busy machine its threads fight each other and their neighbours
(measured: SLSQP's own routine from 0.1 ms to 6 ms per call on two loaded cores; B1 from
268 ms to 33 ms). So :func:`planner.plan` holds BLAS to one thread while it runs, and gives
the caller's setting back afterwards.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from functools import lru_cache

from threadpoolctl import ThreadpoolController

__all__ = ["one_blas_thread"]


@lru_cache(maxsize=1)
def _controller() -> ThreadpoolController:
    # Made once (inspecting the loaded libraries costs 0.2 ms; limiting with it, 10 us).
    return ThreadpoolController()


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """BLAS limited to one thread inside the block."""
    with _controller().limit(limits=1, user_api="blas"):
        yield
