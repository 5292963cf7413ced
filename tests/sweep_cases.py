"""Small sweep files for the sweep tests, written into a test's folder."""

from __future__ import annotations

from pathlib import Path

from support import ROOT

PAPER = ROOT / "scenarios" / "paper_point_to_point.toml"
SHELF = ROOT / "scenarios" / "shelf_reach.toml"

#: Six short plans (about 20 ms each): the paper's arm, two masses by three durations.
FAST = """
[axes]
duration = [5.0, 10.0, 15.0]
"arm.masses[1]" = [1.0, 2.0]
"""

#: One point of each outcome with tests/sweep_hooks.plan_with_faults: 5 s solved, 6 s hangs
#: deaf to its timeout, 7 s its worker killed, 8 s hangs, 9 s raises, 10 s a derived key
#: divides by zero, 11 s a mass of zero (refused by the scenario loader).
FAULTS = """
[axes]
duration = [5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0]

[derived]
"arm.masses[0]" = "(11.0 - duration) * 0.5"
"arm.masses[2]" = "1.0 + 0.0 / (duration - 10.0)"
"""

#: The status and the start of the message each FAULTS point must give.
FAULT_ROWS = {
    5.0: ("solved", "all constraints hold"),
    6.0: ("timeout", "stopped after 2 s (the timeout); its worker did not respond and was killed"),
    7.0: ("error", "the worker process died while planning this point"),
    8.0: ("timeout", "stopped after 2 s (the timeout)"),
    9.0: ("error", "RuntimeError: boom in the planner"),
    10.0: ("invalid", 'derived."arm.masses[2]" = 1.0 + 0.0 / (duration - 10.0): float division'),
    11.0: ("invalid", "arm.masses[0] must be > 0, got 0.0"),
}


def write_sweep(
    folder: Path, body: str, base: Path = PAPER, name: str = "case", head: str = ""
) -> Path:
    """A sweep file ``folder/NAME.toml`` on ``base`` with ``body`` (axes and derived)."""
    path = folder / f"{name}.toml"
    path.write_text(f'base = "{base}"\nname = "{name}"\n{head}\n{body}')
    return path
