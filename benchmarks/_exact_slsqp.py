"""B1 the plain way with exact gradients: what a user writes in an afternoon with armplan's
dynamics and scipy, for ``plan.py`` to compare armplan's solver layer against.

The same NLP as armplan's (the quintic basis in Bernstein form on normalised time, power
objective by the trapezoid rule over the 101 samples, the start, rest at both ends, the tip
goal and |qdd| <= 3 rad/s^2 at the samples), written directly: the 18 control points are
the variables, every condition is an SLSQP constraint (no elimination of the linear
equalities, no preconditioning), one start (armplan's first initial guess, fitted to the
basis). The objective's gradient is exact, from ``planner.inverse_dynamics_derivatives``:

    dJ/dC = B0' (u dtau/dq) + B1' (u dtau/dqd + 2 w P tau) + B2' (u M),  u = 2 w P qd,

with P = qd * tau the joint powers and w the quadrature weights; the tip goal's Jacobian is
``planner.tip_jacobian`` through B0 at T. Only the public API of ``planner`` is used.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

import planner

Array = NDArray[np.float64]


class ExactSLSQP:
    """One point-to-point scenario (tip goal, quintic or B-spline basis, power objective,
    trapezoid rule, acceleration limits), solved by SLSQP with exact gradients."""

    def __init__(self, scenario: planner.Scenario) -> None:
        opts, task = scenario.options, scenario.task
        if not isinstance(task, planner.PointToPointTask) or task.goal is None:
            raise ValueError("ExactSLSQP handles point-to-point tasks with a tip goal")
        if opts.objective != "power" or opts.quadrature != "trapezoid":
            raise ValueError("ExactSLSQP handles the power objective by the trapezoid rule")
        self.arm, self.T = scenario.arm, scenario.duration
        self.q0, self.goal = np.asarray(task.q_start), np.asarray(task.goal)
        K = 6 if opts.basis == "quintic" else opts.control_points
        basis = planner.TrajectoryBasis(opts.basis, self.T, K)
        self.K, self.n = K, self.arm.n
        t = np.linspace(0.0, self.T, opts.samples)
        self.B0, self.B1, self.B2 = (np.asarray(b) for b in basis.matrices(t))
        h = t[1] - t[0]
        self.w = np.full(len(t), h)
        self.w[[0, -1]] = h / 2
        guess = planner.initial_guesses(scenario)[0]
        self.x0 = basis.fit(guess.t, guess.q).reshape(-1)
        eye = np.eye(self.n)
        # Linear equalities q(0) = q0, qd(0) = 0, qd(T) = 0 on x = vec(C) (row-major, K x n).
        self.A_eq = np.vstack(
            [np.kron(self.B0[0], eye), np.kron(self.B1[0], eye), np.kron(self.B1[-1], eye)]
        )
        self.b_eq = np.concatenate([self.q0, np.zeros(2 * self.n)])
        amax = scenario.arm.limits.qdd_max
        self.A_acc = np.kron(self.B2, eye) if amax is not None else np.zeros((0, K * self.n))
        self.amax = np.tile(amax, len(t)) if amax is not None else np.zeros(0)

    def motion(self, x: Array) -> tuple[Array, Array, Array]:
        C = x.reshape(self.K, self.n)
        return self.B0 @ C, self.B1 @ C, self.B2 @ C

    def objective(self, x: Array) -> tuple[float, Array]:
        """J [W^2 s] and dJ/dx (K n,)."""
        q, qd, qdd = self.motion(x)
        d = planner.inverse_dynamics_derivatives(self.arm, q, qd, qdd)
        P = qd * d.tau
        J = float(self.w @ np.sum(P * P, axis=1))
        u = 2.0 * self.w[:, None] * P * qd  # dJ/dtau (N, n)
        g_q = np.einsum("ki,kia->ka", u, d.dtau_dq)
        g_qd = np.einsum("ki,kia->ka", u, d.dtau_dqd) + 2.0 * self.w[:, None] * P * d.tau
        g_qdd = np.einsum("ki,kia->ka", u, d.mass)
        grad = self.B0.T @ g_q + self.B1.T @ g_qd + self.B2.T @ g_qdd
        return J, grad.reshape(-1)

    def equalities(self, x: Array) -> Array:
        C = x.reshape(self.K, self.n)
        tip = planner.tip_position(self.arm, self.B0[-1] @ C)
        return np.concatenate([self.A_eq @ x - self.b_eq, tip - self.goal])

    def equalities_jac(self, x: Array) -> Array:
        C = x.reshape(self.K, self.n)
        J = planner.tip_jacobian(self.arm, self.B0[-1] @ C)  # (2, n)
        return np.vstack([self.A_eq, np.kron(self.B0[-1], J)])

    def inequalities(self, x: Array) -> Array:
        a = self.A_acc @ x
        return np.concatenate([self.amax - a, self.amax + a])

    def inequalities_jac(self, x: Array) -> Array:
        return np.vstack([-self.A_acc, self.A_acc])

    def solve(self):
        """scipy's OptimizeResult (``fun``, ``nit``, ``success``, ``x``)."""
        return minimize(
            self.objective,
            self.x0,
            jac=True,
            method="SLSQP",
            constraints=[
                {"type": "eq", "fun": self.equalities, "jac": self.equalities_jac},
                {"type": "ineq", "fun": self.inequalities, "jac": self.inequalities_jac},
            ],
            options={"maxiter": 500, "ftol": 1e-12},
        )
