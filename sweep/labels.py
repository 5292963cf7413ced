"""How scenario keys read on plots and in summaries: units, and short value text."""

from __future__ import annotations

import math
import re
from typing import Any

__all__ = ["axis_label", "fmt_value", "slug", "unit_of"]

#: The unit of each scenario key, by its last table name (scenarios/README.md).
_UNITS = {
    "duration": "s",
    "lengths": "m",
    "masses": "kg",
    "com_fractions": "",
    "inertias": "kg m^2",
    "link_radius": "m",
    "gravity": "m/s^2",
    "base": "m",
    "q_start": "rad",
    "q_goal": "rad",
    "goal": "m",
    "goal_angle": "rad",
    "q_min": "rad",
    "q_max": "rad",
    "qd_max": "rad/s",
    "qdd_max": "rad/s^2",
    "tau_max": "N m",
    "margin": "m",
    "path_tolerance": "m",
    "radius": "m",
    "center": "m",
    "start_angle": "rad",
    "end_angle": "rad",
    "vertices": "m",
}


def unit_of(key: str) -> str:
    """The unit of a dotted key (``arm.lengths[0]`` -> ``m``), or ``""``."""
    names = re.findall(r"[A-Za-z_][A-Za-z0-9_]*", key)
    return _UNITS.get(names[-1], "") if names else ""


def axis_label(key: str) -> str:
    """``arm.lengths[0] [m]``."""
    u = unit_of(key)
    return f"{key} [{u}]" if u else key


def fmt_value(v: Any) -> str:
    """Short text of a key's value: 4 significant digits for floats."""
    if isinstance(v, float):
        return f"{v:.4g}" if math.isfinite(v) else str(v)
    if isinstance(v, list):
        return "[" + ", ".join(fmt_value(x) for x in v) + "]"
    return str(v)


def slug(key: str) -> str:
    """A file-name part for a key: ``arm.lengths[0]`` -> ``arm_lengths_0``."""
    return re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9]+", "_", key)).strip("_")
