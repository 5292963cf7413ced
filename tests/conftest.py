"""pytest configuration: the hypothesis profile every test uses."""

from __future__ import annotations

from hypothesis import HealthCheck, settings

settings.register_profile(
    "armplan",
    deadline=None,
    max_examples=40,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.load_profile("armplan")
