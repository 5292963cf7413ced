"""The package's exceptions.

Every error armplan raises on purpose derives from :class:`ArmplanError`, so a script can
catch them all in one clause; input errors also derive from :class:`ValueError`. Messages
name the offending field (``arm.masses[1] must be > 0, got -1.0``) and say what is allowed.
"""

from __future__ import annotations

__all__ = [
    "ArmError",
    "ArmplanError",
    "PlanError",
    "ScenarioError",
    "TrajectoryFileError",
]


class ArmplanError(Exception):
    """Base class of every error raised by armplan."""


class ArmError(ArmplanError, ValueError):
    """Invalid arm parameters (lengths, masses, inertias, limits, ...)."""


class ScenarioError(ArmplanError, ValueError):
    """An invalid scenario: bad TOML, unknown key, wrong type, unreachable goal, ..."""


class TrajectoryFileError(ArmplanError, ValueError):
    """A trajectory file that is missing, malformed or inconsistent."""


class PlanError(ArmplanError):
    """Planning could not even be attempted (for example the start is in collision).

    A solve that runs but ends infeasible is not an exception: it returns a result with
    ``success = False`` and a ``message`` naming the violated constraint.
    """
