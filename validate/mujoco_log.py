"""MuJoCo's warnings, kept out of the user's folder and terminal.

By default MuJoCo prints each warning and appends it to ``MUJOCO_LOG.TXT`` in the current
folder (megabytes of them for one unstable simulation). Importing :mod:`validate` turns both
off and routes the warnings here instead: :func:`collect` gathers them over a block of work,
and validation reports their count and the first of them as a check.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import mujoco

__all__ = ["collect", "quiet"]

_sink: list[list[str]] = []


def _warning(message: str) -> None:
    if _sink:
        _sink[-1].append(str(message))


def quiet() -> None:
    """Stop MuJoCo writing its log file and printing warnings; send them to :func:`collect`."""
    config = mujoco.MjLogConfig.get()
    config.logto_file = False
    config.logto_console = False
    config.set()
    mujoco.set_mju_user_warning(_warning)


@contextmanager
def collect() -> Iterator[list[str]]:
    """The warnings MuJoCo gives during the block, in order."""
    found: list[str] = []
    _sink.append(found)
    try:
        yield found
    finally:
        _sink.remove(found)


quiet()
