"""Solver backends start by start: SLSQP against IPOPT with limited-memory BFGS, with the
Gauss-Newton Lagrangian Hessian (the objective's Gauss-Newton model plus the constraints'
exact curvature) and with the exact one (the objective's exact Hessian too), each on the
same problem from the same guess and the same preconditioned variables, BLAS at one thread.

    python benchmarks/backends.py [--quick] [--repeats R] [--configs LIST] [case ...]

Cases: ``B1`` and ``6R16`` (:mod:`plan`'s benchmark B1 and its 6R arm among 16 obstacles),
the shipped scenarios by name (``polyline_5r``: a 5R arm on a three-point polyline, 0.5 mm
corridor, torque limits, free start), or a scenario file. Per start and backend: the
iterations, the median wall and CPU time of R runs (the CPU time is the process's: with one
BLAS thread it is the solve's own, and it is what a busy, shared machine distorts least), J,
the worst scaled violation, whether the plan is feasible at the nodes (1e-8 scaled) and
whether the dense re-check between samples passes (:func:`planner.solve.recheck.plan_checks`,
the test refinement acts on), and how the backend ended. IPOPT's options are its adapter's
defaults.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))

from planner import Scenario
from planner.nlp.curvature import lagrangian_hessian
from planner.nlp.problem import TrajectoryProblem
from planner.solve.backends import Backend, NlpFunctions, SolverSettings, get_backend
from planner.solve.backends.ipopt import IpoptBackend
from planner.solve.guesses import initial_guesses, scenario_problem
from planner.solve.precondition import preconditioner
from planner.solve.recheck import plan_checks
from validate import load_scenario

ROOT = Path(__file__).resolve().parent.parent

CASES = [
    "B1",
    "paper_continuous_path",
    "shelf_reach",
    "shelf_pocket",
    "cluttered_reach",
    "6R16",
    "weld_arc",
    "inspection_polyline",
    "polyline_5r",
]

#: label -> (backend, the Lagrangian Hessian's objective model or None for none)
CONFIGS = {
    "slsqp": lambda: (get_backend("slsqp"), None),
    "ipopt-lbfgs": lambda: (IpoptBackend("limited-memory"), None),
    "ipopt-gn": lambda: (IpoptBackend("exact"), "gauss-newton"),
    "ipopt-exact": lambda: (IpoptBackend("exact"), "exact"),
}


def load(name: str) -> Scenario:
    if name in ("B1", "6R16"):
        import plan as bench  # benchmarks/plan.py (imports MuJoCo for its own baseline)

        return bench.b1() if name == "B1" else bench.cluttered(6, 16)
    path = Path(name) if name.endswith(".toml") else ROOT / "scenarios" / f"{name}.toml"
    return load_scenario(path)  # validate's loader: MJCF arms too


@dataclass(frozen=True)
class Row:
    case: str
    start: int
    config: str
    iterations: int
    objective: float
    violation: float
    feasible: bool
    dense_ok: bool
    status: str
    wall: float
    cpu: float


def solve_once(
    problem: TrajectoryProblem,
    x0: np.ndarray,
    backend: Backend,
    hessian: str | None,
    settings: SolverSettings,
) -> tuple[np.ndarray, int, str]:
    """One start as :func:`planner.solve.attempt.solve_attempt` runs it (preconditioned
    variables), with the Lagrangian Hessian of the objective model asked for."""
    base = problem.maps
    problem.use_maps(base)
    z0 = base.z_of(x0)
    R = preconditioner(problem, problem.evaluate(z0))
    problem.use_maps(base.rescaled(R))
    y0 = np.linalg.solve(R, z0)
    nlp = NlpFunctions(
        problem.nz,
        problem.objective,
        problem.equalities,
        problem.inequalities,
        lagrangian_hessian(problem, hessian) if hessian else None,  # type: ignore[arg-type]
    )
    res = backend.solve(nlp, y0, settings)
    x = problem.evaluate(res.z).x.copy()
    problem.use_maps(base)
    return x, res.iterations, res.status


def run_case(name: str, configs: list[str], repeats: int) -> list[Row]:
    scenario = load(name)
    opts = scenario.options
    guesses = initial_guesses(scenario)
    problem = scenario_problem(scenario)
    base = problem.maps
    x0s = [problem.layout.basis.fit(g.t, g.q).reshape(-1) for g in guesses]
    J0 = problem.objective_at(problem.evaluate(base.z_of(x0s[0])))[0]
    problem.objective_scale = float(J0) if np.isfinite(J0) and J0 > 0 else 1.0
    settings = SolverSettings(opts.tolerance, opts.max_iterations)
    lay = problem.layout
    c = problem.counts()
    print(
        f"\n{name}: {problem.nz} variables, {c['equality rows']} equality and "
        f"{c['inequality rows']} inequality rows, {len(x0s)} starts",
        flush=True,
    )
    print(
        f"  {'start':>5} {'backend':<12} {'iter':>5} {'wall':>9} {'cpu':>9} {'J':>14} "
        f"{'violation':>9} {'nodes':>7} {'dense':>5}  status"
    )
    rows = []
    for i, x0 in enumerate(x0s):
        for config in configs:
            walls, cpus = [], []
            for _ in range(repeats):
                backend, hessian = CONFIGS[config]()
                t0, c0 = time.perf_counter(), time.process_time()
                x, iterations, status = solve_once(problem, x0, backend, hessian, settings)
                walls.append(time.perf_counter() - t0)
                cpus.append(time.process_time() - c0)
            ev = problem.evaluate(base.z_of(x))
            J = float(problem.objective_at(ev)[0])
            worst = max((v.scaled for v in problem.violations(ev)), default=0.0)
            dense = all(ch.passed for ch in plan_checks(scenario, lay.basis, ev.coefficients))
            row = Row(
                name,
                i + 1,
                config,
                iterations,
                J,
                worst,
                bool(worst <= opts.feasibility_tolerance),
                dense,
                status,
                statistics.median(walls),
                statistics.median(cpus),
            )
            rows.append(row)
            print(
                f"  {i + 1:>5} {config:<12} {iterations:>5} {row.wall:>8.3f}s {row.cpu:>8.3f}s "
                f"{J:>14.8g} {worst:>9.1e} {'ok' if row.feasible else 'INFEAS':>7} "
                f"{'ok' if dense else 'fail':>5}  {status}",
                flush=True,
            )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("cases", nargs="*", default=CASES)
    ap.add_argument("--quick", action="store_true", help="B1 and one path case, one run each")
    ap.add_argument("--repeats", type=int, default=3, help="runs per start and backend")
    ap.add_argument("--configs", default=",".join(CONFIGS), help="comma-separated backends")
    ap.add_argument("--json", help="also write the rows as JSON lines to this file")
    args = ap.parse_args()
    configs = args.configs.split(",")
    unknown = [c for c in configs if c not in CONFIGS]
    if unknown:
        ap.error(f"unknown backend {unknown[0]!r}; known: {', '.join(CONFIGS)}")
    cases = ["B1", "paper_continuous_path"] if args.quick else args.cases
    repeats = 1 if args.quick else args.repeats
    print(f"Backends per start (median of {repeats} runs; BLAS at one thread)")
    with threadpool_limits(1):
        for name in cases:
            rows = run_case(name, configs, repeats)
            if args.json:
                with open(args.json, "a") as f:
                    for r in rows:
                        f.write(json.dumps(asdict(r)) + "\n")


if __name__ == "__main__":
    main()
