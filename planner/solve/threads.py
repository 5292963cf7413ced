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

from threadpoolctl import ThreadpoolController

__all__ = ["one_blas_thread"]


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Every BLAS loaded at entry limited to one thread inside the block. The libraries are
    looked up afresh each time (0.3 ms), so one loaded since the last block is held too."""
    with ThreadpoolController().limit(limits=1, user_api="blas"):
        yield
