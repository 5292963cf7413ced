"""One module per ``armplan`` command, each with ``configure(parser)`` (its arguments) and
``execute(args) -> int`` (its exit status); heavy imports happen inside ``execute``."""
