"""Forward kinematics of a :class:`~planner.arm.PlanarArm`, vectorised over configurations.

Every function takes joint angles ``q`` of shape ``(..., n)`` [rad] (a single configuration
or any batch, typically ``(N, n)``) and returns arrays with the same leading shape. Positions
are in the world frame [m]; ``u(phi) = (cos phi, sin phi)`` is the direction of a link at
absolute angle ``phi``, ``u'(phi) = (-sin phi, cos phi)`` its derivative.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ArmError
from .arm import PlanarArm

__all__ = [
    "absolute_angles",
    "com_positions",
    "joint_positions",
    "point_jacobians",
    "tip_angle",
    "tip_from_trig",
    "tip_jacobian",
    "tip_jacobian_dot",
    "tip_position",
    "tip_position_and_jacobian",
]

Array = NDArray[np.float64]


def joint_array(arm: PlanarArm, x: ArrayLike, name: str = "q") -> Array:
    """``x`` as a float array whose last axis has the arm's n entries."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0 or a.shape[-1] != arm.n:
        raise ArmError(
            f"{name} must have shape (..., {arm.n}) for this {arm.n}-joint arm, got shape {a.shape}"
        )
    return a


def absolute_angles(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., n) absolute link angles ``phi_i = q_1 + ... + q_i`` [rad]."""
    return np.cumsum(joint_array(arm, q), axis=-1)


def joint_positions(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., n + 1, 2) positions of joint 1 (the base), ..., joint n and the tip [m]."""
    phi = absolute_angles(arm, q)
    steps = arm.lengths[:, None] * _unit(phi)
    start = np.broadcast_to(arm.base, (*phi.shape[:-1], 1, 2))
    return np.concatenate([start, arm.base + np.cumsum(steps, axis=-2)], axis=-2)


def com_positions(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., n, 2) centre of mass of each link [m]."""
    phi = absolute_angles(arm, q)
    p = joint_positions(arm, q)
    return p[..., :-1, :] + arm.com_distances[:, None] * _unit(phi)


def tip_position(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., 2) tip position [m]."""
    phi = absolute_angles(arm, q)
    return arm.base + np.stack([np.cos(phi) @ arm.lengths, np.sin(phi) @ arm.lengths], axis=-1)


def tip_position_and_jacobian(arm: PlanarArm, q: ArrayLike) -> tuple[Array, Array]:
    """(tip (..., 2) [m], its Jacobian (..., 2, n) [m/rad]) sharing one set of sines and
    cosines."""
    phi = absolute_angles(arm, q)
    return tip_from_trig(arm, np.cos(phi), np.sin(phi))


def tip_from_trig(arm: PlanarArm, c: Array, s: Array) -> tuple[Array, Array]:
    """(tip (..., 2), Jacobian (..., 2, n)) from the cosines and sines of the absolute link
    angles, (..., n) each (for callers that have them already)."""
    lc, ls = c * arm.lengths, s * arm.lengths
    S = lower_ones(arm.n)
    tip = arm.base + np.stack([lc.sum(axis=-1), ls.sum(axis=-1)], axis=-1)
    return tip, np.stack([-ls @ S, lc @ S], axis=-2)


def tip_angle(arm: PlanarArm, q: ArrayLike) -> Array:
    """(...) absolute angle of the last link [rad] (not wrapped)."""
    return np.sum(joint_array(arm, q), axis=-1)


def tip_jacobian(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., 2, n) Jacobian of the tip position: ``J[:, a] = sum_{k >= a} l_k u'(phi_k)``
    [m/rad]."""
    phi = absolute_angles(arm, q)
    return tip_from_trig(arm, np.cos(phi), np.sin(phi))[1]


def tip_jacobian_dot(arm: PlanarArm, q: ArrayLike, qd: ArrayLike) -> Array:
    """(..., 2, n) time derivative of :func:`tip_jacobian` along joint velocities ``qd``
    [rad/s]: ``Jdot[:, a] = -sum_{k >= a} l_k u(phi_k) phidot_k`` [m/(rad s)]."""
    phi = absolute_angles(arm, q)
    omega = np.cumsum(joint_array(arm, qd, "qd"), axis=-1)
    term = -(arm.lengths * omega)[..., None, :] * np.stack([np.cos(phi), np.sin(phi)], axis=-2)
    return np.cumsum(term[..., ::-1], axis=-1)[..., ::-1]


def point_jacobians(arm: PlanarArm, q: ArrayLike) -> Array:
    """(..., n + 1, 2, n) Jacobians of every joint position and the tip
    (the points of :func:`joint_positions`) with respect to q [m/rad].

    Point i (0 = base) depends on joints a <= i: ``dp_i/dq_a = sum_{a <= k <= i} l_k
    u'(phi_k)`` for a <= i, zero otherwise.
    """
    phi = absolute_angles(arm, q)
    n = arm.n
    du = arm.lengths * np.stack([-np.sin(phi), np.cos(phi)], axis=-2)  # (..., 2, n)
    # Ez[..., :, i] = sum of l_k u'(phi_k) over the links k < i (0-based), i = 0..n.
    Ez = np.concatenate([np.zeros((*du.shape[:-1], 1)), np.cumsum(du, axis=-1)], axis=-1)
    # Point i moves with joint a (both 0-based) through links a..i-1: Ez[i] - Ez[a], a < i.
    out = Ez.swapaxes(-1, -2)[..., :, :, None] - Ez[..., None, :, :n]
    mask = np.arange(n)[None, :] < np.arange(n + 1)[:, None]
    return out * mask[:, None, :]


@lru_cache(maxsize=64)
def lower_ones(n: int) -> Array:
    """S, (n, n) lower-triangular ones, read-only: ``phi = q @ S'`` (absolute angles) and
    ``x @ S`` sums x over k >= a (a reverse cumulative sum)."""
    S = np.tril(np.ones((n, n)))
    S.flags.writeable = False
    return S


def _unit(phi: Array) -> Array:
    """(..., n, 2) unit vectors u(phi) of the links."""
    return np.stack([np.cos(phi), np.sin(phi)], axis=-1)
