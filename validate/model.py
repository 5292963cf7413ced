"""Compiled MuJoCo models of an arm: the MJCF text of :mod:`validate.mjcf` loaded into an
``MjSpec``, adjusted for its purpose, and compiled."""

from __future__ import annotations

import mujoco

from planner import PlanarArm

from .mjcf import arm_mjcf

__all__ = ["arm_spec", "inverse_model"]


def arm_spec(arm: PlanarArm, **mjcf_options: object) -> mujoco.MjSpec:
    """The ``MjSpec`` of ``arm`` (keyword options as for :func:`validate.mjcf.arm_mjcf`)."""
    return mujoco.MjSpec.from_string(arm_mjcf(arm, **mjcf_options))  # type: ignore[arg-type]


def inverse_model(arm: PlanarArm) -> mujoco.MjModel:
    """The model used to replay states through ``mj_inverse``: Euler integrator (RK4 would
    change what ``mj_inverse`` reports) and contacts disabled, so ``qfrc_inverse`` is
    ``M qacc + bias`` and nothing else."""
    spec = arm_spec(arm)
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    return spec.compile()
