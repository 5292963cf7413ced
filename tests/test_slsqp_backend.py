"""The SLSQP backend (:mod:`planner.solve.backends.slsqp`): its driver of SciPy's compiled
routine gives ``scipy.optimize.minimize(method="SLSQP")``'s iterates bit for bit (random NLPs,
iteration limits, monitor stops, the paper's plans), the planner plans without importing
scipy.optimize, and an unsupported SciPy falls back to minimize."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import ROOT

import planner
from planner.solve.backends import BACKENDS, NlpFunctions, SolverSettings, slsqp_routine
from planner.solve.backends.slsqp import SlsqpBackend

SETTINGS = SolverSettings(tolerance=1e-10, max_iterations=100)


def random_nlp(seed: int, n: int, n_eq: int, n_in: int) -> tuple[NlpFunctions, np.ndarray]:
    """A convex quadratic objective, ``n_eq`` linear equalities and ``n_in`` quadratic
    inequalities ``r_k^2 - |z - c_k|^2 >= 0`` (discs about random centres), and a start."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    H, b = A @ A.T + 0.1 * np.eye(n), rng.normal(size=n)
    E, e = rng.normal(size=(n_eq, n)), rng.normal(size=n_eq)
    centres, radii = rng.normal(size=(n_in, n)), rng.uniform(1.5, 3.0, size=n_in)

    def objective(z):
        return float(0.5 * z @ H @ z + b @ z), H @ z + b

    def inequalities(z):
        d = z - centres
        return radii**2 - np.sum(d * d, axis=1), -2.0 * d

    nlp = NlpFunctions(n, objective, lambda z: (E @ z - e, E), inequalities)
    return nlp, rng.normal(size=n)


def both(nlp, z0, settings=SETTINGS, monitor=None):
    return (
        SlsqpBackend().solve(nlp, z0, settings, monitor),
        SlsqpBackend(direct=False).solve(nlp, z0, settings, monitor),
    )


def same(a, b) -> None:
    assert a.z.tobytes() == b.z.tobytes()
    assert (a.status, a.iterations, a.message, a.stopped) == (
        b.status,
        b.iterations,
        b.message,
        b.stopped,
    )


def test_the_compiled_routine_is_found_here():
    assert slsqp_routine.routine() is not None


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 8),
    n_eq=st.integers(0, 3),
    n_in=st.integers(0, 6),
)
def test_the_driver_gives_minimizes_iterates_bit_for_bit(seed, n, n_eq, n_in):
    nlp, z0 = random_nlp(seed, n, min(n_eq, n), n_in)
    same(*both(nlp, z0))


def test_iteration_limit_and_monitor_stop_as_minimize():
    nlp, z0 = random_nlp(7, 6, 2, 4)
    direct, via = both(nlp, z0, SolverSettings(1e-12, 2))
    same(direct, via)
    assert direct.status == "iteration_limit" and direct.iterations == 2
    seen: dict[str, list] = {"direct": [], "minimize": []}
    for key, backend in (("direct", SlsqpBackend()), ("minimize", SlsqpBackend(direct=False))):

        def monitor(z, k, key=key):
            seen[key].append((k, z.tobytes()))
            return "enough" if k == 3 else None

        seen[key + " result"] = [backend.solve(nlp, z0, SETTINGS, monitor)]
    same(seen["direct result"][0], seen["minimize result"][0])
    assert seen["direct result"][0].status == "stopped"
    assert seen["direct"] == seen["minimize"] and [k for k, _ in seen["direct"]] == [1, 2, 3]


@pytest.mark.parametrize("name", ["paper_point_to_point", "paper_p2p_obstacles"])
def test_the_papers_plans_are_minimizes_bit_for_bit(name, monkeypatch):
    scenario = planner.load_scenario(ROOT / "scenarios" / f"{name}.toml")
    direct = planner.plan(scenario)

    class ThroughMinimize(SlsqpBackend):
        def __init__(self) -> None:
            super().__init__(direct=False)

    monkeypatch.setitem(BACKENDS, "slsqp", ThroughMinimize)
    via = planner.plan(scenario)
    assert direct.success and via.success
    assert direct.trajectory.coefficients.tobytes() == via.trajectory.coefficients.tobytes()
    assert direct.objective == via.objective


def test_an_unsupported_scipy_falls_back_to_minimize(monkeypatch):
    import scipy

    slsqp_routine.routine.cache_clear()
    monkeypatch.setattr(scipy, "__version__", "1.99.0")
    try:
        assert slsqp_routine.routine() is None
        nlp, z0 = random_nlp(3, 4, 1, 3)
        direct = SlsqpBackend().solve(nlp, z0, SETTINGS)
    finally:
        slsqp_routine.routine.cache_clear()
    monkeypatch.undo()
    same(direct, SlsqpBackend().solve(nlp, z0, SETTINGS))


def test_version_parsing():
    minor = slsqp_routine._minor
    assert minor("1.17.1") == (1, 17) and minor("1.18.0rc1") == (1, 18)
    assert minor("2.0.0.dev0+abc") == (2, 0) and minor("garbage") == (-1, -1)


@pytest.mark.parametrize("name", ["paper_point_to_point", "cluttered_reach"])
def test_planning_imports_neither_scipy_optimize_nor_scipy_interpolate(name):
    """A plan (quintic, or B-spline among obstacles) loads neither scipy.optimize nor
    scipy.interpolate; the SLSQP routine is not left in sys.modules, and scipy.optimize
    imported afterwards works as usual."""
    code = """
import sys
import planner
r = planner.plan(planner.load_scenario(sys.argv[1]))
assert r.success, r.message
loaded = sorted(m for m in sys.modules if m.startswith(("scipy.optimize", "scipy.interpolate")))
assert loaded == [], loaded
from scipy.optimize import minimize
x = minimize(lambda x: float((x[0] - 1.0) ** 2), [3.0], method="SLSQP").x
assert abs(x[0] - 1.0) < 1e-6, x
print("ok")
"""
    scenario = str(ROOT / "scenarios" / f"{name}.toml")
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    out = subprocess.run(
        [sys.executable, "-c", code, scenario], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
