"""``armplan demo``: run every ``paper_*.toml`` scenario and print one table."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..common import UsageError

HELP = "run every scenarios/paper_*.toml and tabulate them"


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
        default=Path("recordings"),
        help="where to write their files (default: recordings)",
    )


def execute(args: argparse.Namespace) -> int:
    from planner import load_scenario
    from validate import run_scenario

    from ..progress import clear_line, progress_printer

    files = sorted(Path(args.scenarios).glob("paper_*.toml"))
    if not files:
        raise UsageError(f"demo: no paper_*.toml scenarios in {args.scenarios}")
    show = progress_printer()
    rows = []
    ok = True
    for i, f in enumerate(files):
        scenario = load_scenario(f)
        step = (lambda m, i=i: show(f"[{i + 1}/{len(files)}] {m}")) if show else None
        run = run_scenario(scenario, args.out, progress=step)
        rep = run.report
        torque = max(rep.check("torque.samples").measured, rep.check("torque.dense").measured)  # type: ignore[union-attr]
        contacts = rep.check("contacts")
        rows.append(
            (
                scenario.name,
                f"{run.plan.objective:.4g} {run.plan.unit}",
                f"{run.plan.wall_time * 1e3:.0f} ms",
                f"{torque:.1e}",
                "-" if contacts is None else f"{int(contacts.measured)}",
                f"{rep.check('forward.tracking').measured:.1e} rad",  # type: ignore[union-attr]
                run.verdict,
            )
        )
        ok &= run.ok
    clear_line()
    head = ("case", "objective", "solve", "torque vs MuJoCo", "contacts", "tracking", "verdict")
    widths = [max(len(str(r[k])) for r in [head, *rows]) for k in range(len(head))]
    for r in [head, *rows]:
        print("  ".join(str(x).ljust(w) for x, w in zip(r, widths, strict=True)).rstrip())
    print(f"recordings in {args.out}/ (open one with: rerun {args.out}/{rows[0][0]}.rrd)")
    return 0 if ok else 1
