"""The ``armplan`` command line: parses arguments, calls the planner and validation, prints.
One module per command in :mod:`.commands`.

Exit status, one rule for every command: 0 when the outcome is what the scenario asks, 1 when
it is not, 2 for bad input (a one-line message on stderr naming what is wrong, never a
traceback), 130 when interrupted (one line).

Run as the command (the ``armplan`` console script or ``python -m cli``), importing this
package holds SIGINT from its first line until :func:`main` starts, so that a Ctrl-C at any
moment once armplan's own code runs ends as exit 130 with one line; imported by another
program, it only sets Python's usual interrupt handler. :func:`main` holds interrupts off while
it imports (a C extension interrupted halfway through its start-up fails in odd ways) and turns
one during the work into exit 130. An interrupt before this package's first line, inside
Python's own start-up, ends as Python ends it.
"""

# signal's C module loads in microseconds (signal.py itself builds enums first), so that the
# hold below starts at once.
import _signal
import sys


def _run_as_the_command() -> bool:
    """Whether this process is ``armplan`` (the console script) or ``python -m cli``, from
    the interpreter's own command line (its options skipped, with their values)."""
    argv = sys.orig_argv
    i = 1
    while i < len(argv):
        arg = argv[i]
        if arg.startswith("-m"):
            return (arg[2:] or (argv[i + 1] if i + 1 < len(argv) else "")) == "cli"
        if arg.startswith("-c") or arg == "-":
            return False
        if not arg.startswith("-"):
            return arg.replace("\\", "/").rsplit("/", 1)[-1] == "armplan"
        i += 2 if arg in ("-X", "-W", "--check-hash-based-pycs") else 1
    return False


#: Whether this process is the command (then interrupts are held from here to :func:`main`,
#: and again once the command has finished, to the process's end).
_AS_COMMAND = _run_as_the_command()
#: The signal mask from before start-up held SIGINT; :func:`main` restores it. Held first,
#: released at once when this is not the command.
_startup_mask = (
    _signal.pthread_sigmask(_signal.SIG_BLOCK, {_signal.SIGINT})
    if hasattr(_signal, "pthread_sigmask")
    else None
)
if _startup_mask is not None and not _AS_COMMAND:
    _signal.pthread_sigmask(_signal.SIG_SETMASK, _startup_mask)
    _startup_mask = None

import signal  # noqa: E402

signal.signal(signal.SIGINT, signal.default_int_handler)

__all__ = ["main"]


def _parser():
    import argparse

    from .commands import COMMANDS

    class Version(argparse.Action):
        """``--version``."""

        def __call__(self, parser, namespace, values, option_string=None):
            from planner.version import __version__

            print(f"armplan {__version__}")
            parser.exit()

    class Parser(argparse.ArgumentParser):
        """Usage errors as one line (argparse's own print the usage first)."""

        def error(self, message: str):
            self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    p = Parser(
        prog="armplan",
        description=(
            "Plan power-optimal trajectories for planar redundant arms and check them in MuJoCo."
        ),
        epilog=(
            "Exit status: 0 when the outcome is what the scenario asks, 1 when not, 2 for bad "
            "input, 130 when interrupted."
        ),
    )
    p.add_argument("--version", action=Version, nargs=0, help="print armplan's version and exit")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, module in COMMANDS.items():
        cmd = sub.add_parser(name, help=module.HELP)
        module.configure(cmd)
        cmd.set_defaults(command_module=module)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the ``armplan`` command; returns the exit status.

    Run as the command, an interrupt after the command has finished (while Python unloads
    its libraries, a few tenths of a second) is held to the end: the work is done and
    reported, and the process ends with the command's own status."""
    try:
        return _main(argv)
    finally:
        if _AS_COMMAND:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})


def _main(argv: list[str] | None) -> int:
    global _startup_mask
    command = "armplan"
    try:
        if _startup_mask is not None:  # an interrupt held since start-up is raised here
            mask, _startup_mask = _startup_mask, None
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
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
