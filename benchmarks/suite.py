"""The benchmark suite: seeded scenarios over five task classes, each planned by armplan and
then judged by independent code, with solve times against a reference plan of the same run
and objectives beside a recorded baseline.

    python benchmarks/suite.py [--label NAME] [--classes p2p,obstacles,line,arc,polyline]
        [--cases-per-class 10] [--seed 0] [--repeats 1] [--quick] [--shipped]
        [--baseline benchmarks/results/baseline-28ccad1.json] [--out FILE.json]

The cases (``_suite_cases.py``) are feasible by construction and exactly reproducible from
the seed: each carries the SHA-256 of its scenario text, and objectives are compared with the
baseline's only where the texts match. ``--shipped`` also plans every ``scenarios/*.toml``.
A case is *solved* when ``planner.plan`` reports success and the judge (``_judge.py``:
scipy's B-spline or ``np.polyval`` re-evaluation, forward kinematics of its own, shapely
clearances and corridor distances, MuJoCo torques) passes every check on the grid the
scenario's contract names (``dense_factor``, 10 times the samples). The same judge on a grid
20 times denser is reported beside it ("clean 20x"): it finds the excesses between the
points of the contract's grid (joint limits and the corridor are held at the nodes and
re-checked on that grid only; clearance is certified continuously).

Timing: BLAS is held to one thread (threadpoolctl) for the whole run. Each case's wall time
is the median of ``--repeats`` plans. The host is shared, so the run also times a reference
plan (B1 with one start: the 3R arm, quintic, 101 samples; median of 9) before each class,
before the shipped scenarios and at the end, and reports every time also as a multiple of
the median of those; the ratios compare across runs better than the times.
p90 is numpy's linearly interpolated 90th percentile.

Writes ``benchmarks/results/suite-<label>.json`` (or ``--out``) atomically, and prints a
table per case and a summary per class.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _b1
import _judge
import _suite_cases

import planner
import validate

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
DEFAULT_BASELINE = RESULTS / "baseline-28ccad1.json"
#: An objective counts as worse than the baseline's beyond this relative excess.
WORSE = 1e-6


def reference_scenario() -> planner.Scenario:
    """B1 with one start: the reference plan every time is also given as a multiple of."""
    return _b1.b1_scenario(starts=1)


def reference_time(repeats: int = 9) -> float:
    """Median wall time [s] of the reference plan (after one warm-up)."""
    scenario = reference_scenario()
    planner.plan(scenario)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        planner.plan(scenario)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def judge_text(text: str, path: Path) -> str:
    """The scenario text the judge reads: as written, or, for an arm read from MJCF
    (``[arm] mjcf``), with its ``[arm]`` tables replaced by the keys ``validate.read_arm``
    reads from the file under the ones the scenario gives itself (the judge reads TOML only;
    its kinematics, dynamics and geometry stay its own)."""
    arm = tomllib.loads(text).get("arm", {})
    if "mjcf" not in arm:
        return text
    keys = validate.read_arm(path.parent / arm["mjcf"])
    limits = {**keys.pop("limits", {}), **arm.get("limits", {})}
    keys |= {k: v for k, v in arm.items() if k not in ("mjcf", "body", "limits")}
    table = ["[arm]", *(f"{k} = {json.dumps(v)}" for k, v in keys.items())]
    table += ["", "[arm.limits]", *(f"{k} = {json.dumps(v)}" for k, v in limits.items())]
    lines = text.splitlines()
    start = lines.index("[arm]")
    end = next(
        (
            i
            for i in range(start + 1, len(lines))
            if lines[i].startswith("[") and not lines[i].startswith("[arm")
        ),
        len(lines),
    )
    return "\n".join([*lines[:start], *table, "", *lines[end:]]) + "\n"


def run_one(name: str, text: str, repeats: int, path: Path | None = None) -> dict[str, object]:
    """Plan the scenario ``repeats`` times (median wall time), judge the plan, and return
    the record. A scenario file (``path``) is read as ``armplan`` reads it
    (``validate.load_scenario``: MJCF arms too); generated text by the planner's parser."""
    if path is None:
        scenario = planner.parse_scenario(text, name=name)
    else:
        scenario = validate.load_scenario(path)
        text = judge_text(text, path)
    times: list[float] = []
    objectives: list[float] = []
    result = None
    try:
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = planner.plan(scenario)
            times.append(time.perf_counter() - t0)
            objectives.append(result.objective)
    except planner.ArmplanError as exc:
        return {
            "name": name,
            "status": "error",
            "message": f"{type(exc).__name__}: {exc}",
            "success": False,
            "judge": None,
            "solved": False,
            "clean_20x": False,
            "objective": None,
            "times": times,
            "time": statistics.median(times) if times else None,
        }
    assert result is not None
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "plan.npz"
        result.trajectory.save(path)
        plan_file = _judge.TrajectoryFile.load(path)
        verdict = _judge.judge(text, plan_file)
        verdict20 = _judge.judge(text, plan_file, dense=_judge.DENSE)
    solved = bool(result.success and verdict.passed)
    if solved:
        status = "solved"
    elif not result.success:
        status = "planner failed"
    else:
        status = "judge failed"
    return {
        "name": name,
        "status": status,
        "solved": solved,
        "success": bool(result.success),
        "message": result.message,
        "objective": float(result.objective),
        "objectives_repeated": [float(x) for x in objectives],
        "deterministic": len(set(objectives)) == 1,
        "iterations": int(result.iterations),
        "starts": len(result.starts),
        "start": result.start,
        "refinements": int(result.refinements),
        "nodes": int(result.nodes),
        "times": times,
        "time": statistics.median(times),
        "judge": verdict.as_dict(),
        "judge_failures": [v.describe() for v in verdict.failures()],
        "clean_20x": bool(solved and verdict20.passed),
        "judge_20x": verdict20.as_dict(),
        "judge_20x_failures": [v.describe() for v in verdict20.failures()],
    }


