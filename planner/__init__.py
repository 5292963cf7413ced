"""armplan's planner: planar arm models, analytic Lagrange dynamics, trajectory bases,
objectives and constraints with exact derivatives, and power-optimal planning by SQP.

One call for scripts: ``plan(load_scenario(path))``. The data flow runs through the
subpackages in order: :mod:`.spec` (what to plan) -> :mod:`.nlp` (the optimisation problem,
built on :mod:`.model`, :mod:`.motion` and :mod:`.world`) -> :mod:`.solve` (guesses,
backends, re-checks) -> a :class:`Trajectory`. The planner never imports MuJoCo or Rerun."""

from .check import Check
from .errors import ArmError, ArmplanError, PlanError, ScenarioError, TrajectoryFileError
from .model.arm import JointLimits, PlanarArm, paper_arm
from .model.dynamics import (
    DynamicsDerivatives,
    DynamicsEvaluation,
    christoffel,
    coriolis_centrifugal,
    gravity_torque,
    inverse_dynamics,
    inverse_dynamics_derivatives,
    kinetic_energy,
    mass_matrix,
    potential_energy,
    velocity_pairs,
)
from .model.kinematics import (
    absolute_angles,
    com_positions,
    joint_positions,
    point_jacobians,
    tip_angle,
    tip_jacobian,
    tip_jacobian_dot,
    tip_position,
)
from .motion.basis import TrajectoryBasis
from .motion.trajectory import Trajectory
from .motion.trajectory_file import load_trajectory
from .solve.guesses import initial_guesses
from .solve.plan import plan
from .solve.result import PlanResult, StartReport
from .spec.loader import load_scenario, parse_scenario
from .spec.options import PlannerOptions
from .spec.scenario import Scenario
from .spec.task import PathTask, PointToPointTask
from .world.paths import ArcPath, LinePath, PolylinePath, TipPath

#: The tip path base class under its earlier name.
Path = TipPath

__all__ = [
    "ArcPath",
    "ArmError",
    "ArmplanError",
    "Check",
    "DynamicsDerivatives",
    "DynamicsEvaluation",
    "JointLimits",
    "LinePath",
    "Path",
    "PathTask",
    "PlanError",
    "PlanResult",
    "PlanarArm",
    "PlannerOptions",
    "PointToPointTask",
    "PolylinePath",
    "Scenario",
    "ScenarioError",
    "StartReport",
    "TipPath",
    "Trajectory",
    "TrajectoryBasis",
    "TrajectoryFileError",
    "absolute_angles",
    "christoffel",
    "com_positions",
    "coriolis_centrifugal",
    "gravity_torque",
    "initial_guesses",
    "inverse_dynamics",
    "inverse_dynamics_derivatives",
    "joint_positions",
    "kinetic_energy",
    "load_scenario",
    "load_trajectory",
    "mass_matrix",
    "paper_arm",
    "parse_scenario",
    "plan",
    "point_jacobians",
    "potential_energy",
    "tip_angle",
    "tip_jacobian",
    "tip_jacobian_dot",
    "tip_position",
    "velocity_pairs",
]
