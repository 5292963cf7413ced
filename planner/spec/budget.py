"""An estimate of a plan's working memory, made before any work, so that a scenario too big
for the machine is refused with the keys that make it big instead of failing hours later.

The dominant arrays are counted in float64 (8 bytes): the maps from the variables to the
motion at every node (3 M n nz), the dense constraint Jacobian the solver holds (rows x nz,
up to 8 M n rows: position, speed, acceleration and torque bounds on both sides, clearance),
the torque derivatives at the nodes (3 M n^2 + M n nz), and the dense re-check (about 10 D n
for the motion, torques and tip, plus D n O clearances), with M the samples, n the links, nz
<= K n the free coefficients and D the dense grid's points.
"""

from __future__ import annotations

from ..errors import ScenarioError
from ..ranges import MEMORY_BUDGET
from .options import PlannerOptions

__all__ = ["check_budget", "working_memory"]


def working_memory(n: int, opts: PlannerOptions, obstacles: int) -> int:
    """The estimated peak working memory [bytes] of planning for an arm of n links among
    ``obstacles`` obstacles with options ``opts``."""
    M = opts.samples
    K = opts.control_points if opts.basis == "bspline" else 6
    nz = K * n
    rows = 8 * M * n
    D = (opts.samples - 1) * opts.dense_factor + 1
    floats = (
        3 * M * n * nz + 2 * rows * nz + 3 * M * n * n + M * n * nz + 10 * D * n + D * n * obstacles
    )
    return 8 * floats


def check_budget(n: int, opts: PlannerOptions, obstacles: int) -> None:
    """Refuse a plan whose estimate exceeds :data:`~planner.ranges.MEMORY_BUDGET`."""
    need = working_memory(n, opts, obstacles)
    if need > MEMORY_BUDGET:
        size = f"planner.samples = {opts.samples}, {n} links"
        if opts.basis == "bspline":
            size += f", planner.control_points = {opts.control_points}"
        raise ScenarioError(
            f"the plan would need about {need / 2**20:.0f} MiB of working memory ({size}, "
            f"planner.dense_factor = {opts.dense_factor}); at most "
            f"{MEMORY_BUDGET / 2**20:.0f} MiB: use fewer samples, control points or links"
        )
