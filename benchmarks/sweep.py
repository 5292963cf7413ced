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
(threadpoolctl), summed; and the same points split between two processes planning at once
(what the machine allows two workers at that moment: 2x on two idle cores). Executor
time: ``sweep.run`` into a fresh folder with workers already started (a warm-up sweep
first; their start-up is reported on its own), so the figure is the steady state: points
generated, sent, loaded and planned in the workers, rows written to the journal and merged
into the table. Wall overhead per plan = wall time x workers / points - bare wall time
per plan; CPU overhead per plan = CPU time of this process and the executor's processes
(a pool's workers; a local Ray instance's servers and workers) / points - bare CPU time
per plan, which a loaded machine disturbs far less than wall time.
Each round runs the baselines and every executor once; figures are medians over
``--repeats`` rounds (ratios taken within a round).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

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


def cpu_of(executor: Any) -> float:
    """CPU time [s] used so far by this process and by ``executor``'s processes: a local
    pool's workers, or every other descendant for Ray (its servers and workers)."""
    import psutil

    me = psutil.Process()
    if isinstance(executor, LocalPool):
        procs = [me, *(psutil.Process(pid) for pid in executor.pids)]
    else:
        pools = {pid for ex in ALL if isinstance(ex, LocalPool) for pid in ex.pids}
        procs = [me, *(p for p in me.children(recursive=True) if p.pid not in pools)]
    total = 0.0
    for p in procs:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.Error:
            pass  # ended meanwhile
    return total


#: Every executor of the benchmark (for cpu_of).
ALL: list[Any] = []


def bare_time(path: Path) -> tuple[float, float, float]:
    """(sum of plan() wall times, sum of their CPU times, median parse time) [s]."""
    spec = sweep.load_sweep(path)
    walls, cpus, parses = [], [], []
    with threadpool_limits(1):
        for p in sweep.generate_points(spec):
            t0 = time.perf_counter()
            scenario = planner.parse_scenario(p.text)
            t1, c1 = time.perf_counter(), time.process_time()
            planner.plan(scenario)
            walls.append(time.perf_counter() - t1)
            cpus.append(time.process_time() - c1)
            parses.append(t1 - t0)
    return sum(walls), sum(cpus), statistics.median(parses)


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


def timed_run(path: Path, executor, tmp: Path, tag: str) -> tuple[float, float]:
    """(wall time, CPU time of the whole process tree) [s] of one sweep."""
    out = Path(tempfile.mkdtemp(prefix=f"{tag}-", dir=tmp))
    c0, t0 = cpu_of(executor), time.perf_counter()
    outcome = sweep.run(path, out=out, executor=executor, plots=False)
    wall, cpu = time.perf_counter() - t0, cpu_of(executor) - c0
    bad = {k: v for k, v in outcome.counts().items() if k != "solved"}
    if bad:
        print(f"  warning: {tag}: {bad}", file=sys.stderr)
    return wall, cpu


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
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skip-ray", action="store_true")
    ap.add_argument("--skip-memory", action="store_true")
    ap.add_argument("--rss", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.rss:
        rss(args.rss)
        return
    load = os.getloadavg()
    print(
        f"sweep benchmark: {args.points} points, median of {args.repeats} rounds, "
        f"{os.cpu_count()} CPUs, load average {load[0]:.1f} at the start"
    )
    configs: list[tuple[str, Any]] = [
        ("local, 1 worker", LocalPool(1)),
        ("local, 2 workers", LocalPool(2)),
    ]
    ray_mod = None
    if not args.skip_ray:
        from sweep.executors.ray_cluster import RayCluster, start_local_ray

        t0 = time.perf_counter()
        ray_mod = start_local_ray(2)
        took = time.perf_counter() - t0
        print(f"local Ray instance (2 CPUs, 127.0.0.1) started in {took:.1f} s")
        configs += [
            ("Ray, 1 point per task", RayCluster()),
            ("Ray, 4 points per task", RayCluster(batch=4)),
        ]
    ALL.extend(ex for _, ex in configs)
    table = []
    with tempfile.TemporaryDirectory() as tmpdir, contextlib.ExitStack() as stack:
        tmp = Path(tmpdir)
        warm = sweep_file(tmp, "warm", 8, 101, seed=99)
        startup = {}
        for label, ex in configs:
            t0 = time.perf_counter()
            stack.enter_context(ex)
            timed_run(warm, ex, tmp, "warm")
            startup[label] = time.perf_counter() - t0
        for name, samples in (("short", 101), ("long", 401)):
            path = sweep_file(tmp, name, args.points, samples)
            rounds: dict[str, list[tuple[float, float]]] = {label: [] for label, _ in configs}
            bare1, bare_cpu, bare2, parse = [], [], [], []
            # Rounds: the bare baselines and every executor once each, so that a change of
            # the machine's load touches all of them alike.
            for _ in range(args.repeats):
                total, cpu, p = bare_time(path)
                bare1.append(total)
                bare_cpu.append(cpu)
                parse.append(p)
                bare2.append(bare_parallel(path, 2))
                for label, ex in configs:
                    rounds[label].append(timed_run(path, ex, tmp, name))
            n = args.points
            bare = statistics.median(bare1) / n
            cap = statistics.median(b1 / b2 for b1, b2 in zip(bare1, bare2, strict=True))
            print(
                f"{name}: bare plan() {bare * 1e3:.1f} ms per plan, parse_scenario "
                f"{statistics.median(parse) * 1e3:.2f} ms; bare plan() in 2 processes at once "
                f"{cap:.2f}x one"
            )
            for label, ex in configs:
                walls = [w for w, _ in rounds[label]]
                rate = n / statistics.median(walls)
                over = statistics.median(
                    w * ex.workers / n - b / n for w, b in zip(walls, bare1, strict=True)
                )
                cpu_over = statistics.median(
                    c / n - b / n for (_, c), b in zip(rounds[label], bare_cpu, strict=True)
                )
                bare_c = statistics.median(bare_cpu) / n
                table.append((name, bare, label, rate, over, cpu_over, bare_c, startup[label]))
            one = [w for w, _ in rounds["local, 1 worker"]]
            two = [w for w, _ in rounds["local, 2 workers"]]
            speed = statistics.median(a / b for a, b in zip(one, two, strict=True))
            print(f"{name}: 2 local workers over 1: {speed:.2f}x (machine allows {cap:.2f}x)")
    if ray_mod is not None:
        ray_mod.shutdown()
    print()
    print(
        "| plans | executor | plans/s | wall overhead per plan | of plan() | CPU overhead "
        "per plan | of plan() CPU | start-up |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, bare, label, rate, over, cpu_over, bare_c, start in table:
        print(
            f"| {name} ({bare * 1e3:.0f} ms) | {label} | {rate:.1f} | {over * 1e3:+.1f} ms | "
            f"{over / bare:+.0%} | {cpu_over * 1e3:+.1f} ms | {cpu_over / bare_c:+.0%} | "
            f"{start:.1f} s |"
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
