"""TOML text from scenario data, and the canonical form a point's hash is taken of.

Python reads TOML (``tomllib``) but does not write it; scenario data hold only tables,
arrays (of tables, or of values), strings, booleans, integers and floats, so a small writer
suffices. Floats are written with ``repr`` (shortest round-trip form), so
``tomllib.loads(dumps(data)) == data`` exactly.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

__all__ = ["canonical", "dumps"]

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _key(k: str) -> str:
    return k if _BARE.fullmatch(k) else _string(k)


def _string(s: str) -> str:
    # JSON's escapes are TOML basic-string escapes; TOML also wants DEL escaped.
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _is_table_array(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _table(data: dict[str, Any], prefix: str, lines: list[str]) -> None:
    simple = [(k, v) for k, v in data.items() if not isinstance(v, dict) and not _is_table_array(v)]
    for k, v in simple:
        lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in data.items():
        name = f"{prefix}.{_key(k)}" if prefix else _key(k)
        if isinstance(v, dict):
            lines.extend(["", f"[{name}]"])
            _table(v, name, lines)
        elif _is_table_array(v):
            for item in v:
                lines.extend(["", f"[[{name}]]"])
                _table(item, name, lines)


def dumps(data: dict[str, Any]) -> str:
    """``data`` (as ``tomllib`` returns it) as TOML text."""
    lines: list[str] = []
    _table(data, "", lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def canonical(data: Any) -> str:
    """A canonical text of ``data``: keys sorted, floats in shortest round-trip form,
    integers apart from floats (``1`` and ``1.0`` differ, as they do to the loader)."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
