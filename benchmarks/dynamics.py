"""Inverse dynamics: the planner's vectorised analytic torques (and exact derivatives)
against Python loops of MuJoCo's ``mj_inverse`` and ``mjd_inverseFD`` on the same states.

    python benchmarks/dynamics.py [--quick]

Prints, for n = 3 and n = 10 and batches of 101 and 10,000 states, the median time per
batch, and the speed-up of the planner over the ``mj_inverse`` loop.
"""

from __future__ import annotations

import argparse
import sys
from functools import partial
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import fmt_bytes, fmt_time, median_time, peak_memory

from planner import PlanarArm, inverse_dynamics, inverse_dynamics_derivatives
from validate import MujocoInverse


def arm_of(n: int) -> PlanarArm:
    rng = np.random.default_rng(n)
    return PlanarArm(rng.uniform(0.2, 0.5, n), rng.uniform(0.5, 2.0, n))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer repeats (smoke test)")
    args = p.parse_args()
    repeats = 3 if args.quick else 7
    print(
        f"{'n':>3} {'N':>6} | {'planner tau':>11} | {'tau + derivs':>12} | "
        f"{'mj_inverse loop':>15} | {'mjd_inverseFD loop':>18} | {'tau speed-up':>12} | "
        f"{'derivs speed-up':>15} | {'derivs peak memory':>18}"
    )
    for n in (3, 10):
        arm = arm_of(n)
        inv = MujocoInverse.of_arm(arm)
        for N in (101, 10_000):
            rng = np.random.default_rng(N)
            q, qd, qdd = rng.uniform(-3, 3, (3, N, n))
            states = (q, qd, qdd)
            t_tau = median_time(partial(inverse_dynamics, arm, *states), repeats=repeats)
            t_der = median_time(
                partial(inverse_dynamics_derivatives, arm, *states), repeats=repeats
            )
            t_mj = median_time(partial(inv.torques, *states), repeats=repeats)
            t_fd = median_time(
                partial(inv.derivatives, *states),
                repeats=repeats,
                min_time=0.01 if N > 1000 else 0.05,
            )
            mem = peak_memory(partial(inverse_dynamics_derivatives, arm, *states))
            print(
                f"{n:>3} {N:>6} | {fmt_time(t_tau):>11} | {fmt_time(t_der):>12} | "
                f"{fmt_time(t_mj):>15} | {fmt_time(t_fd):>18} | {t_mj / t_tau:>11.1f}x | "
                f"{t_mj / t_der:>14.1f}x | {fmt_bytes(mem):>18}"
            )


if __name__ == "__main__":
    main()
