"""Torque agreement with MuJoCo: ``mj_inverse`` at random states for several arm sizes and
for the committed paper model; derivatives against ``mjd_inverseFD``.

Tolerances. The planner and MuJoCo compute the same torque by different algorithms
(closed-form Lagrange sums versus recursive Newton-Euler), so they agree to round-off:
TORQUE_REL = 1e-9 of max(1, max|tau|) is the bar (measured: below 1e-15).
``mjd_inverseFD`` uses forward differences of step 1e-7: truncation ~ 5e-8 of the second
derivative's scale, round-off ~ 2e-9; FD_REL = 1e-6 of max(1, max|tau|, max|derivative|).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from support import ROOT, random_arm, random_states

from planner import inverse_dynamics, inverse_dynamics_derivatives, paper_arm
from validate import MujocoInverse, mujoco_inverse_dynamics

TORQUE_REL = 1e-9
FD_REL = 1e-6


def assert_torques_agree(tau, tau_mj):
    bound = TORQUE_REL * max(1.0, float(np.abs(tau).max()))
    err = float(np.abs(tau - tau_mj).max())
    assert err <= bound, f"max |delta tau| = {err:.3e} N m > {bound:.3e}"


@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 12])
def test_torques_agree_with_mj_inverse(n):
    rng = np.random.default_rng(100 + n)
    arm = random_arm(rng, n)
    q, qd, qdd = random_states(rng, n, 1000)
    assert_torques_agree(
        inverse_dynamics(arm, q, qd, qdd), mujoco_inverse_dynamics(arm, q, qd, qdd)
    )


@pytest.mark.parametrize("gravity", [0.0, 9.81])
def test_torques_agree_for_committed_paper_model(gravity):
    model = mujoco.MjModel.from_xml_path(str(ROOT / "models" / "arm3r.xml"))
    model.opt.gravity[:] = [0.0, -gravity, 0.0]
    rng = np.random.default_rng(7)
    q, qd, qdd = random_states(rng, 3, 1000)
    assert_torques_agree(
        inverse_dynamics(paper_arm(gravity=gravity), q, qd, qdd),
        MujocoInverse(model).torques(q, qd, qdd),
    )


@pytest.mark.parametrize("n", [1, 3, 6, 12])
def test_derivatives_agree_with_mjd_inverse_fd(n):
    rng = np.random.default_rng(200 + n)
    arm = random_arm(rng, n)
    q, qd, qdd = random_states(rng, n, 100)
    ours = inverse_dynamics_derivatives(arm, q, qd, qdd)
    theirs = MujocoInverse.of_arm(arm).derivatives(q, qd, qdd, eps=1e-7)
    for name, a, b in (
        ("dtau_dq", ours.dtau_dq, theirs.dtau_dq),
        ("dtau_dqd", ours.dtau_dqd, theirs.dtau_dqd),
        ("mass", ours.mass, theirs.mass),
    ):
        bound = FD_REL * max(1.0, float(np.abs(ours.tau).max()), float(np.abs(a).max()))
        err = float(np.abs(a - b).max())
        assert err <= bound, f"{name}: max difference {err:.3e} > {bound:.3e}"


def test_mj_inverse_refuses_rk4_models():
    model = mujoco.MjModel.from_xml_path(str(ROOT / "models" / "arm3r.xml"))
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    with pytest.raises(ValueError, match="RK4"):
        MujocoInverse(model)
