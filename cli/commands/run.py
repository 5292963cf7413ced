"""``armplan run SCENARIO.toml``: plan, validate and record one scenario."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = "plan, validate and record a scenario"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=Path, help="the scenario .toml file")
    p.add_argument(
        "--out",
        type=Path,
        default=Path("recordings"),
        help="folder for NAME.npz, NAME.json and NAME.rrd (default: recordings)",
    )
    p.add_argument("--rrd", type=Path, help="write the recording here instead")


def execute(args: argparse.Namespace) -> int:
    from planner import load_scenario
    from validate import run_scenario

    from ..common import print_rows
    from ..present import heading, run_rows
    from ..progress import clear_line, progress_printer

    scenario = load_scenario(args.scenario)
    run = run_scenario(scenario, args.out, progress=progress_printer(), recording_path=args.rrd)
    clear_line()
    print(heading(scenario))
    print_rows(run_rows(run))
    return 0 if run.ok else 1
