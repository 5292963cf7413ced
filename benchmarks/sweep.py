"""Sweep throughput: plans per second for a 200-point sweep of short plans on 1 and 2
local workers and on a local Ray instance, and each executor's overhead per plan against
the bare ``planner.plan()`` time measured in the same run; then the parent's memory for 200
against 2000 points.

    python benchmarks/sweep.py [--points 200] [--repeats 3] [--skip-ray] [--skip-memory]

Workloads (random sweeps of the paper's 3R arm, ``scenarios/paper_point_to_point.toml``,
its duration drawn on [5, 15] s and its middle mass on [1, 3] kg):

* short: the scenario's 101 samples (about 20 ms a plan on a quiet core);
* long: 401 samples (about 50 ms or more a plan), for the overhead goal of Ray.

Bare time: every point's scenario loaded and planned in this process, BLAS on one thread
(threadpoolctl), summed. Executor time: ``sweep.run`` into a fresh folder with workers that
are already started (a warm-up sweep first; their start-up is reported on its own), so the
figure is the steady state: points generated, sent, loaded and planned in the workers, rows
written to the journal and merged into the table. Overhead per plan = wall time x workers /
points - bare time per plan. Each figure is the median of ``--repeats`` runs.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from threadpoolctl import threadpool_limits

# This file is named sweep.py: keep its folder off the path so ``import sweep`` finds the
# package.
HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != HERE]

import planner  # noqa: E402
import sweep  # noqa: E402
from sweep.executors.local import LocalPool  # noqa: E402

ROOT = HERE.parent
BASE = ROOT / "scenarios" / "paper_point_to_point.toml"


def sweep_file(folder: Path, name: str, points: int, samples: int, seed: int = 1) -> Path:
    path = folder / f"{name}.toml"
    path.write_text(
        f'base = "{BASE}"\nname = "{name}"\nmode = "random"\nsamples = {points}\nseed = {seed}\n'
        "[axes]\nduration = { low = 5.0, high = 15.0 }\n"
        '"arm.masses[1]" = { low = 1.0, high = 3.0 }\n'
        f'"planner.samples" = [{samples}]\n'
    )
    return path


def bare_time(path: Path) -> tuple[float, float, float]:
    """(sum of plan() times, median plan() time, median parse time) [s] over the points."""
    spec = sweep.load_sweep(path)
    plans, parses = [], []
    with threadpool_limits(1):
        for p in sweep.generate_points(spec):
            t0 = time.perf_counter()
            scenario = planner.parse_scenario(p.text)
            t1 = time.perf_counter()
            planner.plan(scenario)
            plans.append(time.perf_counter() - t1)
            parses.append(t1 - t0)
    return sum(plans), statistics.median(plans), statistics.median(parses)


def _bare_share(texts: list[str], start, done) -> None:
    with threadpool_limits(1):
        scenarios = [planner.parse_scenario(t) for t in texts]
        start.wait()
        for s in scenarios:
            planner.plan(s)
    done.put(time.perf_counter())


def bare_parallel(path: Path, procs: int) -> float:
    """Wall time [s] of planning every point bare in ``procs`` processes at once (each an
    equal share, started together): what the machine allows ``procs`` workers right now."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    texts = [p.text for p in sweep.generate_points(sweep.load_sweep(path))]
    start, done = ctx.Barrier(procs + 1), ctx.Queue()
    workers = [
        ctx.Process(target=_bare_share, args=(texts[k::procs], start, done)) for k in range(procs)
    ]
    for w in workers:
        w.start()
    start.wait()
    t0 = time.perf_counter()
    ends = [done.get() for _ in workers]
    for w in workers:
        w.join()
    return max(ends) - t0


def timed_run(path: Path, executor, tmp: Path, tag: str) -> float:
    out = Path(tempfile.mkdtemp(prefix=f"{tag}-", dir=tmp))
    t0 = time.perf_counter()
    outcome = sweep.run(path, out=out, executor=executor, plots=False)
    wall = time.perf_counter() - t0
    bad = {k: v for k, v in outcome.counts().items() if k != "solved"}
    if bad:
        print(f"  warning: {tag}: {bad}", file=sys.stderr)
    return wall


def measure(path: Path, warm: Path, make, repeats: int, tmp: Path, tag: str) -> tuple[float, float]:
    """(median wall time of the sweep [s], start-up of the executor [s])."""
    t0 = time.perf_counter()
    with make() as ex:
        timed_run(warm, ex, tmp, tag + "-warm")
        startup = time.perf_counter() - t0
        walls = [timed_run(path, ex, tmp, tag) for _ in range(repeats)]
        workers = ex.workers
    return statistics.median(walls), startup, workers


