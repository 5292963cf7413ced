"""Kinematics against central differences and against MuJoCo's body and site positions."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from hypothesis import given
from support import arms_and_states, directional_difference, random_arm, random_states

from planner import (
    ArmError,
    com_positions,
    joint_positions,
    point_jacobians,
    tip_angle,
    tip_jacobian,
    tip_jacobian_dot,
    tip_position,
)
from validate import arm_spec

H = 1e-6  # central-difference step [rad]; truncation ~ H^2 |p'''| ~ 1e-12 m for l <= 1 m
FD_TOL = 1e-8  # [m/rad]: truncation plus round-off ~ 1e-16 / H, with margin


def central(f, q, dq):
    return directional_difference(f, q, dq, H)


@given(arms_and_states(1, 10, N=4))
def test_tip_and_point_jacobians_match_central_differences(case):
    arm, q, _, _ = case
    J = tip_jacobian(arm, q)
    P = point_jacobians(arm, q)
    for a in range(arm.n):
        e = np.zeros(arm.n)
        e[a] = 1.0
        np.testing.assert_allclose(
            J[..., a], central(lambda x: tip_position(arm, x), q, e), rtol=0, atol=FD_TOL
        )
        np.testing.assert_allclose(
            P[..., a], central(lambda x: joint_positions(arm, x), q, e), rtol=0, atol=FD_TOL
        )
    np.testing.assert_allclose(P[..., -1, :, :], J, rtol=1e-14, atol=1e-15)
    np.testing.assert_array_equal(P[..., 0, :, :], 0.0)


@given(arms_and_states(1, 10, N=4))
def test_jacobian_dot_matches_derivative_along_velocity(case):
    arm, q, qd, _ = case
    Jd = tip_jacobian_dot(arm, q, qd)
    np.testing.assert_allclose(
        Jd,
        central(lambda x: tip_jacobian(arm, x), q, qd),
        rtol=0,
        atol=FD_TOL * max(1.0, np.abs(qd).max()),
    )


def test_tip_angle_and_shapes():
    rng = np.random.default_rng(1)
    arm = random_arm(rng, 4)
    q = rng.normal(size=(7, 4))
    assert joint_positions(arm, q).shape == (7, 5, 2)
    assert com_positions(arm, q).shape == (7, 4, 2)
    assert tip_position(arm, q[0]).shape == (2,)
    assert tip_jacobian(arm, q).shape == (7, 2, 4)
    assert point_jacobians(arm, q).shape == (7, 5, 2, 4)
    np.testing.assert_array_equal(tip_angle(arm, q), q.sum(axis=1))
    np.testing.assert_array_equal(joint_positions(arm, q)[:, 0], np.broadcast_to(arm.base, (7, 2)))


def test_wrong_shape_is_refused():
    arm = random_arm(np.random.default_rng(2), 3)
    with pytest.raises(ArmError, match=r"q must have shape \(\.\.\., 3\)"):
        tip_position(arm, np.zeros((5, 4)))


@pytest.mark.parametrize("n", [1, 2, 3, 7, 12])
def test_positions_match_mujoco(n):
    """Joint origins (body xpos), COMs (body xipos) and the tip site against MuJoCo."""
    rng = np.random.default_rng(n)
    arm = random_arm(rng, n)
    model = arm_spec(arm).compile()
    data = mujoco.MjData(model)
    q, _, _ = random_states(rng, n, 200)
    P, C, T = joint_positions(arm, q), com_positions(arm, q), tip_position(arm, q)
    tip = model.site("tip").id
    for i in range(len(q)):
        data.qpos[:] = q[i]
        mujoco.mj_kinematics(model, data)
        np.testing.assert_allclose(data.xpos[1:, :2], P[i, :-1], rtol=0, atol=1e-14)
        np.testing.assert_allclose(data.xipos[1:, :2], C[i], rtol=0, atol=1e-14)
        np.testing.assert_allclose(data.site_xpos[tip, :2], T[i], rtol=0, atol=1e-14)
        np.testing.assert_array_equal(data.xpos[1:, 2], 0.0)
