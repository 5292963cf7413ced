"""Named reference problems whose optimum is known in closed form (or from an independent
solve), planned end to end.

1. One link in zero gravity, rest to rest through angle d in time T, objective ``torque``:
   minimising the integral of (J qdd)^2 with J = I + m r^2 the inertia about the joint gives
   the cubic q0 + d (3 s^2 - 2 s^3), s = t / T, with cost J^2 * 12 d^2 / T^3.
2. The same with ``rest_acceleration``: a quintic with q, qd, qdd fixed at both ends is the
   minimum-jerk polynomial 10 s^3 - 15 s^4 + 6 s^5, cost J^2 d^2 (120 / 7) / T^3.
3. Holding a pose (goal = start) under gravity costs no power: J = 0, the arm stays still.
4. Benchmark B1 (issue text): J = 5.31958 W^2 s, q(T) near (-0.4013, 1.5142, 0.5707) rad,
   the acceleration bound active.

With Simpson's rule on 201 samples the cubic's integrand (degree 2) is integrated exactly, so
the planner must match that closed form to 1e-7 relative (the SLSQP tolerance).

Every installed backend (``planner.solver``) is held to the same optima.
"""

from __future__ import annotations

import numpy as np
import pytest

from planner import (
    JointLimits,
    PlanarArm,
    PlannerOptions,
    PointToPointTask,
    Scenario,
    plan,
)
from planner.nlp.build import make_basis
from planner.nlp.objectives import quadrature_weights
from planner.solve.backends import BACKENDS, available

T, D, Q0 = 1.5, 1.2, 0.3
INSTALLED = [name for name in BACKENDS if not available(name)]


@pytest.fixture(params=INSTALLED)
def solver(request) -> str:
    """Each installed backend in turn."""
    return request.param


def one_link(**kw) -> PlanarArm:
    return PlanarArm(lengths=[0.5], masses=[2.0], com_fractions=[0.4], gravity=0.0, **kw)


def joint_inertia(arm: PlanarArm) -> float:
    return float(arm.inertias[0] + arm.masses[0] * arm.com_distances[0] ** 2)


@pytest.mark.parametrize("basis", ["quintic", "bspline"])
@pytest.mark.parametrize("goal", ["q_goal", "tip"])
def test_single_link_torque_optimum_is_the_cubic(basis, goal, solver):
    arm = one_link()
    if goal == "q_goal":
        task = PointToPointTask(q_start=[Q0], q_goal=[Q0 + D])
    else:
        task = PointToPointTask(q_start=[Q0], goal=0.5 * np.array([np.cos(Q0 + D), np.sin(Q0 + D)]))
    opts = PlannerOptions(
        objective="torque", basis=basis, samples=201, quadrature="simpson", solver=solver
    )
    r = plan(Scenario("cubic", T, arm, task, opts))
    assert r.success, r.message
    Jexact = joint_inertia(arm) ** 2 * 12 * D**2 / T**3
    assert r.objective == pytest.approx(Jexact, rel=1e-7)
    s = r.trajectory.t / T
    np.testing.assert_allclose(
        r.trajectory.q[:, 0], Q0 + D * (3 * s**2 - 2 * s**3), rtol=0, atol=1e-7
    )


def test_trapezoid_optimum_matches_an_independent_kkt_solve(solver):
    """With the trapezoid rule the discrete optimum is not exactly the cubic; it is the
    solution of an equality-constrained QP, solved here directly from the basis matrices."""
    arm = one_link()
    opts = PlannerOptions(
        objective="torque", basis="bspline", control_points=9, samples=41, solver=solver
    )
    r = plan(Scenario("kkt", T, arm, PointToPointTask(q_start=[Q0], q_goal=[Q0 + D]), opts))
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


def test_rest_acceleration_forces_minimum_jerk(solver):
    arm = one_link()
    opts = PlannerOptions(
        objective="torque",
        basis="quintic",
        samples=201,
        quadrature="simpson",
        rest_acceleration=True,
        solver=solver,
    )
    r = plan(Scenario("minjerk", T, arm, PointToPointTask(q_start=[Q0], q_goal=[Q0 + D]), opts))
    assert r.success, r.message
    assert r.counts["free variables"] == 0
    t = r.trajectory.t
    s = t / T
    np.testing.assert_allclose(
        r.trajectory.q[:, 0], Q0 + D * (10 * s**3 - 15 * s**4 + 6 * s**5), rtol=0, atol=1e-12
    )
    # The integrand (J qdd)^2 has degree 6, so Simpson's rule is not exact: the planner's
    # value is the rule applied to the exact motion, and that lies within Simpson's error
    # bound (T h^4 / 180 times the fourth derivative, ~5e-7 relative here) of the closed form.
    J = joint_inertia(arm)
    qdd = D / T**2 * (60 * s - 180 * s**2 + 120 * s**3)
    assert r.objective == pytest.approx(
        float(quadrature_weights(t, "simpson") @ (J * qdd) ** 2), rel=1e-12
    )
    assert r.objective == pytest.approx(J**2 * D**2 * 120 / 7 / T**3, rel=1e-6)


def test_holding_a_pose_costs_no_power(solver):
    arm = PlanarArm([0.4, 0.3, 0.2], [1.0, 2.0, 1.0])
    q0 = np.array([0.4, -0.3, 0.9])
    r = plan(
        Scenario(
            "hold", 2.0, arm, PointToPointTask(q_start=q0, q_goal=q0), PlannerOptions(solver=solver)
        )
    )
    assert r.success
    assert 0.0 <= r.objective <= 1e-20
    np.testing.assert_allclose(
        r.trajectory.q, np.broadcast_to(q0, r.trajectory.q.shape), rtol=0, atol=1e-10
    )


def b1(solver: str = "auto") -> Scenario:
    arm = PlanarArm(
        [0.4, 0.4, 0.4], [1.0, 2.0, 1.0], gravity=9.81, limits=JointLimits(qdd_max=[3.0, 3.0, 3.0])
    )
    return Scenario(
        "B1",
        2.0,
        arm,
        PointToPointTask(q_start=[-0.5, 1.0, 0.8], goal=[0.5, 0.6]),
        PlannerOptions(solver=solver),
    )


def test_benchmark_b1_reaches_the_published_optimum(solver):
    r = plan(b1(solver))
    assert r.success, r.message
    assert r.objective == pytest.approx(5.31958, rel=1e-6)
    np.testing.assert_allclose(r.trajectory.q[-1], [-0.4013, 1.5142, 0.5707], rtol=0, atol=1e-4)
    assert np.abs(r.trajectory.qdd).max() == pytest.approx(3.0, abs=1e-8)
