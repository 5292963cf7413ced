"""``armplan run SCENARIO.toml``: plan, validate and record one scenario."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..common import DEFAULT_OUT, add_common, add_render, load

#: The modules the command needs, imported before it runs (with interrupts held).
MODULES = ("planner.spec.loader", "planner.solve.plan", "validate")
HELP = "plan, validate and record a scenario"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=Path, help="the scenario .toml file")
    p.add_argument(
        "--out",
        type=Path,
        default=Path(DEFAULT_OUT),
        help=(
            f"folder for STEM.npz, STEM.json and STEM.rrd, STEM made from the scenario's name "
            f"(default: {DEFAULT_OUT}; missing folders are created)"
        ),
    )
    p.add_argument("--rrd", type=Path, help="write the recording here instead")
    add_render(p)
    add_common(p)


def execute(args: argparse.Namespace) -> int:
    from validate import run_scenario
    from validate.run import run_paths

    from ..common import print_rows
    from ..outputs import Output, check_outputs
    from ..present import heading, run_rows
    from ..progress import Progress

    scenario = load(args.scenario)
    npz, js, rrd = run_paths(scenario, args.out, args.rrd)
    outputs = [Output(npz, "trajectory"), Output(js, "report"), Output(rrd, "recording")]
    check_outputs(outputs, [args.scenario], args.force)
    progress = Progress(quiet=args.quiet)
    run = run_scenario(
        scenario, args.out, progress=progress, recording_path=args.rrd, render=args.render
    )
    progress.done()
    print(heading(scenario))
    print_rows(run_rows(run))
    return 0 if run.ok else 1
