"""Scenario files whose arm may come from MJCF (``[arm] mjcf``): the planner's loader with
:func:`validate.mjcf_arm.read_arm` as its reader."""

from __future__ import annotations

import os

import planner
from planner import Scenario

from .mjcf_arm import read_arm

__all__ = ["load_scenario", "parse_scenario"]


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """:func:`planner.load_scenario` reading ``arm.mjcf`` files (relative to the scenario)."""
    return planner.load_scenario(path, arm_reader=read_arm)


def parse_scenario(text: str, name: str = "scenario", source_path: str = "") -> Scenario:
    """:func:`planner.parse_scenario` reading ``arm.mjcf`` files (relative to
    ``source_path``'s folder)."""
    return planner.parse_scenario(text, name=name, source_path=source_path, arm_reader=read_arm)
