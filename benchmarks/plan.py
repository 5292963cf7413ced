"""Planning speed: benchmark B1 solved by armplan and, in the same run, by what a user without
armplan would write (SLSQP with finite-difference gradients and torques from MuJoCo's
``mj_inverse``) and by a plain SLSQP script with exact gradients from armplan's own dynamics
(``_exact_slsqp.py``); then the paper's obstacle case, and 3R and 6R arms among 1, 4 and 16
obstacles (solve time and constraint rows, to show how the cost grows with obstacles). BLAS
is held to one thread (threadpoolctl) for the whole run.

    python benchmarks/plan.py [--quick] [--skip-b1] [--skip-obstacles]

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
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _exact_slsqp import ExactSLSQP
from _timing import fmt_bytes, peak_memory

from planner import (
    JointLimits,
    PlanarArm,
    PlannerOptions,
    PointToPointTask,
    Scenario,
    load_scenario,
    plan,
    tip_position,
)
from planner.model.ik import ik_branches
from planner.motion.profiles import minimum_jerk
from planner.world.obstacles import ObstacleSet, make_obstacle
from validate import inverse_model

ROOT = Path(__file__).resolve().parent.parent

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


def cluttered(n: int, count: int) -> Scenario:
    """An n-link arm (reach 1.2 m, 2 cm radius) moving its tip across the workspace in 3 s
    among ``count`` square obstacles placed by a seeded random search: each 6-10 cm wide,
    clear of the start and goal configurations (by 10 cm), of the goal and of each other, at
    least one on the straight joint-space motion."""
    arm = PlanarArm(
        np.full(n, 1.2 / n),
        np.full(n, 4.0 / n),
        link_radius=0.02,
        limits=JointLimits(qdd_max=np.full(n, 15.0)),
    )
    q0 = np.r_[-0.6, np.full(n - 1, 1.6 / n)]
    q1 = np.r_[0.9, np.full(n - 1, 1.2 / n)]
    goal = tip_position(arm, q1)
    _, straight = minimum_jerk(q0, q1, 3.0, 41)
    rng = np.random.default_rng(100 * n + count)
    placed: list = []
    while len(placed) < count:
        if placed:
            c = rng.uniform(-1.0, 1.0, 2)
        else:  # the first sits on the straight motion
            c = tip_position(arm, straight[20]) * rng.uniform(0.6, 0.9)
        if not 0.35 < np.linalg.norm(c) < 1.05:
            continue
        w = rng.uniform(0.015, 0.025) if count > 4 else rng.uniform(0.03, 0.05)
        a = rng.uniform(0, np.pi / 2)
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        box = c + np.array([[-w, -w], [w, -w], [w, w], [-w, w]]) @ R.T
        o = make_obstacle(box, f"box{len(placed)}")
        trial = ObstacleSet([*placed, o])
        single = ObstacleSet([o])
        if (
            single.clearance(arm, q0).min() < 0.1
            or single.clearance(arm, q1).min() < 0.1
            or np.linalg.norm(c - goal) < 0.12
        ):
            continue
        if placed and min(np.linalg.norm(c - p.vertices.mean(axis=0)) for p in placed) < 0.15:
            continue
        placed = list(trial.obstacles)
    task = PointToPointTask(q_start=q0, goal=goal)
    opts = PlannerOptions(basis="bspline", control_points=8, margin=0.01)
    return Scenario(f"{n}R, {count} obstacles", 3.0, arm, task, opts, tuple(placed))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats (smoke test)")
    ap.add_argument("--skip-b1", action="store_true")
    ap.add_argument("--skip-obstacles", action="store_true")
    args = ap.parse_args()
    repeats = 5 if args.quick else 15
    with threadpool_limits(limits=1):
        if not args.skip_b1:
            b1_table(repeats)
        if not args.skip_obstacles:
            obstacle_table(repeats)


def b1_table(repeats: int) -> None:
    base = Baseline()
    exact = "SLSQP + exact gradients (armplan dynamics)"
    cases = [
        ("armplan, default (4 starts)", lambda: plan(b1())),
        ("armplan, 1 start", lambda: plan(b1(starts=1))),
        (exact, lambda: ExactSLSQP(b1(starts=1)).solve()),
        ("SLSQP + finite differences + mj_inverse", base.solve),
    ]
    rows = []
    for label, fn in cases:
        runs = repeats if label.startswith(("armplan", exact)) else max(5, repeats // 3)
        t, r = median_wall(fn, runs)
        it, J, ok = (
            (r.iterations, r.objective, r.success)
            if hasattr(r, "iterations")
            else (r.nit, r.fun, r.success)
        )
        rows.append((label, t, it, J, ok, peak_memory(fn)))
    tb = rows[-1][1]
    print(f"B1 (median of >= 5 runs each; optimum J* = {J_STAR} W^2 s)")
    print(
        f"{'solver':<42} {'time':>10} {'iterations':>10} {'J [W^2 s]':>12} "
        f"{'|J/J* - 1|':>11} {'speed-up':>9} {'peak memory':>12}"
    )
    for label, t, it, J, ok, mem in rows:
        print(
            f"{label:<42} {t * 1e3:>8.2f} ms {it:>10d} {J:>12.7f} "
            f"{abs(J / J_STAR - 1):>11.1e} {tb / t:>8.1f}x {fmt_bytes(mem):>12}"
            f"{'' if ok else '  (not converged)'}"
        )
    t_exact = next(r[1] for r in rows if r[0] == exact)
    print(
        f"armplan default vs the exact-gradient SLSQP script: {t_exact / rows[0][1]:.2f}x "
        f"({rows[0][1] * 1e3:.2f} ms against {t_exact * 1e3:.2f} ms; 1 start: "
        f"{t_exact / rows[1][1]:.2f}x)"
    )


def obstacle_table(repeats: int) -> None:
    cases = [
        (
            "paper obstacle case (3R, 1 box)",
            load_scenario(ROOT / "scenarios" / "paper_p2p_obstacles.toml"),
        )
    ]
    cases += [(cluttered(n, k).name, cluttered(n, k)) for n in (3, 6) for k in (1, 4, 16)]
    print()
    print(f"Obstacles (median of {max(5, repeats // 3)} runs)")
    print(
        f"{'case':<34} {'pieces':>6} {'time':>10} {'iterations':>10} {'rows':>6} "
        f"{'clearance rows':>14} {'refinements':>11} {'peak memory':>12} {'result':>8}"
    )
    for label, scenario in cases:
        t, r = median_wall(lambda s=scenario: plan(s), max(5, repeats // 3))
        clear = next((c for c in r.residuals if c.name == "clearance"), None)
        rows = r.counts["inequality rows"] + r.counts["equality rows"]
        crow = (r.nodes - 1) * scenario.arm.n if clear is not None else 0
        pieces = sum(len(o.pieces) for o in scenario.obstacles)
        mem = peak_memory(lambda s=scenario: plan(s))
        print(
            f"{label:<34} {pieces:>6} {t * 1e3:>8.1f} ms {r.iterations:>10d} {rows:>6d} "
            f"{crow:>14d} {r.refinements:>11d} {fmt_bytes(mem):>12} "
            f"{'ok' if r.success else 'FAILED':>8}"
        )


if __name__ == "__main__":
    main()
