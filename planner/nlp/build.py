"""From a task and options to a :class:`~.problem.TrajectoryProblem`: the nodes, the basis,
the objective and every constraint the task implies."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..model.arm import PlanarArm
from ..motion.basis import TrajectoryBasis
from ..spec.options import PlannerOptions
from ..spec.task import PathTask, PointToPointTask, Task, unwrap_goal_angle
from ..world.obstacles import ObstacleSet
from ..world.paths import PolylinePath
from .constraints.base import Constraint, LinearEquality
from .constraints.boundary import JointState, TipAngle, TipPosition
from .constraints.clearance import Clearance
from .constraints.corridor import (
    SegmentCorridor,
    SegmentHeading,
    corner_nodes,
    default_corner_times,
)
from .constraints.limits import JointBounds, TorqueBounds
from .constraints.path import PathDeviation, PathHeading
from .layout import Layout
from .objectives import make_objective, quadrature_weights
from .problem import TrajectoryProblem

__all__ = ["PATH_BUFFER", "build_problem", "make_basis", "node_times"]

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


def build_problem(
    arm: PlanarArm,
    task: Task,
    options: PlannerOptions,
    duration: float,
    extra_times: Sequence[float] = (),
    obstacles: ObstacleSet | None = None,
    corner_times: Sequence[float] | None = None,
) -> TrajectoryProblem:
    """The NLP of ``task`` (see :mod:`.layout`) on the samples plus ``extra_times`` [s]; with
    ``obstacles`` (and ``options.avoid_obstacles``) a clearance block keeps every link away
    from them. A polyline path's corners are passed at the samples nearest ``corner_times``
    [s] (default: in proportion to the arc length, :mod:`.constraints.corridor`)."""
    basis = make_basis(options, duration)
    times, sample_index = node_times(duration, options.samples, extra_times)
    M = len(times)
    layout = Layout(basis, arm.n, times, sample_index)
    weights = np.zeros(M)
    weights[sample_index] = quadrature_weights(times[sample_index], options.quadrature)
    eqs = _start_and_rest(arm, task, options, duration)
    cons: list[Constraint] = []
    if isinstance(task, PointToPointTask):
        _goal(arm, task, duration, M, eqs, cons)
    else:
        _path(arm, task, options, times, sample_index, corner_times, cons)
    cons += _limits(arm, M)
    if obstacles is not None and len(obstacles) and options.avoid_obstacles:
        cons.append(Clearance(arm, obstacles, options.margin, M))
    # Blocks without rows (every bound infinite) are dropped.
    cons = [c for c in cons if len(c.rows.node)]
    objective = make_objective(options.objective, options.energy_smoothing)
    return TrajectoryProblem(arm, layout, objective, weights, eqs, cons)


def _start_and_rest(
    arm: PlanarArm, task: Task, options: PlannerOptions, T: float
) -> list[LinearEquality]:
    """The start configuration (when given), at rest at both ends (and without acceleration
    there, if asked)."""
    zero = np.zeros(arm.n)
    eqs: list[LinearEquality] = []
    if task.q_start is not None:
        eqs.append(JointState("start.q", 0.0, 0, task.q_start))
    eqs.append(JointState("start.qd", 0.0, 1, zero))
    eqs.append(JointState("end.qd", T, 1, zero))
    if options.rest_acceleration:
        eqs.append(JointState("start.qdd", 0.0, 2, zero))
        eqs.append(JointState("end.qdd", T, 2, zero))
    return eqs


def _goal(
    arm: PlanarArm,
    task: PointToPointTask,
    T: float,
    M: int,
    eqs: list[LinearEquality],
    cons: list[Constraint],
) -> None:
    """The point-to-point goal: joint angles (eliminated), or the tip at the last node (the
    paper's eq. 7) with an optional tip angle."""
    if task.q_goal is not None:
        eqs.append(JointState("goal.q", T, 0, task.q_goal))
    elif arm.n == 1:
        # One link has one way to put its tip on the goal; two tip equations for one
        # angle would make the solver's equality system singular.
        d = task.goal - arm.base  # type: ignore[operator]
        angle = unwrap_goal_angle(float(np.arctan2(d[1], d[0])), float(task.q_start[0]))
        eqs.append(JointState("goal.tip", T, 0, np.array([angle])))
    else:
        cons.append(TipPosition("goal.tip", arm, task.goal, M - 1))  # type: ignore[arg-type]
        target = task.goal_angle_target()
        if target is not None:
            eqs.append(TipAngle(target, T))


def _path(
    arm: PlanarArm,
    task: PathTask,
    options: PlannerOptions,
    times: Array,
    sample_index: NDArray[np.int64],
    corner_times: Sequence[float] | None,
    cons: list[Constraint],
) -> None:
    """The path's end (and start, when the start configuration is free), the corridor and
    forward motion along the path at every node: a polyline's nodes each on one segment and
    its corners passed at samples (:mod:`.constraints.corridor`), an arc's nodes held to the
    nearest point of the arc (:mod:`.constraints.path`)."""
    path, M = task.path, len(times)
    cons.append(TipPosition("path.end", arm, path.end, M - 1))
    if task.q_start is None:
        cons.append(TipPosition("path.start", arm, path.start, 0))
    # A little inside the tolerance at the nodes, so the motion between them (checked on
    # the dense grid) can stay within the tolerance itself.
    tol = options.path_tolerance * (1 - PATH_BUFFER)
    if isinstance(path, PolylinePath):
        T = float(times[-1])
        at = default_corner_times(path, T) if corner_times is None else np.asarray(corner_times)
        # Corners are passed at samples, so every refinement keeps the same assignment.
        corners = sample_index[corner_nodes(path, times[sample_index], at)]
        cons.append(SegmentCorridor(path, tol, corners, M))
        cons.append(SegmentHeading(path, corners, M))
    else:
        cons.append(PathDeviation(path, tol, M))
        cons.append(PathHeading(path, M))


def _limits(arm: PlanarArm, M: int) -> list[Constraint]:
    """Joint position, speed, acceleration and torque limits at every node."""
    n, lim = arm.n, arm.limits
    out: list[Constraint] = []
    if lim.q_min is not None or lim.q_max is not None:
        out.append(JointBounds("limits.q", 0, lim.q_min, lim.q_max, n, M))
    if lim.qd_max is not None:
        out.append(JointBounds("limits.qd", 1, -lim.qd_max, lim.qd_max, n, M))
    if lim.qdd_max is not None:
        out.append(JointBounds("limits.qdd", 2, -lim.qdd_max, lim.qdd_max, n, M))
    if lim.tau_max is not None and np.any(np.isfinite(lim.tau_max)):
        out.append(TorqueBounds(lim.tau_max, n, M))
    return out
