"""The ``armplan`` command line: parses arguments, calls the planner and validation, prints.
One module per command in :mod:`.commands`.

Exit status: 0 success, 1 a plan or a check failed, 2 bad input (a one-line message on
stderr naming what is wrong, never a traceback), 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from .commands import demo, model, plan, run, validate
from .common import UsageError

__all__ = ["main"]

#: The commands in the order ``--help`` lists them.
COMMANDS = {"plan": plan, "validate": validate, "run": run, "demo": demo, "model": model}


def _parser() -> argparse.ArgumentParser:
    from importlib.metadata import version

    p = argparse.ArgumentParser(
        prog="armplan",
        description=(
            "Plan power-optimal trajectories for planar redundant arms and check them in MuJoCo."
        ),
    )
    p.add_argument("--version", action="version", version=f"armplan {version('armplan')}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, module in COMMANDS.items():
        cmd = sub.add_parser(name, help=module.HELP)
        module.configure(cmd)
        cmd.set_defaults(execute=module.execute)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``armplan`` command; returns the exit status."""
    args = _parser().parse_args(argv)
    from planner import ArmplanError

    try:
        return int(args.execute(args))
    except (ArmplanError, UsageError) as exc:
        print(f"armplan {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        message = f"{exc.strerror or exc}: {exc.filename or ''}".rstrip(": ")
        print(f"armplan {args.command}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"armplan {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
