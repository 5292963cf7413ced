"""The IPOPT backend (:mod:`planner.solve.backends.ipopt`): the reference optima of
:mod:`test_reference` planned through it with either Hessian, its statuses and monitor, its
silence, and the planner without casadi.

The reference tolerances are those of :mod:`test_reference`: the cubic to 1e-7 relative in
J and 1e-7 rad in q, the KKT solution to 1e-9 in J and 1e-7 in the coefficients, B1's
optimum J* = 5.3195783 W^2 s to 1e-6. IPOPT stops at a KKT error of 1e-10 and a constraint
violation of 1e-10 in the scaled problem (:data:`~planner.solve.backends.ipopt.TOL`), which
puts J within ~1e-12 relative of the optimum.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import numpy as np
import pytest
import test_reference as reference

from planner.errors import PlanError
from planner.solve.backends import BACKENDS, NlpFunctions, SolverSettings, get_backend
from planner.solve.backends.ipopt import IpoptBackend

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("casadi") is None, reason="casadi (IPOPT's library) not installed"
)

HESSIANS = ["exact", "limited-memory"]


@pytest.fixture(params=HESSIANS)
def hessian(request, monkeypatch):
    """Plans through IPOPT with the given Hessian (plan() takes the registered class)."""

    class WithHessian(IpoptBackend):
        def __init__(self) -> None:
            super().__init__(request.param)

    monkeypatch.setitem(BACKENDS, "ipopt", WithHessian)
    return request.param


def test_registered_by_name():
    assert isinstance(get_backend("ipopt"), IpoptBackend)
    assert get_backend("ipopt").name == "ipopt"


# The reference optima of test_reference, through IPOPT with either Hessian.


@pytest.mark.parametrize("basis", ["quintic", "bspline"])
@pytest.mark.parametrize("goal", ["q_goal", "tip"])
def test_single_link_torque_optimum_is_the_cubic(basis, goal, hessian):
    reference.test_single_link_torque_optimum_is_the_cubic(basis, goal, "ipopt")


def test_trapezoid_optimum_matches_an_independent_kkt_solve(hessian):
    reference.test_trapezoid_optimum_matches_an_independent_kkt_solve("ipopt")


def test_rest_acceleration_forces_minimum_jerk(hessian):
    """No free variables: the backend is not called, the motion is the polynomial."""
    reference.test_rest_acceleration_forces_minimum_jerk("ipopt")


def test_holding_a_pose_costs_no_power(hessian):
    reference.test_holding_a_pose_costs_no_power("ipopt")


def test_benchmark_b1_reaches_the_published_optimum(hessian):
    reference.test_benchmark_b1_reaches_the_published_optimum("ipopt")


# -- the seam, on a small NLP with a known solution ----------------------------------------


def disc_nlp() -> NlpFunctions:
    """min (x - 2)^2 + (y - 1)^2 s.t. x - y = 0 and 1 - x^2 - y^2 >= 0: on the line the
    unconstrained minimum x = 1.5 lies outside the unit disc, so the optimum is where the
    line meets the circle, x = y = 1 / sqrt(2)."""

    def objective(z):
        d = z - np.array([2.0, 1.0])
        return float(d @ d), 2 * d

    def hessian(z, sigma, lam_eq, lam_in):
        return (2 * sigma - 2 * lam_in[0]) * np.eye(2)

    return NlpFunctions(
        2,
        objective,
        lambda z: (np.array([z[0] - z[1]]), np.array([[1.0, -1.0]])),
        lambda z: (np.array([1.0 - z @ z]), -2 * z[None, :]),
        hessian,
    )


Z0 = np.array([-0.5, 0.3])


@pytest.mark.parametrize("mode", HESSIANS)
def test_converges_on_a_small_nlp(mode):
    res = IpoptBackend(mode).solve(disc_nlp(), Z0, SETTINGS)
    assert res.status == "converged", res.message
    np.testing.assert_allclose(res.z, np.full(2, np.sqrt(0.5)), rtol=0, atol=1e-9)


SETTINGS = SolverSettings(tolerance=1e-12, max_iterations=200)


def test_iteration_limit_and_monitor_stop():
    nlp, z0 = disc_nlp(), Z0
    res = IpoptBackend().solve(nlp, z0, SolverSettings(1e-12, 2))
    assert res.status == "iteration_limit" and res.iterations == 2
    seen = []

    def monitor(z, k):
        seen.append((k, z.copy()))
        return "enough" if k == 3 else None

    res = IpoptBackend().solve(nlp, z0, SETTINGS, monitor)
    assert (res.status, res.stopped, res.iterations) == ("stopped", "enough", 3)
    assert [k for k, _ in seen] == [1, 2, 3]
    np.testing.assert_array_equal(seen[-1][1], res.z)


def test_an_error_in_a_callback_is_raised_after_the_solve():
    nlp = disc_nlp()
    calls = []

    def broken(z):
        calls.append(1)
        if len(calls) > 3:
            raise ZeroDivisionError("inside the objective")
        return nlp.objective(z)

    bad = NlpFunctions(2, broken, nlp.equalities, nlp.inequalities, nlp.hessian)
    with pytest.raises(ZeroDivisionError, match="inside the objective"):
        IpoptBackend().solve(bad, Z0, SETTINGS)


def test_silent_and_writes_nothing(tmp_path, monkeypatch, capfd):
    """No banner, no iteration log, no output file, no options file read from the cwd."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ipopt.opt").write_text("print_level 12\noutput_file ipopt.out\n")
    res = IpoptBackend().solve(disc_nlp(), Z0, SETTINGS)
    assert res.status == "converged"
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ipopt.opt"]


def test_the_planner_imports_and_plans_without_casadi():
    """casadi hidden: the planner imports and plans with SLSQP without loading IPOPT's
    library, and asking for IPOPT says what to install."""
    code = """
import sys
sys.modules["casadi"] = None  # import casadi fails, find_spec finds nothing
import planner
from planner.errors import PlanError
from planner.solve.backends import _ipopt_c
from test_reference import b1
r = planner.plan(b1())
assert r.success, r.message
assert _ipopt_c._library.cache_info().currsize == 0
assert not any("libipopt" in line for line in open("/proc/self/maps"))
try:
    planner.plan(b1("ipopt"))
except PlanError as e:
    assert "casadi" in str(e) and "pip install" in str(e), e
    print("refused:", e)
else:
    raise AssertionError("IPOPT ran without casadi")
"""
    env = {**os.environ, "PYTHONPATH": os.path.dirname(__file__)}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert (
        "refused: planner.solver = 'ipopt' cannot be used: the ipopt solver needs IPOPT's library"
        in out.stdout
    )


def test_unknown_hessian_mode_is_refused():
    with pytest.raises(ValueError, match="limited-memory"):
        IpoptBackend("bfgs")  # type: ignore[arg-type]


def test_missing_library_is_a_plan_error(monkeypatch):
    from planner.solve.backends import _ipopt_c

    monkeypatch.setattr(_ipopt_c.importlib.util, "find_spec", lambda name: None)
    with pytest.raises(PlanError, match="casadi is not installed"):
        _ipopt_c.library_path()
