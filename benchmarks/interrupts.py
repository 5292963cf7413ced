"""Where an early Ctrl-C lands: SIGINT sent to ``armplan plan`` (the console script) at
delays from 0 to ``--until`` ms after spawning it, each delay ``--repeats`` times, every
outcome sorted into one of

* ``armplan``  exit 130 and the one line ``armplan plan: interrupted`` (or ``armplan:
  interrupted``): armplan's own handling;
* ``killed``   died of SIGINT with no output: before CPython installs its handler;
* ``python``   CPython's start-up reported it (a traceback or "Fatal Python error" with no
  frame in armplan's own files: ``site`` and the .pth files, the console script's imports);
* ``ignored``  the plan ran to the end (CPython's start-up swallowed the KeyboardInterrupt,
  e.g. "Exception ignored in ..." or a .pth line's "Remainder of file ignored");
* ``other``    anything else (a traceback through armplan's files): a fault of armplan's.

Prints per 2-ms bin the counts, the time from which every outcome was ``armplan``, and
``python -c pass``'s median wall time for scale.

    python benchmarks/interrupts.py [--until 40] [--repeats 5]
"""

from __future__ import annotations

import argparse
import collections
import shutil
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = tuple(str(ROOT / p) for p in ("cli", "planner", "validate", "sweep"))
KINDS = ("armplan", "killed", "python", "ignored", "other")


def outcome(rc: int, out: str, err: str) -> str:
    lines = err.strip().splitlines()
    if rc == 130 and len(lines) == 1 and lines[0].endswith(": interrupted"):
        return "armplan"
    if rc == -signal.SIGINT and not lines and not out:
        return "killed"
    if any(p in err for p in PACKAGES):
        return "other"
    if rc == 0 and "winning start" in out:
        return "ignored"
    return "python" if "KeyboardInterrupt" in err or "Fatal Python error" in err else "other"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--until", type=float, default=40.0, help="last delay [ms]")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    exe = shutil.which("armplan", path=str(Path(sys.executable).parent))
    if exe is None:
        sys.exit("benchmarks/interrupts.py: no armplan console script beside this Python")
    scenario = str(ROOT / "scenarios" / "paper_point_to_point.toml")
    cmd = [exe, "plan", scenario, "-q"]  # without -o nothing is written
    bins: dict[int, collections.Counter] = collections.defaultdict(collections.Counter)
    delays = [i * 0.5 for i in range(int(args.until / 0.5) + 1)]
    for _ in range(args.repeats):
        for d in delays:
            p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            time.sleep(d / 1e3)
            p.send_signal(signal.SIGINT)
            out, err = p.communicate(timeout=120)
            bins[int(d // 2) * 2][outcome(p.returncode, out, err)] += 1
    bare = statistics.median(_wall([sys.executable, "-c", "pass"]) for _ in range(9))
    print(f"{'delay [ms]':>10s} " + " ".join(f"{k:>8s}" for k in KINDS))
    for start in sorted(bins):
        row = bins[start]
        print(f"{start:4d}-{start + 2:<4d}  " + " ".join(f"{row[k]:8d}" for k in KINDS))
    clean = [s for s in sorted(bins) if all(bins[t]["armplan"] == sum(bins[t].values())
                                            for t in bins if t >= s)]  # fmt: skip
    total = collections.Counter()
    for row in bins.values():
        total.update(row)
    print("all:", ", ".join(f"{k} {total[k]}" for k in KINDS))
    print(f"every outcome armplan's own from {clean[0] if clean else 'never'} ms on;", end=" ")
    print(f"python -c pass takes {bare * 1e3:.0f} ms")


def _wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
