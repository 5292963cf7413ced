"""Numbers as people read them in messages and labels."""

from __future__ import annotations

from collections.abc import Iterable

__all__ = ["vector_text"]


def vector_text(values: Iterable[float], spec: str = ".3f") -> str:
    """``(x1, x2, ...)`` with each entry in the format ``spec``."""
    return "(" + ", ".join(format(float(x), spec) for x in values) + ")"
