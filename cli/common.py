"""What every command shares: the usage error, the options every command takes, and
printing aligned rows."""

from __future__ import annotations

import argparse

__all__ = [
    "DEFAULT_OUT",
    "UsageError",
    "add_common",
    "add_render",
    "count",
    "load",
    "print_rows",
]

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


def add_render(p: argparse.ArgumentParser) -> None:
    """``--no-render``: leave MuJoCo's view out of the recording."""
    p.add_argument(
        "--no-render",
        dest="render",
        action="store_false",
        help="leave MuJoCo's offscreen view of the simulation out of the recording "
        "(it is rendered by default where an OpenGL context can be made)",
    )


def _read_mjcf_arm(path: str, body: str | None) -> dict:
    """An arm read from MJCF (``[arm] mjcf``): MuJoCo is loaded only when a scenario asks."""
    from validate.mjcf_arm import read_arm

    return read_arm(path, body)


def load(path):
    """The scenario file at ``path``, its arm read from MJCF where it says so."""
    from planner import load_scenario

    return load_scenario(path, arm_reader=_read_mjcf_arm)


def count(k: int, noun: str) -> str:
    """``1 obstacle``, ``2 obstacles``."""
    return f"{k} {noun}{'' if k == 1 else 's'}"


def print_rows(rows: list[tuple[str, str]]) -> None:
    """``label  value`` lines, the labels padded to one width."""
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