def rss(points: int) -> None:
    """Run a sweep of ``points`` short plans on 2 workers; print the parent's peak RSS."""
    import resource
    import tracemalloc

    with tempfile.TemporaryDirectory() as tmp:
        path = sweep_file(Path(tmp), f"rss{points}", points, 101, seed=5)
        tracemalloc.start()
        base = tracemalloc.get_traced_memory()[0]
        t0 = time.perf_counter()
        outcome = sweep.run(path, out=Path(tmp) / "out", workers=2, plots=False)
        wall = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1] - base
        tracemalloc.stop()
        maxrss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"{points} {outcome.table.num_rows} {maxrss:.1f} {peak / 2**20:.2f} {wall:.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-ray", action="store_true")
    ap.add_argument("--skip-memory", action="store_true")
    ap.add_argument("--rss", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.rss:
        rss(args.rss)
        return
    load = os.getloadavg()
    print(
        f"sweep benchmark: {args.points} points, median of {args.repeats} runs, "
        f"{os.cpu_count()} CPUs, load average {load[0]:.1f} at the start"
    )
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        warm = sweep_file(tmp, "warm", 8, 101, seed=99)
        rows = []
        capacity: dict[str, float] = {}
        ray_mod = None
        if not args.skip_ray:
            from sweep.executors.ray_cluster import RayCluster, start_local_ray

            t0 = time.perf_counter()
            ray_mod = start_local_ray(2)
            took = time.perf_counter() - t0
            print(f"local Ray instance (2 CPUs, 127.0.0.1) started in {took:.1f} s")
        for name, samples in (("short", 101), ("long", 401)):
            path = sweep_file(tmp, name, args.points, samples)
            total, med, parse = bare_time(path)
            bare = total / args.points
            par = statistics.median(bare_parallel(path, 2) for _ in range(args.repeats))
            capacity[name] = total / par
            print(
                f"{name}: bare plan() {bare * 1e3:.1f} ms per plan (median {med * 1e3:.1f} ms), "
                f"parse_scenario {parse * 1e3:.2f} ms; bare in 2 processes at once: "
                f"{total / par:.2f}x one process"
            )
            configs = [
                ("local, 1 worker", lambda: LocalPool(1)),
                ("local, 2 workers", lambda: LocalPool(2)),
            ]
            if ray_mod is not None:
                configs.append(("Ray, 2 CPUs, 1 point per task", lambda: RayCluster()))
                if name == "short":
                    configs.append(("Ray, 2 CPUs, 4 points per task", lambda: RayCluster(batch=4)))
            for label, make in configs:
                wall, startup, workers = measure(path, warm, make, args.repeats, tmp, name)
                per = wall * workers / args.points
                rows.append((name, label, args.points / wall, per, per - bare, bare, startup))
        if ray_mod is not None:
            ray_mod.shutdown()
    print()
    print(
        "| plans | executor | plans/s | wall x workers per plan | overhead per plan "
        "| overhead / plan() | start-up |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, label, rate, per, over, bare, startup in rows:
        print(
            f"| {name} ({bare * 1e3:.0f} ms) | {label} | {rate:.1f} | {per * 1e3:.1f} ms | "
            f"{over * 1e3:+.1f} ms | {over / bare:+.0%} | {startup:.1f} s |"
        )
    for name in ("short", "long"):
        r = {label: rate for n, label, rate, *_ in rows if n == name}
        speedup = r["local, 2 workers"] / r["local, 1 worker"]
        print(
            f"{name}: 2 workers over 1: {speedup:.2f}x (bare plan() in 2 processes over 1, "
            f"the same run: {capacity[name]:.2f}x)"
        )
    if not args.skip_memory:
        print()
        print("| points | rows | parent peak RSS | parent Python peak during the sweep | wall |")
        print("| --- | --- | --- | --- | --- |")
        for n in (200, 2000):
            out = subprocess.run(
                [sys.executable, __file__, "--rss", str(n)],
                capture_output=True,
                text=True,
                check=True,
            ).stdout.split()
            print(f"| {out[0]} | {out[1]} | {out[2]} MiB | {out[3]} MiB | {out[4]} s |")


if __name__ == "__main__":
    main()
