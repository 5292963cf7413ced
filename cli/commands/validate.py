"""``armplan validate SCENARIO.toml TRAJ.npz``: replay a trajectory in MuJoCo, run every
check, optionally write the report and a recording."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from ..common import UsageError, add_common, add_render, load

#: The modules the command needs, imported before it runs (with interrupts held).
MODULES = ("planner.spec.loader", "planner.motion.trajectory_file", "validate")
HELP = "replay a trajectory in MuJoCo and check it"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", type=Path, help="the scenario .toml file")
    p.add_argument("trajectory", type=Path, help="the trajectory .npz file")
    p.add_argument(
        "--report", type=Path, help="write the report (.json) here (missing folders are created)"
    )
    p.add_argument(
        "--rrd", type=Path, help="write a Rerun recording (.rrd) here (missing folders are created)"
    )
    p.add_argument(
        "--tolerance",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a check's tolerance (repeatable), e.g. torque.dense=1e-8",
    )
    add_render(p)
    add_common(p)


def tolerances(items: Sequence[str]) -> dict[str, float]:
    """``NAME=VALUE`` items as a tolerance table, each name a check's, each value >= 0."""
    from validate import DEFAULT_TOLERANCES

    out = {}
    for item in items:
        name, eq, value = item.partition("=")
        if not eq or name not in DEFAULT_TOLERANCES:
            raise UsageError(
                f"--tolerance {item!r}: expected NAME=VALUE with NAME one of "
                f"{', '.join(DEFAULT_TOLERANCES)}"
            )
        try:
            x = float(value)
        except ValueError:
            raise UsageError(f"--tolerance {item!r}: {value!r} is not a number") from None
        if not x >= 0 or x == float("inf"):
            raise UsageError(f"--tolerance {item!r}: must be a finite number >= 0")
        out[name] = x
    return out


def execute(args: argparse.Namespace) -> int:
    import mujoco

    from planner import load_trajectory
    from validate import Rendering, record, render_replay, validate, write_report

    from ..common import print_rows
    from ..outputs import Output, check_outputs
    from ..present import validation_rows
    from ..progress import Progress

    limits = tolerances(args.tolerance)
    outputs = [Output(args.report, "report")] if args.report is not None else []
    outputs += [Output(args.rrd, "recording")] if args.rrd is not None else []
    check_outputs(outputs, [args.scenario, args.trajectory], args.force)
    scenario = load(args.scenario)
    trajectory = load_trajectory(args.trajectory)
    progress = Progress(quiet=args.quiet)
    report = validate(scenario, trajectory, limits, progress=progress)
    progress.done()
    print(f"{scenario.name}: {args.trajectory} checked in MuJoCo {mujoco.__version__}")
    rows = validation_rows(report)
    rendering = None
    if args.rrd is not None:
        skip = Rendering.skip("rendering turned off")
        rendering = render_replay(report) if args.render else skip
        rows.append(("MuJoCo's view", rendering.describe()))
    print_rows(rows)
    if args.report is not None:
        write_report(report, args.report, rendering=rendering)
        print(f"  wrote {args.report}")
    if args.rrd is not None:
        record(report, args.rrd, rendering=rendering)
        print(f"  wrote {args.rrd}")
    return 0 if report.outcome().ok else 1
