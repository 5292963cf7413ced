"""armplan's planner: planar arm models, analytic Lagrange dynamics, trajectory bases,
objectives and constraints with exact derivatives, and power-optimal planning by SQP.

One call for scripts: ``plan(load_scenario(path))``. The planner never imports MuJoCo or
Rerun."""

from .arm import JointLimits, PlanarArm, paper_arm
from .basis import TrajectoryBasis
from .checks import Check
from .dynamics import (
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
from .errors import ArmError, ArmplanError, PlanError, ScenarioError, TrajectoryFileError
from .kinematics import (
    absolute_angles,
    com_positions,
    joint_positions,
    point_jacobians,
    tip_angle,
    tip_jacobian,
    tip_jacobian_dot,
    tip_position,
)
from .options import PlannerOptions
from .paths import ArcPath, LinePath, Path, PolylinePath
from .planning import initial_guesses, plan
from .result import PlanResult, StartReport
from .scenario import load_scenario, parse_scenario
from .scenario_model import Scenario
from .task import PathTask, PointToPointTask
from .trajectory import Trajectory, load_trajectory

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
