"""armplan's validation: MuJoCo models of planned arms and scenes, replay of trajectories
under inverse dynamics, and checks against the planner."""

from .inverse import MujocoDerivatives, MujocoInverse, mujoco_inverse_dynamics
from .mjcf import arm_mjcf, geom_radius
from .model import arm_spec, inverse_model

__all__ = [
    "MujocoDerivatives",
    "MujocoInverse",
    "arm_mjcf",
    "arm_spec",
    "geom_radius",
    "inverse_model",
    "mujoco_inverse_dynamics",
]
