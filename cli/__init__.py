"""The ``armplan`` command line: parses arguments, calls the planner and validation, prints.
One module per command in :mod:`.commands`.

Exit status, one rule for every command: 0 when the outcome is what the scenario asks, 1 when
it is not, 2 for bad input (a one-line message on stderr naming what is wrong, never a
traceback), 130 when interrupted (one line).

Importing this package does nothing but set the interrupt handler, so that a Ctrl-C at any
moment after it reaches :func:`main`, which holds interrupts off while it imports (a C
extension interrupted halfway through its start-up fails in odd ways) and turns one during
the work into exit 130.
"""

from __future__ import annotations

import signal
import sys

signal.signal(signal.SIGINT, signal.default_int_handler)

__all__ = ["main"]


def _parser():
    import argparse
    from importlib.metadata import version

    from .commands import COMMANDS

    p = argparse.ArgumentParser(
        prog="armplan",
        description=(
            "Plan power-optimal trajectories for planar redundant arms and check them in MuJoCo."
        ),
        epilog=(
            "Exit status: 0 when the outcome is what the scenario asks, 1 when not, 2 for bad "
            "input, 130 when interrupted."
        ),
    )
    p.add_argument("--version", action="version", version=f"armplan {version('armplan')}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, module in COMMANDS.items():
        cmd = sub.add_parser(name, help=module.HELP)
        module.configure(cmd)
        cmd.set_defaults(command_module=module)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the ``armplan`` command; returns the exit status."""
    command = "armplan"
    try:
        from planner.fileio import interrupts_held

        with interrupts_held():
            parser = _parser()
        args = parser.parse_args(argv)
        command = f"armplan {args.command}"
        with interrupts_held():
            from importlib import import_module

            for name in args.command_module.MODULES:
                import_module(name)
        return _execute(command, args)
    except KeyboardInterrupt:
        print(f"{command}: interrupted", file=sys.stderr)
        return 130


def _execute(command: str, args) -> int:
    """The command's exit status; errors of input as one line and exit 2."""
    from planner import ArmplanError

    from .common import UsageError

    try:
        return int(args.command_module.execute(args))
    except (ArmplanError, UsageError) as exc:
        print(f"{command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        where = f": {exc.filename}" if exc.filename else ""
        print(f"{command}: error: {exc.strerror or exc}{where}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
