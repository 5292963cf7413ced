"""armplan's planner: planar arm models, analytic Lagrange dynamics, trajectory bases,
objectives and constraints with exact derivatives, and power-optimal planning by SQP.

One call for scripts: ``plan(load_scenario(path))``. The data flow runs through the
subpackages in order: :mod:`.spec` (what to plan) -> :mod:`.nlp` (the optimisation problem,
built on :mod:`.model`, :mod:`.motion` and :mod:`.world`) -> :mod:`.solve` (guesses,
backends, re-checks) -> a :class:`Trajectory`. The planner never imports MuJoCo or Rerun."""

from importlib import import_module
from typing import TYPE_CHECKING, Any

from .version import __version__ as __version__

if TYPE_CHECKING:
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
    from .spec.loader import ArmReader, load_scenario, parse_scenario
    from .spec.options import PlannerOptions
    from .spec.scenario import Scenario
    from .spec.task import PathTask, PointToPointTask
    from .world.paths import ArcPath, LinePath, PolylinePath, TipPath

    Path = TipPath


#: Where each public name lives; a name is imported on first use, so ``import planner`` (and
#: ``from planner import ArmplanError``) stays light and a command loads only what it needs.
_LAZY = {
    "ArcPath": ".world.paths",
    "ArmError": ".errors",
    "ArmReader": ".spec.loader",
    "ArmplanError": ".errors",
    "Check": ".check",
    "DynamicsDerivatives": ".model.dynamics",
    "DynamicsEvaluation": ".model.dynamics",
    "JointLimits": ".model.arm",
    "LinePath": ".world.paths",
    "PathTask": ".spec.task",
    "PlanError": ".errors",
    "PlanResult": ".solve.result",
    "PlanarArm": ".model.arm",
    "PlannerOptions": ".spec.options",
    "PointToPointTask": ".spec.task",
    "PolylinePath": ".world.paths",
    "Scenario": ".spec.scenario",
    "ScenarioError": ".errors",
    "StartReport": ".solve.result",
    "TipPath": ".world.paths",
    "Trajectory": ".motion.trajectory",
    "TrajectoryBasis": ".motion.basis",
    "TrajectoryFileError": ".errors",
    "absolute_angles": ".model.kinematics",
    "christoffel": ".model.dynamics",
    "com_positions": ".model.kinematics",
    "coriolis_centrifugal": ".model.dynamics",
    "gravity_torque": ".model.dynamics",
    "initial_guesses": ".solve.guesses",
    "inverse_dynamics": ".model.dynamics",
    "inverse_dynamics_derivatives": ".model.dynamics",
    "joint_positions": ".model.kinematics",
    "kinetic_energy": ".model.dynamics",
    "load_scenario": ".spec.loader",
    "load_trajectory": ".motion.trajectory_file",
    "mass_matrix": ".model.dynamics",
    "paper_arm": ".model.arm",
    "parse_scenario": ".spec.loader",
    "plan": ".solve.plan",
    "point_jacobians": ".model.kinematics",
    "potential_energy": ".model.dynamics",
    "tip_angle": ".model.kinematics",
    "tip_jacobian": ".model.kinematics",
    "tip_jacobian_dot": ".model.kinematics",
    "tip_position": ".model.kinematics",
    "velocity_pairs": ".model.dynamics",
    "Path": ".world.paths",
}

__all__ = [
    "ArcPath",
    "ArmError",
    "ArmReader",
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


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'planner' has no attribute {name!r}")
    value = getattr(import_module(module, __name__), "TipPath" if name == "Path" else name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
