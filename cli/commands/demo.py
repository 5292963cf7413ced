"""``armplan demo``: run every ``paper_*.toml`` scenario and print one table.

A scenario that cannot be read is a row of the table with its message; the others still
run. Exit status: 2 when some scenario was invalid (after the others have run), else 0 when
every case ends as its scenario asks, 1 when not.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..common import DEFAULT_OUT, UsageError, add_common, add_render, load

#: The modules the command needs, imported before it runs (with interrupts held).
MODULES = ("planner.spec.loader", "planner.solve.plan", "validate")
HELP = "run every scenarios/paper_*.toml and tabulate them"
HEAD = ("case", "objective", "solve", "torque vs MuJoCo", "contacts", "tracking", "verdict")


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scenarios",
        type=Path,
        default=Path("scenarios"),
        help="where the paper scenarios are (default: scenarios)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path(DEFAULT_OUT),
        help=f"where to write their files (default: {DEFAULT_OUT}; missing folders are created)",
    )
    add_render(p)
    add_common(p)


def execute(args: argparse.Namespace) -> int:
    from planner import ArmplanError
    from validate import run_scenario
    from validate.run import run_paths

    from ..outputs import Output, check_outputs
    from ..progress import Progress

    folder = Path(args.scenarios)
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        raise UsageError(f"--scenarios {folder}: {what}")
    files = sorted(folder.glob("paper_*.toml"))
    if not files:
        raise UsageError(f"--scenarios {folder}: no paper_*.toml scenarios there")
    cases = []
    for f in files:
        try:
            scenario = load(f)
        except ArmplanError as exc:
            cases.append((f, None, str(exc)))
            continue
        npz, js, rrd = run_paths(scenario, args.out)
        kinds = ((npz, "trajectory"), (js, "report"), (rrd, "recording"))
        check_outputs([Output(p, k) for p, k in kinds], [f], args.force)
        cases.append((f, scenario, ""))
    progress = Progress(quiet=args.quiet)
    rows, ok, invalid, skipped = [], True, False, set()
    for i, (f, scenario, error) in enumerate(cases):
        if scenario is None:
            rows.append((f.stem, *["-"] * 5, f"INVALID: {error}"))
            invalid = True
            continue
        step = lambda m, i=i: progress(f"[{i + 1}/{len(cases)}] {m}")  # noqa: E731
        run = run_scenario(scenario, args.out, progress=step, render=args.render)
        if run.rendering is not None and run.rendering.skipped:
            skipped.add(run.rendering.skipped)
        rows.append(_row(run))
        ok &= run.ok
    progress.done()
    _print_table(rows)
    first = next((r[0] for r in rows if not r[-1].startswith("INVALID")), None)
    if first is not None:
        print(f"recordings in {args.out}/ (open one with: rerun {args.out}/{first}.rrd)")
    for reason in sorted(skipped):
        print(f"MuJoCo's view not recorded: {reason}")
    return 2 if invalid else (0 if ok else 1)


def _row(run) -> tuple[str, ...]:
    rep = run.report
    torque = max(rep.check("torque.samples").measured, rep.check("torque.dense").measured)
    contacts = rep.check("contacts")
    return (
        run.scenario.file_stem,
        f"{run.plan.objective:.4g} {run.plan.unit}",
        f"{run.plan.wall_time * 1e3:.0f} ms",
        f"{torque:.1e}",
        "-" if contacts is None else f"{int(contacts.measured)}",
        f"{rep.check('forward.tracking').measured:.1e} rad",
        run.verdict,
    )


def _print_table(rows: list[tuple[str, ...]]) -> None:
    widths = [max(len(str(r[k])) for r in [HEAD, *rows]) for k in range(len(HEAD))]
    for r in [HEAD, *rows]:
        print("  ".join(str(x).ljust(w) for x, w in zip(r, widths, strict=True)).rstrip())
