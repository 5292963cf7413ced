"""Dotted scenario keys: ``duration``, ``arm.lengths[0]``, ``obstacles[1].vertices[2][0]``.

A key is a path into the TOML data of a scenario: table names separated by dots, list
elements by a non-negative index in brackets. :func:`parse_key` checks the syntax;
:func:`get_value` and :func:`set_value` walk a data dict (``set_value`` creates missing
tables, never missing list elements).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from .errors import SweepError

__all__ = ["Key", "get_value", "parse_key", "set_value"]

_COMPONENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")
_INDEX = re.compile(r"\[(\d+)\]")


@dataclass(frozen=True)
class Key:
    """A parsed key: ``text`` as written, ``parts`` the table names (str) and list
    indices (int) from the top of the scenario down."""

    text: str
    parts: tuple[str | int, ...]

    def overlaps(self, other: Key) -> bool:
        """Whether one key is the other or lies inside it (``arm.lengths`` and
        ``arm.lengths[0]``): both cannot be set by one sweep."""
        k = min(len(self.parts), len(other.parts))
        return self.parts[:k] == other.parts[:k]

    def __str__(self) -> str:
        return self.text


def parse_key(text: str, where: str) -> Key:
    """The key ``text``; ``where`` names it in messages (``axes."arm.lengths[0]"``)."""
    if not isinstance(text, str) or not text:
        raise SweepError(f"{where}: a key must be a non-empty string")
    parts: list[str | int] = []
    for comp in text.split("."):
        m = _COMPONENT.fullmatch(comp)
        if m is None:
            raise SweepError(
                f"{where}: {text!r} is not a scenario key; write table names joined by dots "
                "and list elements by index, e.g. arm.lengths[0] or duration"
            )
        parts.append(m.group(1))
        parts.extend(int(i) for i in _INDEX.findall(m.group(2)))
    return Key(text, tuple(parts))


def _describe(parts: tuple[str | int, ...]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def get_value(data: Any, key: Key) -> Any:
    """The value at ``key`` in ``data``; :class:`SweepError` if the path does not exist
    (messages say what is missing; callers put the key's place in front)."""
    node = data
    for i, part in enumerate(key.parts):
        node = _step(node, part, key, key.parts[: i + 1], create=False)
    return node


def set_value(data: dict[str, Any], key: Key, value: Any) -> None:
    """Set ``key`` in ``data`` in place, creating missing tables on the way; a list
    element must already exist (its list gives the length)."""
    node: Any = data
    for i, part in enumerate(key.parts[:-1]):
        below = key.parts[i + 1]
        node = _step(node, part, key, key.parts[: i + 1], create=not isinstance(below, int))
    last = key.parts[-1]
    _step(node, last, key, key.parts, create=False, check_only=True)
    node[last] = value


def _step(
    node: Any,
    part: str | int,
    key: Key,
    upto: tuple[str | int, ...],
    *,
    create: bool,
    check_only: bool = False,
) -> Any:
    if isinstance(part, int):
        if not isinstance(node, list):
            raise SweepError(
                f"{_describe(upto[:-1])} is not a list in the base scenario, "
                f"so it has no element [{part}]"
            )
        if part >= len(node):
            raise SweepError(
                f"{_describe(upto[:-1])} has {len(node)} elements in the base "
                f"scenario, so [{part}] does not exist; set the whole list instead"
            )
        return None if check_only else node[part]
    if not isinstance(node, dict):
        raise SweepError(f"{_describe(upto[:-1])} is not a table in the base scenario")
    if part not in node:
        if check_only:
            return None
        if not create:
            raise SweepError(f"the base scenario has no {_describe(upto)}")
        node[part] = {}
    return node[part]
