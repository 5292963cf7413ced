"""``armplan sweep SWEEP.toml``: run a design sweep and summarise it.

Exit status: 0 when every point is solved (and, with ``--validate``, passes or collides as
its scenario asks), 1 when some point is not, 2 for a bad sweep file or option (one line,
before any work), 130 on Ctrl-C (one line; the finished rows are kept in the table).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..common import UsageError

__all__ = ["configure", "execute"]

#: The modules the command needs, imported before it runs (with interrupts held).
MODULES = ("sweep",)
HELP = "plan many variants of a scenario into one Parquet table, with plots"

#: The default per-point timeout [s].
DEFAULT_TIMEOUT = 600.0


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a finite number of seconds >= 0, got {text}")
    return value


def configure(parser: argparse.ArgumentParser) -> None:
    """Add the ``sweep`` command's arguments to ``parser``."""
    parser.add_argument("sweep", type=Path, metavar="SWEEP.toml", help="the sweep file")
    parser.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="folder for results.parquet, the plots and trajectories (default: out/NAME; "
        "created if missing); a folder holding this sweep's results is resumed",
    )
    parser.add_argument(
        "--workers",
        type=_positive_int,
        metavar="N",
        help="local worker processes, or CPUs of the local Ray instance (default: the CPU count)",
    )
    parser.add_argument(
        "--ray",
        nargs="?",
        const="",
        default=None,
        metavar="ADDRESS",
        help="run on Ray: alone, a local instance bound to 127.0.0.1; with ADDRESS, join "
        "that cluster (e.g. auto or ray://head:10001); give it after the sweep file, or "
        "as --ray=ADDRESS",
    )
    parser.add_argument(
        "--timeout",
        type=_seconds,
        default=DEFAULT_TIMEOUT,
        metavar="SEC",
        help=f"stop a point after SEC seconds (default {DEFAULT_TIMEOUT:g}; 0: no limit)",
    )
    parser.add_argument("--validate", action="store_true", help="also replay every plan in MuJoCo")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress output")


def execute(args: argparse.Namespace) -> int:
    """Run the sweep ``args`` describe; returns the exit status (see the module docstring).
    A bad sweep file raises :class:`~sweep.errors.SweepError` (exit 2 in the caller)."""
    from sweep.run import SweepInterrupted, run
    from sweep.summary import summary_lines

    if args.out is not None and Path(args.out).exists() and not Path(args.out).is_dir():
        raise UsageError(
            f"--out {args.out} is not a folder; give a folder for the sweep's table and figures "
            "(missing folders are created)"
        )
    executor = "ray" if args.ray is not None else "local"
    try:
        outcome = run(
            args.sweep,
            out=args.out,
            executor=executor,
            workers=args.workers,
            ray_address=args.ray or None,
            timeout=args.timeout or None,
            validate=args.validate,
            quiet=args.quiet,
        )
    except SweepInterrupted as stop:
        o = stop.outcome
        print(
            f"armplan sweep: interrupted; {o.table.num_rows} finished rows kept in "
            f"{o.results_path} (run again to finish the rest)",
            file=sys.stderr,
        )
        return 130
    for line in summary_lines(outcome):
        print(line)
    return 0 if outcome.ok else 1
