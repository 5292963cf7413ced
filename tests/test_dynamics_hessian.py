"""The closed-form Hessian of weighted torques against central differences of their exact
vector-Jacobian product (itself checked against MuJoCo and finite differences elsewhere).

Central differences of step H = 1e-6 of the gradient have truncation error ~ H^2 |tau''''|
and round-off ~ 1e-16 |grad| / H; both stay below REL = 1e-7 of max(1, the largest entry) for the
random arms and states here (measured: at most 3e-9).
"""

from __future__ import annotations

import numpy as np
import pytest
from support import central_jacobian, random_arm, random_states

from planner.model.dynamics import DynamicsEvaluation
from planner.model.dynamics_hessian import weighted_torque_hessian

H = 1e-6
REL = 1e-7


def full_hessian(T, n: int) -> np.ndarray:
    """(3n, 3n) the Hessian in (q, qd, qdd) from its blocks."""
    out = np.zeros((3 * n, 3 * n))
    q, qd, qdd = slice(0, n), slice(n, 2 * n), slice(2 * n, 3 * n)
    out[q, q], out[qd, qd] = T.qq, T.qd_qd
    out[q, qd], out[qd, q] = T.q_qd, T.q_qd.T
    out[q, qdd], out[qdd, q] = T.q_qdd, T.q_qdd.T
    return out


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6, 8])
@pytest.mark.parametrize("gravity", [0.0, 9.81])
def test_weighted_torque_hessian_matches_central_differences(n, gravity):
    rng = np.random.default_rng(100 * n + int(gravity))
    arm = random_arm(rng, n, gravity=gravity)
    q, qd, qdd = random_states(rng, n, 4)
    lam = rng.normal(size=(4, n))
    T = weighted_torque_hessian(DynamicsEvaluation(arm, q, qd, qdd), lam)
    for k in range(4):

        def grad(x, k=k):
            a, b, c = np.split(x, 3)
            return np.concatenate(DynamicsEvaluation(arm, a, b, c).vjp(lam[k]))

        x = np.concatenate([q[k], qd[k], qdd[k]])
        numeric = central_jacobian(grad, x, H)
        analytic = full_hessian(type(T)(*(X[k] for X in T)), n)
        scale = max(1.0, np.abs(numeric).max())
        np.testing.assert_allclose(analytic, numeric, rtol=0, atol=REL * scale)


def test_weighted_torque_hessian_is_linear_in_the_weights_and_keeps_shapes():
    rng = np.random.default_rng(3)
    arm = random_arm(rng, 3)
    q, qd, qdd = random_states(rng, 3, 6)
    dyn = DynamicsEvaluation(arm, q.reshape(2, 3, 3), qd.reshape(2, 3, 3), qdd.reshape(2, 3, 3))
    a, b = rng.normal(size=(2, 2, 3, 3))
    Ta, Tb, Tab = (weighted_torque_hessian(dyn, w) for w in (a, b, 2 * a - b))
    for xa, xb, xab in zip(Ta, Tb, Tab, strict=True):
        assert xa.shape == (2, 3, 3, 3)
        np.testing.assert_allclose(xab, 2 * xa - xb, rtol=0, atol=1e-12 * np.abs(xab).max())
