"""What every command shares: the usage error, and printing aligned rows."""

from __future__ import annotations

__all__ = ["UsageError", "count", "print_rows"]


class UsageError(Exception):
    """Bad command-line input discovered after parsing (exit status 2)."""


def count(k: int, noun: str) -> str:
    """``1 obstacle``, ``2 obstacles``."""
    return f"{k} {noun}{'' if k == 1 else 's'}"


def print_rows(rows: list[tuple[str, str]]) -> None:
    """``label  value`` lines, the labels padded to one width."""
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
