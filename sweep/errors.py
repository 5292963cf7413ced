"""The sweep layer's exceptions.

A bad sweep file raises :class:`SweepError`, an :class:`planner.ArmplanError` and a
:class:`ValueError`, so the ``armplan`` command reports it in one line with exit status 2
before any plan runs. Its message names the key (``axes."arm.lengths[0]": ...``).
"""

from __future__ import annotations

from planner import ArmplanError

__all__ = ["SweepError"]


class SweepError(ArmplanError, ValueError):
    """An invalid sweep file or sweep argument (bad key, bad values, bad expression, ...)."""
