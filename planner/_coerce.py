"""Argument checks shared by the parameter types: turn user input into read-only arrays or
floats, or raise the given error class with a message naming the field and what is allowed."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import ArmplanError


def fmt(x: float) -> str:
    """A float as a user typed it: ``-1.0``, ``inf``, ``nan``, ``0.01``; to twelve digits, so
    that a value computed by a sweep (``0.1 * 3 - 0.304``) shows as ``-0.004``, not
    ``-0.0040000000000000036``, while one typed with up to twelve digits shows as typed.
    The one way armplan's messages show a number."""
    return repr(float(f"{float(x):.12g}"))


def readonly(a: NDArray[Any]) -> NDArray[Any]:
    """``a`` with its write flag cleared (the array itself, not a copy)."""
    a.flags.writeable = False
    return a


def real_vector(
    value: Any,
    name: str,
    error: type[ArmplanError],
    *,
    length: int | None = None,
    allow_inf: bool = False,
) -> NDArray[np.float64]:
    """A 1-D float64 copy of ``value``; every entry a real number (finite unless
    ``allow_inf``), ``length`` entries when given."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise error(f"{name} must be a list of numbers, got {type(value).__name__}")
    items = list(value) if not isinstance(value, np.ndarray) else list(value.reshape(-1))
    if isinstance(value, np.ndarray) and value.ndim != 1:
        raise error(f"{name} must be a flat list of numbers, got an array of shape {value.shape}")
    if length is not None and len(items) != length:
        raise error(f"{name} must have {length} entries (one per joint), got {len(items)}")
    out = np.empty(len(items))
    for i, v in enumerate(items):
        out[i] = real_number(v, f"{name}[{i}]", error, allow_inf=allow_inf)
    return out


def real_number(
    value: Any, name: str, error: type[ArmplanError], *, allow_inf: bool = False
) -> float:
    """``value`` as a float: a real number, not a bool, not NaN, finite unless ``allow_inf``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise error(f"{name} must be a number, got {type(value).__name__} {value!r}")
    x = float(value)
    if math.isnan(x):
        raise error(f"{name} must be a finite number, got nan")
    if math.isinf(x) and not allow_inf:
        raise error(f"{name} must be finite, got {fmt(x)}")
    return x


def require(ok: bool, error: type[ArmplanError], message: str) -> None:
    """Raise ``error(message)`` unless ``ok``."""
    if not ok:
        raise error(message)


def each_positive(a: NDArray[np.float64], name: str, error: type[ArmplanError]) -> None:
    for i, v in enumerate(a):
        require(v > 0, error, f"{name}[{i}] must be > 0, got {fmt(v)}")


def each_nonnegative(a: NDArray[np.float64], name: str, error: type[ArmplanError]) -> None:
    for i, v in enumerate(a):
        require(v >= 0, error, f"{name}[{i}] must be >= 0, got {fmt(v)}")
