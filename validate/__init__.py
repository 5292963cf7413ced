"""armplan's validation: MuJoCo models of planned arms and scenes (:mod:`.mjcf`,
:mod:`.model`, :mod:`.scene`), replay of trajectories under inverse dynamics and forward
simulation (:mod:`.inverse`, :mod:`.forward`), contact and distance scans
(:mod:`.contacts`), the checks and their report (:mod:`.replay`, :mod:`.report`), Rerun
recordings (:mod:`.recording`), and one scenario planned, validated and recorded
(:mod:`.run`). After the planner in the data flow: it imports the planner, never the other
way round."""

# First: it sets MUJOCO_GL before mujoco is imported.
from . import offscreen  # noqa: F401

# isort: split
from . import mujoco_log  # noqa: F401  (keeps MuJoCo's log file and warnings quiet)
from .contacts import MujocoContact, contact_scan, geom_distances
from .forward import Simulation, simulate, simulation_model
from .inverse import MujocoDerivatives, MujocoInverse, mujoco_inverse_dynamics
from .loading import load_scenario, parse_scenario
from .mjcf import arm_mjcf, geom_radius
from .mjcf_arm import MjcfChain, read_arm, read_chain
from .model import arm_spec, inverse_model
from .recording import record
from .render import PlaneCamera, Rendering, render_replay
from .replay import validate
from .report import DEFAULT_TOLERANCES, ValidationReport, write_report
from .run import RunResult, run_scenario
from .scene import Scene, prism_mesh, scene_mjcf

__all__ = [
    "DEFAULT_TOLERANCES",
    "MjcfChain",
    "MujocoContact",
    "MujocoDerivatives",
    "MujocoInverse",
    "PlaneCamera",
    "Rendering",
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
    "load_scenario",
    "mujoco_inverse_dynamics",
    "parse_scenario",
    "prism_mesh",
    "read_arm",
    "read_chain",
    "record",
    "render_replay",
    "run_scenario",
    "scene_mjcf",
    "simulate",
    "simulation_model",
    "validate",
    "write_report",
]
