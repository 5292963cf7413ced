"""Whole plans by each backend (``[planner] solver``) for SLSQP and IPOPT
(the adapter's default: the Lagrangian Hessian with the objective's Gauss-Newton model),
every start, refinement and dense re-check included, on B1 and the shipped scenarios.

    OPENBLAS_NUM_THREADS=1 python benchmarks/plan_backends.py [--repeats 3] [--json FILE]
        [case ...]

Cases: ``B1`` (:mod:`_b1`) and the names of ``scenarios/*.toml`` (read with
:func:`validate.load_scenario`, which also reads MJCF arms). The backends alternate within
each round (the order swapped every round), so a busy host slows both alike; a case whose
first round takes over 20 s for either backend runs once. Per case and backend: the median
wall time, J, ``success`` (feasible at the nodes and through the dense re-check between
samples), starts solved and refinements. Only ratios within one run mean much on a shared
host; the load average is printed at the start and end.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _b1 import b1_scenario

import planner
from validate import load_scenario

ROOT = Path(__file__).resolve().parent.parent
BACKENDS = ("slsqp", "ipopt")
LONG = 20.0  # [s] a case whose first round exceeds this runs once


def scenario_for(name: str) -> planner.Scenario:
    if name == "B1":
        return b1_scenario()
    return load_scenario(ROOT / "scenarios" / f"{name}.toml")


def one(scenario: planner.Scenario, solver: str) -> dict:
    t0 = time.perf_counter()
    opts = dataclasses.replace(scenario.options, solver=solver)
    r = planner.plan(dataclasses.replace(scenario, options=opts))
    wall = time.perf_counter() - t0
    solved = sum(1 for s in r.starts if not s.worst.startswith("skipped"))
    return {
        "wall": wall,
        "objective": float(r.objective),
        "success": bool(r.success),
        "iterations": int(r.iterations),
        "starts": solved,
        "refinements": int(r.refinements),
        "message": r.message,
    }


def run_case(name: str, repeats: int) -> dict:
    scenario = scenario_for(name)
    runs: dict[str, list[dict]] = {b: [] for b in BACKENDS}
    k = 0
    while k < repeats:
        order = BACKENDS if k % 2 == 0 else BACKENDS[::-1]
        for b in order:
            runs[b].append(one(scenario, b))
        k += 1
        if k == 1 and max(runs[b][0]["wall"] for b in BACKENDS) > LONG:
            break
    out = {"case": name, "runs": k}
    for b in BACKENDS:
        last = runs[b][-1]
        out[b] = {
            **{key: last[key] for key in last if key != "wall"},
            "wall": statistics.median(r["wall"] for r in runs[b]),
            "walls": [r["wall"] for r in runs[b]],
            "objectives": [r["objective"] for r in runs[b]],
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("cases", nargs="*")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", help="write the rows and the run's conditions to this file")
    args = ap.parse_args()
    cases = args.cases or ["B1", *sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))]
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT
    ).stdout.strip()
    load0 = os.getloadavg()[0]
    print(f"plan() per backend at {head}, load {load0:.1f}, BLAS on one thread in plan()")
    print(
        f"{'case':<24} {'runs':>4} | {'SLSQP s':>8} {'J':>13} {'ok':>3} | "
        f"{'IPOPT s':>8} {'J':>13} {'ok':>3} | {'ratio':>6}",
        flush=True,
    )
    rows = []
    for name in cases:
        row = run_case(name, args.repeats)
        rows.append(row)
        s, i = row["slsqp"], row["ipopt"]
        print(
            f"{name:<24} {row['runs']:>4} | {s['wall']:>8.3f} {s['objective']:>13.8g} "
            f"{'y' if s['success'] else 'N':>3} | {i['wall']:>8.3f} {i['objective']:>13.8g} "
            f"{'y' if i['success'] else 'N':>3} | {i['wall'] / s['wall']:>6.2f}",
            flush=True,
        )
    load1 = os.getloadavg()[0]
    print(f"load {load0:.1f} -> {load1:.1f}")
    if args.json:
        meta = {
            "git_head": head,
            "started_load": load0,
            "ended_load": load1,
            "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
            "repeats": args.repeats,
            "long": LONG,
        }
        Path(args.json).write_text(json.dumps({**meta, "cases": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
