"""From a task and options to a :class:`~planner.problem.TrajectoryProblem`: the nodes, the
basis, the objective and every constraint the task implies."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from .arm import PlanarArm
from .basis import TrajectoryBasis
from .constraints.base import Constraint, LinearEquality
from .constraints.boundary import JointState, TipAngle, TipPosition
from .constraints.clearance import Clearance
from .constraints.limits import JointBounds, TorqueBounds
from .constraints.path import PathDeviation, PathHeading
from .objectives import make_objective, quadrature_weights
from .obstacles import ObstacleSet
from .options import PlannerOptions
from .problem import Layout, TrajectoryProblem
from .task import PointToPointTask, Task

__all__ = ["PATH_BUFFER", "build_problem", "make_basis", "node_times", "unwrap_goal_angle"]

#: Fraction of ``path_tolerance`` kept in reserve at the constraint nodes.
PATH_BUFFER = 1e-3

Array = NDArray[np.float64]


def make_basis(options: PlannerOptions, duration: float) -> TrajectoryBasis:
    if options.basis == "quintic":
        return TrajectoryBasis.quintic(duration)
    return TrajectoryBasis.bspline(duration, options.control_points)


def node_times(
    duration: float, samples: int, extra: Sequence[float] = ()
) -> tuple[Array, NDArray[np.int64]]:
    """(times (M,), sample_index (N,)): the N samples evenly spaced over [0, T] merged with
    the ``extra`` check times (duplicates dropped)."""
    t = np.linspace(0.0, duration, samples)
    extra_arr = np.asarray(sorted(set(float(e) for e in extra)), dtype=float)
    if len(extra_arr):
        extra_arr = extra_arr[
            np.min(np.abs(extra_arr[:, None] - t[None, :]), axis=1) > 1e-9 * duration
        ]
    times = np.concatenate([t, extra_arr])
    order = np.argsort(times, kind="stable")
    times = times[order]
    sample_index = np.flatnonzero(order < samples)
    return times, sample_index


def unwrap_goal_angle(goal_angle: float, reference: float) -> float:
    """The goal angle plus the whole number of turns that brings it nearest ``reference``
    [rad] (the tip angle at the start): the tip turns by less than half a turn more than it
    must."""
    return goal_angle + 2 * np.pi * round((reference - goal_angle) / (2 * np.pi))


def build_problem(
    arm: PlanarArm,
    task: Task,
    options: PlannerOptions,
    duration: float,
    extra_times: Sequence[float] = (),
    obstacles: ObstacleSet | None = None,
) -> TrajectoryProblem:
    """The NLP of ``task`` (see :mod:`planner.problem`); with ``obstacles`` (and
    ``options.avoid_obstacles``) a clearance block keeps every link away from them."""
    basis = make_basis(options, duration)
    times, sample_index = node_times(duration, options.samples, extra_times)
    M = len(times)
    T = duration
    n = arm.n
    layout = Layout(basis, n, times, sample_index)
    weights = np.zeros(M)
    weights[sample_index] = quadrature_weights(times[sample_index], options.quadrature)

    zero = np.zeros(n)
    eqs: list[LinearEquality] = []
    cons: list[Constraint] = []
    if task.q_start is not None:
        eqs.append(JointState("start.q", 0.0, 0, task.q_start))
    eqs.append(JointState("start.qd", 0.0, 1, zero))
    eqs.append(JointState("end.qd", T, 1, zero))
    if options.rest_acceleration:
        eqs.append(JointState("start.qdd", 0.0, 2, zero))
        eqs.append(JointState("end.qdd", T, 2, zero))

    if isinstance(task, PointToPointTask):
        if task.q_goal is not None:
            eqs.append(JointState("goal.q", T, 0, task.q_goal))
        elif n == 1:
            # One link has one way to put its tip on the goal; two tip equations for one
            # angle would make SLSQP's equality system singular.
            d = task.goal - arm.base  # type: ignore[operator]
            angle = unwrap_goal_angle(float(np.arctan2(d[1], d[0])), float(task.q_start[0]))
            eqs.append(JointState("goal.tip", T, 0, np.array([angle])))
        else:
            cons.append(TipPosition("goal.tip", arm, task.goal, M - 1))  # type: ignore[arg-type]
            if task.goal_angle is not None:
                ref = float(np.sum(task.q_start))
                eqs.append(TipAngle(unwrap_goal_angle(task.goal_angle, ref), T))
    else:
        path = task.path
        cons.append(TipPosition("path.end", arm, path.end, M - 1))
        if task.q_start is None:
            cons.append(TipPosition("path.start", arm, path.start, 0))
        # A little inside the tolerance at the nodes, so the motion between them (checked on
        # the dense grid) can stay within the tolerance itself.
        cons.append(PathDeviation(path, options.path_tolerance * (1 - PATH_BUFFER), M))
        cons.append(PathHeading(path, M))

    lim = arm.limits
    if lim.q_min is not None or lim.q_max is not None:
        cons.append(JointBounds("limits.q", 0, lim.q_min, lim.q_max, n, M))
    if lim.qd_max is not None:
        cons.append(JointBounds("limits.qd", 1, -lim.qd_max, lim.qd_max, n, M))
    if lim.qdd_max is not None:
        cons.append(JointBounds("limits.qdd", 2, -lim.qdd_max, lim.qdd_max, n, M))
    if lim.tau_max is not None and np.any(np.isfinite(lim.tau_max)):
        cons.append(TorqueBounds(lim.tau_max, n, M))
    if obstacles is not None and len(obstacles) and options.avoid_obstacles:
        cons.append(Clearance(arm, obstacles, options.margin, M))
    # Blocks without rows (every bound infinite) are dropped.
    cons = [c for c in cons if len(c.rows.node)]
    objective = make_objective(options.objective, options.energy_smoothing)
    return TrajectoryProblem(arm, layout, objective, weights, eqs, cons)
