"""``armplan plan SCENARIO.toml [-o TRAJ.npz]``: plan and print a summary."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..common import add_common, load

#: The modules the command needs, imported before it runs (with interrupts held).
MODULES = ("planner.spec.loader", "planner.solve.plan")
HELP = "plan a scenario and print a summary"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=Path, help="the scenario .toml file")
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        help="write the trajectory (.npz) here (missing folders are created)",
    )
    add_common(p)


def execute(args: argparse.Namespace) -> int:
    from planner import plan

    from ..common import print_rows
    from ..outputs import Output, check_outputs
    from ..present import heading, plan_rows
    from ..progress import Progress

    if args.output is not None:
        check_outputs([Output(args.output, "trajectory")], [args.scenario], args.force)
    scenario = load(args.scenario)
    progress = Progress(quiet=args.quiet)
    result = plan(scenario, progress=progress)
    progress.done()
    print(heading(scenario))
    print_rows(plan_rows(result))
    if args.output is not None:
        result.trajectory.save(args.output)
        state = "" if result.success else " (marked failed)"
        print(f"  wrote {args.output}{state}")
    return 0 if result.success else 1
