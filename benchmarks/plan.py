"""Planning speed: benchmark B1 solved by armplan and, in the same run, by what a user without
armplan would write (SLSQP with finite-difference gradients and torques from MuJoCo's
``mj_inverse``).

    python benchmarks/plan.py [--quick]

B1: the 3R arm with l = (0.4, 0.4, 0.4) m, m = (1, 2, 1) kg, COM at mid-link, uniform-rod
inertias, g = 9.81; T = 2 s; quintic basis; q_start = (-0.5, 1.0, 0.8) rad, at rest at both
ends (qdd free); tip goal (0.5, 0.6) m; |qdd_i| <= 3 rad/s^2; power objective on 101 samples.
Its optimum is J = 5.31958 W^2 s.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
from scipy.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parent))

from planner import JointLimits, PlanarArm, PlannerOptions, PointToPointTask, Scenario, plan
from planner.initial import ik_branches, minimum_jerk
from validate import inverse_model

J_STAR = 5.31958
T, N = 2.0, 101
Q0 = np.array([-0.5, 1.0, 0.8])
GOAL = np.array([0.5, 0.6])


def b1(starts: int | None = None) -> Scenario:
    arm = PlanarArm(
        [0.4, 0.4, 0.4], [1.0, 2.0, 1.0], gravity=9.81, limits=JointLimits(qdd_max=[3.0, 3.0, 3.0])
    )
    opts = PlannerOptions() if starts is None else PlannerOptions(starts=starts)
    return Scenario("B1", T, arm, PointToPointTask(q_start=Q0, goal=GOAL), opts)


class Baseline:
    """B1 the direct way: the paper's monomial coefficients in normalised time as variables
    (18), every condition an SLSQP constraint, the objective from a loop of ``mj_inverse``
    over the samples, gradients by SLSQP's own finite differences, the tip from MuJoCo's
    kinematics. Started from the same minimum-jerk guess as armplan's first start."""

    def __init__(self) -> None:
        arm = b1().arm
        self.model = inverse_model(arm)
        self.data = mujoco.MjData(self.model)
        self.tip = self.model.site("tip").id
        s = np.linspace(0, 1, N)
        p = np.arange(6)
        self.V0 = s[:, None] ** p
        self.V1 = np.where(p > 0, p * s[:, None] ** np.maximum(p - 1, 0), 0.0) / T
        self.V2 = np.where(p > 1, p * (p - 1) * s[:, None] ** np.maximum(p - 2, 0), 0.0) / T**2
        self.w = np.full(N, T / (N - 1))
        self.w[[0, -1]] /= 2
        qg = ik_branches(arm, GOAL, Q0, 1)[0]
        t, q = minimum_jerk(Q0, qg, T)
        self.x0 = np.linalg.lstsq((t[:, None] / T) ** p, q, rcond=None)[0].reshape(-1)

    def motion(self, x):
        C = x.reshape(6, 3)
        return self.V0 @ C, self.V1 @ C, self.V2 @ C

    def objective(self, x) -> float:
        q, qd, qdd = self.motion(x)
        m, d = self.model, self.data
        tau = np.empty_like(q)
        for i in range(N):
            d.qpos[:], d.qvel[:], d.qacc[:] = q[i], qd[i], qdd[i]
            mujoco.mj_inverse(m, d)
            tau[i] = d.qfrc_inverse
        return float(self.w @ np.sum((qd * tau) ** 2, axis=1))

    def equalities(self, x):
        q, qd, _ = self.motion(x)
        self.data.qpos[:] = q[-1]
        mujoco.mj_kinematics(self.model, self.data)
        tip = self.data.site_xpos[self.tip, :2]
        return np.concatenate([q[0] - Q0, qd[0], qd[-1], tip - GOAL])

    def inequalities(self, x):
        qdd = self.motion(x)[2].reshape(-1)
        return np.concatenate([3.0 - qdd, 3.0 + qdd])

    def solve(self):
        return minimize(
            self.objective,
            self.x0,
            method="SLSQP",
            constraints=[
                {"type": "eq", "fun": self.equalities},
                {"type": "ineq", "fun": self.inequalities},
            ],
            options={"maxiter": 500, "ftol": 1e-10},
        )


def median_wall(fn: Callable[[], object], repeats: int) -> tuple[float, object]:
    fn()  # warm-up (imports, caches)
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats (smoke test)")
    args = ap.parse_args()
    repeats = 5 if args.quick else 15
    rows = []
    for label, scenario in (
        ("armplan, default (4 starts)", b1()),
        ("armplan, 1 start", b1(starts=1)),
    ):
        t, r = median_wall(lambda s=scenario: plan(s), repeats)
        rows.append((label, t, r.iterations, r.objective, r.success))
    base = Baseline()
    tb, rb = median_wall(base.solve, max(5, repeats // 3))
    rows.append(("SLSQP + finite differences + mj_inverse", tb, rb.nit, rb.fun, rb.success))
    print(f"B1 (median of >= 5 runs each; optimum J* = {J_STAR} W^2 s)")
    print(
        f"{'solver':<42} {'time':>10} {'iterations':>10} {'J [W^2 s]':>12} "
        f"{'|J/J* - 1|':>11} {'speed-up':>9}"
    )
    for label, t, it, J, ok in rows:
        print(
            f"{label:<42} {t * 1e3:>8.2f} ms {it:>10d} {J:>12.7f} {abs(J / J_STAR - 1):>11.1e} "
            f"{tb / t:>8.1f}x{'' if ok else '  (not converged)'}"
        )


if __name__ == "__main__":
    main()
