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

import dataclasses
import importlib.util
import os
import subprocess
import sys

import numpy as np
import pytest
from test_reference import Q0, D, T, b1, joint_inertia, one_link

from planner import PlanarArm, PlannerOptions, PointToPointTask, Scenario, plan
from planner.errors import PlanError
from planner.nlp.build import make_basis
from planner.nlp.objectives import quadrature_weights
from planner.solve.backends import BACKENDS, NlpFunctions, SolverSettings, get_backend
from planner.solve.backends.ipopt import IpoptBackend

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("casadi") is None, reason="casadi (IPOPT's library) not installed"
)

HESSIANS = ["exact", "limited-memory"]


def ipopt(scenario: Scenario) -> Scenario:
    """``scenario`` with ``planner.solver = "ipopt"``."""
    return dataclasses.replace(
        scenario, options=dataclasses.replace(scenario.options, solver="ipopt")
    )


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


@pytest.mark.parametrize("basis", ["quintic", "bspline"])
@pytest.mark.parametrize("goal", ["q_goal", "tip"])
def test_single_link_torque_optimum_is_the_cubic(basis, goal, hessian):
    arm = one_link()
    if goal == "q_goal":
        task = PointToPointTask(q_start=[Q0], q_goal=[Q0 + D])
    else:
        task = PointToPointTask(q_start=[Q0], goal=0.5 * np.array([np.cos(Q0 + D), np.sin(Q0 + D)]))
    opts = PlannerOptions(objective="torque", basis=basis, samples=201, quadrature="simpson")
    r = plan(ipopt(Scenario("cubic", T, arm, task, opts)))
    assert r.success, r.message
    assert r.objective == pytest.approx(joint_inertia(arm) ** 2 * 12 * D**2 / T**3, rel=1e-7)
    s = r.trajectory.t / T
    np.testing.assert_allclose(
        r.trajectory.q[:, 0], Q0 + D * (3 * s**2 - 2 * s**3), rtol=0, atol=1e-7
    )


def test_trapezoid_optimum_matches_an_independent_kkt_solve(hessian):
    arm = one_link()
    opts = PlannerOptions(objective="torque", basis="bspline", control_points=9, samples=41)
    r = plan(ipopt(Scenario("kkt", T, arm, PointToPointTask(q_start=[Q0], q_goal=[Q0 + D]), opts)))
    basis = make_basis(opts, T)
    t = np.linspace(0, T, 41)
    B2 = basis.matrices(t).B2
    H = joint_inertia(arm) ** 2 * B2.T @ (quadrature_weights(t)[:, None] * B2)
    ends = basis.matrices([0.0, T])
    A = np.vstack([ends.B0[0], ends.B1[0], ends.B1[1], ends.B0[1]])
    b = np.array([Q0, 0.0, 0.0, Q0 + D])
    K = np.block([[2 * H, A.T], [A, np.zeros((4, 4))]])
    c = np.linalg.solve(K, np.r_[np.zeros(len(H)), b])[: len(H)]
    assert r.success
    assert r.objective == pytest.approx(float(c @ H @ c), rel=1e-9)
    np.testing.assert_allclose(r.trajectory.coefficients[:, 0], c, rtol=0, atol=1e-7)


def test_rest_acceleration_forces_minimum_jerk(hessian):
    """No free variables: the backend is not called, the motion is the polynomial."""
    arm = one_link()
    opts = PlannerOptions(
        objective="torque",
        basis="quintic",
        samples=201,
        quadrature="simpson",
        rest_acceleration=True,
    )
    task = PointToPointTask(q_start=[Q0], q_goal=[Q0 + D])
    r = plan(ipopt(Scenario("minjerk", T, arm, task, opts)))
    assert r.success and r.counts["free variables"] == 0
    s = r.trajectory.t / T
    np.testing.assert_allclose(
        r.trajectory.q[:, 0], Q0 + D * (10 * s**3 - 15 * s**4 + 6 * s**5), rtol=0, atol=1e-12
    )


def test_holding_a_pose_costs_no_power(hessian):
    arm = PlanarArm([0.4, 0.3, 0.2], [1.0, 2.0, 1.0])
    q0 = np.array([0.4, -0.3, 0.9])
    r = plan(ipopt(Scenario("hold", 2.0, arm, PointToPointTask(q_start=q0, q_goal=q0))))
    assert r.success, r.message
    assert 0.0 <= r.objective <= 1e-20
    np.testing.assert_allclose(
        r.trajectory.q, np.broadcast_to(q0, r.trajectory.q.shape), rtol=0, atol=1e-10
    )


def test_benchmark_b1_reaches_the_published_optimum(hessian):
    r = plan(b1("ipopt"))
    assert r.success, r.message
    assert r.objective == pytest.approx(5.3195783, rel=1e-6)
    np.testing.assert_allclose(r.trajectory.q[-1], [-0.4013, 1.5142, 0.5707], rtol=0, atol=1e-4)
    assert np.abs(r.trajectory.qdd).max() == pytest.approx(3.0, abs=1e-8)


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
