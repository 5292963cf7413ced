"""pytest configuration: the hypothesis profile every test uses, and MuJoCo's OpenGL
backend chosen (validate.offscreen) before any test module imports mujoco."""

from __future__ import annotations

from hypothesis import HealthCheck, settings

import validate.offscreen  # noqa: F401

settings.register_profile(
    "armplan",
    deadline=None,
    max_examples=40,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.load_profile("armplan")
