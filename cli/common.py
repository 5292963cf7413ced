"""What every command shares: the usage error, the options every command takes, and
printing aligned rows."""

from __future__ import annotations

import argparse

__all__ = ["DEFAULT_OUT", "UsageError", "add_common", "count", "print_rows"]

#: Where ``run`` and ``demo`` write by default: a folder git ignores, so that running them
#: never changes the committed recordings.
DEFAULT_OUT = "recordings/latest"


class UsageError(Exception):
    """Bad command-line input discovered after parsing (exit status 2)."""


def add_common(p: argparse.ArgumentParser, writes: bool = True) -> None:
    """``--quiet``, and ``--force`` for commands that write files."""
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
    if writes:
        p.add_argument(
            "--force",
            action="store_true",
            help="replace existing files that armplan did not write",
        )


def count(k: int, noun: str) -> str:
    """``1 obstacle``, ``2 obstacles``."""
    return f"{k} {noun}{'' if k == 1 else 's'}"


def print_rows(rows: list[tuple[str, str]]) -> None:
    """``label  value`` lines, the labels padded to one width."""
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