def check_witnesses(cases: list[_suite_cases.Case]) -> int:
    """Judge every case's witness (the motion it was built around) on the contract's grid
    and on the 20x grid; the number that fail (0 when every case is feasible, as built)."""
    bad = 0
    for case in cases:
        basis, coef = _suite_cases.witness_coefficients(case)
        spec = _judge.read_spec(case.text)
        t = np.linspace(0.0, spec.duration, spec.samples)
        zero = np.zeros((len(t), case.n))
        quintic = basis == "quintic"
        f = _judge.TrajectoryFile(
            basis,
            spec.duration,
            np.zeros((6, case.n)) if quintic else coef,
            coef if quintic else None,
            t,
            zero,
            zero,
            zero,
            0.0,
        )
        q, qd, qdd = f.evaluate(t)
        f = dataclasses.replace(f, q=q, qd=qd, qdd=qdd)
        fails = []
        for dense in (None, _judge.DENSE):
            v = _judge.judge(case.text, f, dense=dense)
            fails += [x.describe() for x in v.failures() if x.name != "objective.recomputed"]
        bad += bool(fails)
        print(f"{case.name:<22} witness {'FAILS: ' + '; '.join(fails) if fails else 'feasible'}")
    return bad


def _git(*args: str) -> str:
    try:
        out = subprocess.run(
            ["git", *args], cwd=ROOT, capture_output=True, text=True, check=True, timeout=30
        )
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _atomic_write(path: Path, data: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _stats(times: list[float]) -> dict[str, float | None]:
    if not times:
        return {"median": None, "p90": None, "max": None}
    a = np.asarray(times)
    return {
        "median": float(np.median(a)),
        "p90": float(np.percentile(a, 90)),
        "max": float(a.max()),
    }


def summarise(records: list[dict[str, object]], key: str) -> dict[str, dict[str, object]]:
    """Per group (``key`` of each record) and overall: cases, solved, solve-time stats."""
    groups: dict[str, list[dict[str, object]]] = {}
    for r in records:
        groups.setdefault(str(r[key]), []).append(r)
    groups["all"] = list(records)
    out = {}
    for g, rs in groups.items():
        times = [float(r["time"]) for r in rs if r["time"] is not None]  # type: ignore[arg-type]
        out[g] = {
            "cases": len(rs),
            "solved": sum(bool(r["solved"]) for r in rs),
            "solved_fraction": sum(bool(r["solved"]) for r in rs) / len(rs) if rs else 0.0,
            "clean_20x": sum(bool(r.get("clean_20x")) for r in rs),
            **_stats(times),
        }
    return out


def _baseline(path: Path | None) -> dict[str, dict[str, object]]:
    """Baseline records by name, from a suite JSON file (empty when absent)."""
    if path is None or not path.exists():
        return {}
    data = json.loads(path.read_text(encoding="utf-8"))
    return {r["name"]: r for r in [*data.get("cases", []), *data.get("shipped", [])]}


def compare(record: dict[str, object], base: dict[str, dict[str, object]]) -> dict[str, object]:
    """The baseline's objective and status beside this record's, when the scenario texts
    match (by SHA-256)."""
    b = base.get(str(record["name"]))
    if b is None or b.get("sha256") != record.get("sha256"):
        return {"baseline": None}
    J, Jb = record.get("objective"), b.get("objective")
    ratio = J / Jb if isinstance(J, float) and isinstance(Jb, float) and Jb > 0 else None
    worse = None
    if ratio is not None:
        worse = bool(record["solved"]) and bool(b.get("solved")) and ratio > 1 + WORSE
    return {
        "baseline": {
            "objective": Jb,
            "status": b.get("status"),
            "time": b.get("time"),
            "time_ratio": b.get("time_ratio"),
        },
        "objective_ratio": ratio,
        "worse_than_baseline": worse,
    }


def _fmt_t(x: float | None) -> str:
    if x is None:
        return "-"
    return f"{x * 1e3:.0f} ms" if x < 1 else f"{x:.2f} s"


def _fmt_j(x: object) -> str:
    return f"{x:.6g}" if isinstance(x, float) else "-"


def _short(failure: str) -> str:
    """'limits.qdd: 6.48e-06 relative (tolerance ...) at ... FAILED' -> 'limits.qdd 6.48e-06'."""
    name, _, rest = failure.partition(": ")
    return f"{name} {rest.split(' ')[0]}"


def print_table(records: list[dict[str, object]], title: str) -> None:
    print(title)
    print(
        f"{'case':<22} {'status':<15} {'J':>11} {'J baseline':>11} {'J/J_b':>8} "
        f"{'time':>9} {'x ref':>7} {'t_b x ref':>9}  note"
    )
    for r in records:
        cmp = r.get("compare", {}) or {}
        b = cmp.get("baseline") or {}
        ratio = cmp.get("objective_ratio")
        tr = r.get("time_ratio")
        tbr = b.get("time_ratio")
        note = ""
        if r["status"] != "solved":
            fails = r.get("judge_failures") or []
            note = (
                (r.get("message") or "")[:70]
                if r["status"] != "judge failed"
                else "; ".join(fails)[:90]
            )
        else:
            if cmp.get("worse_than_baseline"):
                note = "WORSE than baseline; "
            if not r.get("clean_20x"):
                note += "20x: " + "; ".join(_short(f) for f in r.get("judge_20x_failures") or [])
        print(
            f"{r['name']:<22} {r['status']:<15} {_fmt_j(r.get('objective')):>11} "
            f"{_fmt_j(b.get('objective')):>11} "
            f"{(f'{ratio:.4f}' if ratio is not None else '-'):>8} {_fmt_t(r.get('time')):>9} "
            f"{(f'{tr:.1f}' if tr is not None else '-'):>7} "
            f"{(f'{tbr:.1f}' if tbr is not None else '-'):>9}  {note}"
        )


def print_summary(summary: dict[str, dict[str, object]], title: str) -> None:
    print(title)
    print(f"{'class':<12} {'solved':>9} {'clean 20x':>10} {'median':>9} {'p90':>9} {'max':>9}")
    for g, s in summary.items():
        print(
            f"{g:<12} {s['solved']:>4}/{s['cases']:<4} {s['clean_20x']:>10} "
            f"{_fmt_t(s['median']):>9} {_fmt_t(s['p90']):>9} {_fmt_t(s['max']):>9}"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--label", default="latest", help="names the results file")
    ap.add_argument(
        "--classes",
        default=",".join(_suite_cases.CLASSES),
        help=f"comma-separated, of {', '.join(_suite_cases.CLASSES)}",
    )
    ap.add_argument("--cases-per-class", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=1, help="plans per case (median time)")
    ap.add_argument("--quick", action="store_true", help="2 cases per class, fewer repeats")
    ap.add_argument("--shipped", action="store_true", help="also plan scenarios/*.toml")
    ap.add_argument("--baseline", type=Path, default=DEFAULT_BASELINE)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument(
        "--witnesses", action="store_true", help="only judge each case's witness, no plans"
    )
    args = ap.parse_args(argv)
    classes = [c.strip() for c in args.classes.split(",") if c.strip()]
    unknown = [c for c in classes if c not in _suite_cases.CLASSES]
    if unknown:
        print(
            f"suite.py: error: --classes: unknown class {unknown[0]!r}; known: "
            f"{', '.join(_suite_cases.CLASSES)}",
            file=sys.stderr,
        )
        return 2
    per_class = 2 if args.quick else args.cases_per_class
    if per_class < 1 or args.repeats < 1:
        print("suite.py: error: --cases-per-class and --repeats must be >= 1", file=sys.stderr)
        return 2
    if args.witnesses:
        bad = check_witnesses(_suite_cases.make_cases(args.seed, classes, per_class))
        return 1 if bad else 0
    out_path = args.out or RESULTS / f"suite-{args.label}.json"
    base = _baseline(args.baseline)
    started = time.time()
    load_start = os.getloadavg()
    head, planner_commit = (
        _git("rev-parse", "--short", "HEAD"),
        _git("log", "-1", "--format=%h", "--", "planner"),
    )
    with threadpool_limits(limits=1):
        t_gen = time.perf_counter()
        cases = _suite_cases.make_cases(args.seed, classes, per_class)
        t_gen = time.perf_counter() - t_gen
        ref_runs = 3 if args.quick else 9
        refs = [reference_time(ref_runs)]  # before each class, before shipped, at the end
        ref_before = refs[0]
        records = []
        for k, case in enumerate(cases):
            if k and case.cls != cases[k - 1].cls:
                refs.append(reference_time(ref_runs))
            rec = run_one(case.name, case.text, args.repeats)
            rec |= {"class": case.cls, "n": case.n, "index": case.index, "sha256": case.sha256}
            rec["time_ratio"] = rec["time"] / ref_before if rec["time"] is not None else None
            records.append(rec)
            print(
                f"[{k + 1}/{len(cases)}] {case.name}: {rec['status']}, "
                f"J = {_fmt_j(rec.get('objective'))}, {_fmt_t(rec.get('time'))}",
                file=sys.stderr,
                flush=True,
            )
        shipped = []
        if args.shipped:
            refs.append(reference_time(ref_runs))
            for path in sorted((ROOT / "scenarios").glob("*.toml")):
                text = path.read_text(encoding="utf-8")
                rec = run_one(path.stem, text, args.repeats, path)
                rec |= {"class": "shipped", "sha256": hashlib.sha256(text.encode()).hexdigest()}
                rec["time_ratio"] = rec["time"] / ref_before if rec["time"] is not None else None
                shipped.append(rec)
                print(
                    f"[shipped] {path.stem}: {rec['status']}, "
                    f"J = {_fmt_j(rec.get('objective'))}, {_fmt_t(rec.get('time'))}",
                    file=sys.stderr,
                    flush=True,
                )
        refs.append(reference_time(ref_runs))
    ref_after = refs[-1]
    ref = statistics.median(refs)
    for rec in [*records, *shipped]:
        rec["time_ratio"] = rec["time"] / ref if rec["time"] is not None else None
        rec["compare"] = compare(rec, base)
    summary = summarise(records, "class")
    result = {
        "label": args.label,
        "seed": args.seed,
        "classes": classes,
        "cases_per_class": per_class,
        "repeats": args.repeats,
        "git_head": head,
        "planner_commit": planner_commit,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)),
        "host": {
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "load_average_start": load_start,
            "load_average_end": os.getloadavg(),
        },
        "blas_threads": 1,
        "generation_time": t_gen,
        "reference": {
            "what": "B1, one start (3R, quintic, 101 samples)",
            "before": ref_before,
            "after": ref_after,
            "all": refs,
            "time": ref,
        },
        "baseline_file": str(args.baseline) if base else None,
        "summary": summary,
        "cases": records,
        "shipped": shipped,
    }
    _atomic_write(out_path, json.dumps(result, indent=1, sort_keys=False) + "\n")
    print(
        f"suite {args.label}: seed {args.seed}, {len(records)} cases, planner "
        f"{result['planner_commit']}, BLAS 1 thread, reference plan {ref * 1e3:.1f} ms "
        f"(median of {len(refs)}: {', '.join(f'{x * 1e3:.1f}' for x in refs)}), load "
        f"{load_start[0]:.1f} -> {os.getloadavg()[0]:.1f}"
    )
    print_table(records, "")
    if shipped:
        print_table(shipped, "\nshipped scenarios")
    print()
    print_summary(summary, "solved (planner success and judge pass) and solve time")
    worse = [r["name"] for r in [*records, *shipped] if r["compare"].get("worse_than_baseline")]
    if base:
        print(f"worse than the baseline ({args.baseline.name}): {', '.join(worse) or 'none'}")
    print(f"wrote {out_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
