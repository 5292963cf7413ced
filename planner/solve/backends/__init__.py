"""Solver backends behind one seam (:mod:`.base`): each adapter turns
:class:`~.base.NlpFunctions` into a :class:`~.base.BackendResult`. To add a backend, write a
:class:`~.base.Backend` subclass in its own module and register it in :data:`BACKENDS`."""

from __future__ import annotations

from .base import Backend, BackendResult, Monitor, NlpFunctions, SolverSettings
from .ipopt import IpoptBackend
from .slsqp import SlsqpBackend

__all__ = [
    "BACKENDS",
    "Backend",
    "BackendResult",
    "Monitor",
    "NlpFunctions",
    "SolverSettings",
    "available",
    "get_backend",
]

#: Backends by the name a scenario gives them.
BACKENDS: dict[str, type[Backend]] = {
    SlsqpBackend.name: SlsqpBackend,
    IpoptBackend.name: IpoptBackend,
}


def get_backend(name: str) -> Backend:
    """A new instance of the backend called ``name``."""
    try:
        return BACKENDS[name]()
    except KeyError:
        raise ValueError(f"unknown solver {name!r}; known: {', '.join(BACKENDS)}") from None


def available(name: str) -> str:
    """Why the backend ``name`` cannot run here ("" when it can)."""
    return BACKENDS[name].missing()
