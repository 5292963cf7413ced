"""armplan's design sweeps: many plans of one base scenario with keys varied, on a local
process pool or a Ray cluster, into one Parquet table with plots.

One call for notebooks: ``table = sweep.run_sweep("sweeps/paper_link_split.toml")``. The
sweep layer sits above the planner and validation: it only calls
:func:`validate.parse_scenario` (the planner's loader, reading MJCF arms too), :func:`planner.plan`
and :func:`validate.validate`.
"""

from .errors import SweepError
from .points import Point, generate_points
from .run import SweepInterrupted, SweepOutcome, run, run_sweep
from .spec import Axis, Derived, SweepSpec, load_sweep, parse_sweep

__all__ = [
    "Axis",
    "Derived",
    "Point",
    "SweepError",
    "SweepInterrupted",
    "SweepOutcome",
    "SweepSpec",
    "generate_points",
    "load_sweep",
    "parse_sweep",
    "run",
    "run_sweep",
]
