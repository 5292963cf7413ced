"""Process start-up: how long ``armplan --help`` takes, and ``armplan plan``'s overhead (the
whole command's wall time less the solve time it reports), medians of repeated runs, against
a bare ``python -c pass`` in the same run.

    python benchmarks/startup.py [--repeats 9]
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENARIO = ROOT / "scenarios" / "paper_point_to_point.toml"


def wall(cmd: list[str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=True)
    return time.perf_counter() - t0, r.stdout


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=9)
    args = ap.parse_args()
    py = sys.executable
    armplan = [py, "-m", "cli"]
    rows = {"python -c pass": [], "armplan --help": [], "import planner (all of it)": []}
    overhead = []
    for _ in range(args.repeats):
        rows["python -c pass"].append(wall([py, "-c", "pass"])[0])
        rows["armplan --help"].append(wall([*armplan, "--help"])[0])
        code = "import planner.solve.plan, planner.spec.loader"
        rows["import planner (all of it)"].append(wall([py, "-c", code])[0])
        t, out = wall([*armplan, "plan", str(SCENARIO), "-q"])
        solve = float(re.search(r"solve time\s+([\d.]+) ms", out).group(1)) / 1e3
        overhead.append(t - solve)
    rows["armplan plan: wall time less solve time"] = overhead
    base = statistics.median(rows["python -c pass"])
    print(f"{'what':42s} {'median':>9s} {'over python -c pass':>20s}")
    for name, ts in rows.items():
        m = statistics.median(ts)
        print(f"{name:42s} {m * 1e3:7.0f} ms {(m - base) * 1e3:17.0f} ms")


if __name__ == "__main__":
    main()
