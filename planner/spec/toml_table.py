"""Reading one TOML table of a scenario: typed getters that name the key path in every error,
and a check at construction that no key is unknown (with a suggestion for a typo)."""

from __future__ import annotations

import difflib
from collections.abc import Callable
from typing import Any

import numpy as np

from .._coerce import fmt, real_number
from ..errors import ScenarioError

__all__ = ["Table", "number_value", "points_value", "shown", "vector_value"]


def shown(x: Any) -> str:
    """A value as the user wrote it, numbers as floats: ``-1.0``, ``'speed'``."""
    return fmt(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else repr(x)


class Table:
    """A TOML table being read.

    Args:
        data: the table's contents (anything else is refused as not a table).
        path: its dotted key path (``arm.limits``; empty for the top level).
        known: the keys it may have.
    """

    def __init__(self, data: Any, path: str, known: tuple[str, ...]) -> None:
        if not isinstance(data, dict):
            raise ScenarioError(
                f"{path or 'the scenario'} must be a table, got {type(data).__name__}"
            )
        self.data, self.path, self.known = data, path, known
        for key in data:
            if key not in known:
                hint = difflib.get_close_matches(key, known, n=1)
                did = f"; did you mean '{hint[0]}'?" if hint else ""
                where = f"[{path}]" if path else "the top level"
                raise ScenarioError(
                    f"unknown key '{key}' in {where}{did or ';'} known keys: {', '.join(known)}"
                )

    def key(self, name: str) -> str:
        """The dotted path of ``name`` in this table."""
        return f"{self.path}.{name}" if self.path else name

    def has(self, name: str) -> bool:
        return name in self.data

    def raw(self, name: str, required: bool = False) -> Any:
        if name not in self.data:
            if required:
                raise ScenarioError(f"{self.key(name)} is required")
            return None
        return self.data[name]

    def number(
        self,
        name: str,
        default: float | None = None,
        *,
        required: bool = False,
        check: Callable[[float], bool] | None = None,
        allowed: str = "",
    ) -> float | None:
        v = self.raw(name, required)
        if v is None:
            return default
        return number_value(v, self.key(name), check, allowed)

    def choice(
        self, name: str, default: str | None, options: tuple[str, ...], required: bool = False
    ) -> str | None:
        v = self.raw(name, required)
        if v is None:
            return default
        if not isinstance(v, str) or v not in options:
            raise ScenarioError(
                f"{self.key(name)} must be one of "
                f"{', '.join(repr(o) for o in options)}, got {shown(v)}"
            )
        return v

    def string(self, name: str, default: str) -> str:
        v = self.raw(name)
        if v is None:
            return default
        if not isinstance(v, str) or not v.strip():
            raise ScenarioError(f"{self.key(name)} must be a non-empty string, got {shown(v)}")
        return v

    def vector(
        self,
        name: str,
        length: int | None = None,
        *,
        required: bool = False,
        allow_inf: bool = False,
    ) -> np.ndarray | None:
        v = self.raw(name, required)
        if v is None:
            return None
        return vector_value(v, self.key(name), length, allow_inf)

    def table(self, name: str, known: tuple[str, ...], required: bool = False) -> Table | None:
        v = self.raw(name, required)
        if v is None:
            return None
        return Table(v, self.key(name), known)


def number_value(
    v: Any,
    key: str,
    check: Callable[[float], bool] | None = None,
    allowed: str = "",
    allow_inf: bool = False,
) -> float:
    """``v`` as a real number (finite unless ``allow_inf``) that passes ``check``."""
    x = real_number(v, key, ScenarioError, allow_inf=allow_inf)
    if check is not None and not check(x):
        raise ScenarioError(f"{key} must be {allowed}, got {shown(x)}")
    return x


def vector_value(v: Any, key: str, length: int | None, allow_inf: bool = False) -> np.ndarray:
    """``v`` as a list of real numbers, ``length`` of them when given."""
    if not isinstance(v, list):
        raise ScenarioError(f"{key} must be a list of numbers, got {shown(v)}")
    if length is not None and len(v) != length:
        raise ScenarioError(f"{key} must have {length} entries, got {len(v)}")
    return np.array([number_value(x, f"{key}[{i}]", allow_inf=allow_inf) for i, x in enumerate(v)])


def points_value(v: Any, key: str, minimum: int) -> np.ndarray:
    """``v`` as (V, 2) [x, y] points, at least ``minimum`` of them."""
    if not isinstance(v, list) or len(v) < minimum:
        raise ScenarioError(f"{key} must be a list of at least {minimum} [x, y] points")
    return np.array([vector_value(p, f"{key}[{i}]", 2) for i, p in enumerate(v)])
