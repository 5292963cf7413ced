"""Inverse dynamics computed by MuJoCo, for checking the planner's analytic dynamics."""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from planner import PlanarArm

from .model import inverse_model

__all__ = ["MujocoDerivatives", "MujocoInverse", "mujoco_inverse_dynamics"]

Array = NDArray[np.float64]


class MujocoDerivatives(NamedTuple):
    """``mjd_inverseFD`` results in the usual Jacobian layout (row = torque component).

    Attributes:
        dtau_dq: (N, n, n) [N m/rad]. dtau_dqd: (N, n, n) [N m s/rad].
        mass: (N, n, n) ``d tau / d qdd`` [kg m^2].
    """

    dtau_dq: Array
    dtau_dqd: Array
    mass: Array


class MujocoInverse:
    """``mj_inverse`` over batches of states on one compiled model.

    Args:
        model: a model whose generalised coordinates are the arm's joint angles, for
            example :func:`validate.model.inverse_model` or ``models/arm3r.xml``. Contacts
            are disabled on it here (they would add contact forces to ``qfrc_inverse``).
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        if model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise ValueError(
                "mj_inverse needs a model with the Euler (or implicit) integrator, not RK4"
            )
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        self.model = model
        self.data = mujoco.MjData(model)

    @classmethod
    def of_arm(cls, arm: PlanarArm) -> MujocoInverse:
        return cls(inverse_model(arm))

    def _states(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> tuple[Array, Array, Array]:
        nv = self.model.nv
        arrays = [np.asarray(x, dtype=float).reshape(-1, nv) for x in (q, qd, qdd)]
        if not arrays[0].shape == arrays[1].shape == arrays[2].shape:
            raise ValueError("q, qd and qdd must have the same shape (N, n)")
        return arrays[0], arrays[1], arrays[2]

    def torques(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
        """(N, n) ``qfrc_inverse`` [N m] at each state, one ``mj_inverse`` call per row."""
        Q, V, A = self._states(q, qd, qdd)
        m, d = self.model, self.data
        out = np.empty_like(Q)
        for i in range(len(Q)):
            d.qpos[:] = Q[i]
            d.qvel[:] = V[i]
            d.qacc[:] = A[i]
            mujoco.mj_inverse(m, d)
            out[i] = d.qfrc_inverse
        return out

    def derivatives(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, eps: float = 1e-7
    ) -> MujocoDerivatives:
        """Derivatives of ``qfrc_inverse`` by ``mjd_inverseFD`` (MuJoCo's forward
        differences of step ``eps``), transposed to Jacobian layout. Their truncation error
        grows linearly with ``eps``; about 1e-7 balances it against round-off."""
        Q, V, A = self._states(q, qd, qdd)
        m, d = self.model, self.data
        nv = m.nv
        out = np.empty((3, len(Q), nv, nv))
        bufs = [np.zeros((nv, nv)) for _ in range(3)]
        for i in range(len(Q)):
            d.qpos[:] = Q[i]
            d.qvel[:] = V[i]
            d.qacc[:] = A[i]
            mujoco.mjd_inverseFD(
                m, d, eps, False, bufs[0], bufs[1], bufs[2], None, None, None, None
            )
            for k in range(3):
                out[k, i] = bufs[k].T
        return MujocoDerivatives(out[0], out[1], out[2])


def mujoco_inverse_dynamics(arm: PlanarArm, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
    """(N, n) MuJoCo's joint torques [N m] for a batch of states of ``arm``, replayed
    through ``mj_inverse`` with contacts disabled."""
    return MujocoInverse.of_arm(arm).torques(q, qd, qdd)
