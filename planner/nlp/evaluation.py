"""Everything the NLP needs at one point z, computed on first use and shared: the motion at the
nodes, the dynamics (torques, their vector-Jacobian products and derivative tensors), the
tip and its Jacobian, and the path's nearest points. The objective, the constraints and all
their Jacobians at the same z read these, so one dynamics evaluation serves them all."""

from __future__ import annotations

from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model.arm import PlanarArm
from ..model.dynamics import DynamicsEvaluation
from ..model.kinematics import (
    tip_from_trig,
    tip_jacobian,
    tip_position,
    tip_position_and_jacobian,
)
from ..world.paths import TipPath
from .layout import VariableMap

__all__ = ["Evaluation"]

Array = NDArray[np.float64]


class Evaluation:
    """The NLP at one z.

    Args:
        arm: the arm.
        maps: the variable maps z -> motion.
        z: (nz,) the point (kept as given: callers pass a copy).

    Attributes:
        q, qd, qdd: (M, n) the motion at the nodes [rad, rad/s, rad/s^2].
        results: what the problem computed at this z (objective, constraint blocks), kept
            so that values and Jacobians asked for separately are computed once.
    """

    def __init__(self, arm: PlanarArm, maps: VariableMap, z: Array) -> None:
        self.arm = arm
        self.maps = maps
        self.z = z
        q3 = maps.offset + (maps.jacobian_flat @ z).reshape(maps.offset.shape)
        self.q, self.qd, self.qdd = q3[0], q3[1], q3[2]
        self.results: dict[str, Any] = {}

    @cached_property
    def x(self) -> Array:
        """(nx,) the full variable vector."""
        return self.maps.x(self.z)

    @cached_property
    def coefficients(self) -> Array:
        """(K, n) the basis coefficients [rad]."""
        lay = self.maps.layout
        return self.x.reshape(lay.K, lay.n)

    @cached_property
    def dyn(self) -> DynamicsEvaluation:
        return DynamicsEvaluation(self.arm, self.q, self.qd, self.qdd)

    @cached_property
    def dtau_dz(self) -> Array:
        """(M, n, nz) torque Jacobian with respect to z [N m per unit z]."""
        d = self.dyn.derivatives
        G = self.maps.jacobian
        return d.dtau_dq @ G[0] + d.dtau_dqd @ G[1] + d.mass @ G[2]

    @cached_property
    def tip(self) -> Array:
        """(M, 2) tip positions [m]."""
        return tip_position(self.arm, self.q)

    @cached_property
    def tip_jac(self) -> Array:
        """(M, 2, n) tip Jacobians [m/rad]."""
        return tip_jacobian(self.arm, self.q)

    def path_nearest(self, path: TipPath) -> tuple[Array, Array, Array]:
        """:meth:`TipPath.nearest` of the tip at every node (shared by the path blocks)."""
        cache = self.__dict__.setdefault("_nearest", {})
        if id(path) not in cache:
            cache[id(path)] = path.nearest(self.tip)
        return cache[id(path)]

    def tip_at(self, m: int) -> tuple[Array, Array]:
        """(tip (2,), Jacobian (2, n)) at node m alone (no work at the other nodes); from
        the dynamics' sines and cosines when those exist already."""
        if "tip_jac" in self.__dict__:
            return self.tip[m], self.tip_jac[m]
        cache = self.__dict__.setdefault("_tip_nodes", {})
        if m not in cache:
            if "dyn" in self.__dict__:
                cache[m] = tip_from_trig(self.arm, self.dyn.c[m], self.dyn.s[m])
            else:
                cache[m] = tip_position_and_jacobian(self.arm, self.q[m])
        return cache[m]
