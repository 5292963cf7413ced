"""armplan's validation: MuJoCo models of planned arms and scenes, replay of trajectories
under inverse dynamics and forward simulation, contact and distance scans, the validation
report, and Rerun recordings. It imports the planner; the planner never imports it."""

from .contacts import MujocoContact, contact_scan, geom_distances
from .forward import Simulation, simulate, simulation_model
from .inverse import MujocoDerivatives, MujocoInverse, mujoco_inverse_dynamics
from .mjcf import arm_mjcf, geom_radius
from .model import arm_spec, inverse_model
from .pipeline import RunResult, run_scenario, write_report
from .recording import record
from .scene import Scene, prism_mesh, scene_mjcf
from .validation import DEFAULT_TOLERANCES, ValidationReport, validate

__all__ = [
    "DEFAULT_TOLERANCES",
    "MujocoContact",
    "MujocoDerivatives",
    "MujocoInverse",
    "RunResult",
    "Scene",
    "Simulation",
    "ValidationReport",
    "arm_mjcf",
    "arm_spec",
    "contact_scan",
    "geom_distances",
    "geom_radius",
    "inverse_model",
    "mujoco_inverse_dynamics",
    "prism_mesh",
    "record",
    "run_scenario",
    "scene_mjcf",
    "simulate",
    "simulation_model",
    "validate",
    "write_report",
]
