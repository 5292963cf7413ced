"""One module per ``armplan`` command, each with ``HELP`` (its one-line help), ``MODULES``
(what it imports before it runs), ``configure(parser)`` (its arguments) and
``execute(args) -> int`` (its exit status)."""

from __future__ import annotations

from . import demo, model, plan, run, sweep, validate

__all__ = ["COMMANDS"]

#: The commands in the order ``--help`` lists them.
COMMANDS = {
    "plan": plan,
    "validate": validate,
    "run": run,
    "demo": demo,
    "model": model,
    "sweep": sweep,
}
