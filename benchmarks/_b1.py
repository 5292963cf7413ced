"""Benchmark B1 as scenario text, for the scripts that judge plans from their TOML.

The 3R arm with l = (0.4, 0.4, 0.4) m, m = (1, 2, 1) kg, COM at mid-link, uniform-rod
inertias, g = 9.81 m/s^2; T = 2 s; quintic basis; q_start = (-0.5, 1.0, 0.8) rad, at rest
at both ends (qdd free); tip goal (0.5, 0.6) m; |qdd_i| <= 3 rad/s^2; power objective on
101 samples. Its optimum is J* = 5.31958 W^2 s (published to six digits). The same problem
as ``plan.py``'s ``b1()``.
"""

from __future__ import annotations

import planner

J_STAR = 5.31958  # [W^2 s]

B1_TOML = """\
name = "B1"
duration = 2.0

[arm]
lengths = [0.4, 0.4, 0.4]
masses = [1.0, 2.0, 1.0]
gravity = 9.81

[arm.limits]
qdd_max = [3.0, 3.0, 3.0]

[task]
type = "point_to_point"
q_start = [-0.5, 1.0, 0.8]
goal = [0.5, 0.6]

[planner]
objective = "power"
basis = "quintic"
samples = 101
"""


def b1_text(starts: int | None = None) -> str:
    """B1's TOML, with ``starts`` set in ``[planner]`` when given."""
    return B1_TOML if starts is None else B1_TOML + f"starts = {starts}\n"


def b1_scenario(starts: int | None = None) -> planner.Scenario:
    return planner.parse_scenario(b1_text(starts), name="B1")
