"""armplan's planner: planar arm models, analytic Lagrange dynamics, and (in later modules)
power-optimal trajectory planning. It never imports MuJoCo or Rerun."""

from .arm import JointLimits, PlanarArm, paper_arm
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

__all__ = [
    "ArmError",
    "ArmplanError",
    "DynamicsDerivatives",
    "DynamicsEvaluation",
    "JointLimits",
    "PlanError",
    "PlanarArm",
    "ScenarioError",
    "TrajectoryFileError",
    "absolute_angles",
    "christoffel",
    "com_positions",
    "coriolis_centrifugal",
    "gravity_torque",
    "inverse_dynamics",
    "inverse_dynamics_derivatives",
    "joint_positions",
    "kinetic_energy",
    "mass_matrix",
    "paper_arm",
    "point_jacobians",
    "potential_energy",
    "tip_angle",
    "tip_jacobian",
    "tip_jacobian_dot",
    "tip_position",
    "velocity_pairs",
]
