"""Objectives: integrals over the motion of a function of joint speeds and torques, by
quadrature on the samples, with exact gradients.

Each objective maps the per-sample joint power ``P = qd * tau`` (N, n) [W] or the torque
itself to a cost density, integrated with quadrature weights ``w`` (N,) [s]:

* ``power``  -- ``J = sum_s w_s sum_i P_si^2`` [W^2 s], the paper's eq. 6;
* ``energy`` -- ``J = sum_s w_s sum_i (sqrt(P_si^2 + e^2) - e)`` [J], a smooth |P|;
* ``torque`` -- ``J = sum_s w_s sum_i tau_si^2`` [N^2 m^2 s].

:meth:`Objective.evaluate` returns the value and its gradient with respect to q, qd and qdd
at every sample, through the dynamics' vector-Jacobian product (no derivative tensors).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..model.dynamics import DynamicsEvaluation

__all__ = [
    "EnergyObjective",
    "Objective",
    "ObjectiveValue",
    "PowerObjective",
    "TorqueObjective",
    "make_objective",
    "quadrature_weights",
]

Array = NDArray[np.float64]


class ObjectiveValue(NamedTuple):
    """J and dJ/dq, dJ/dqd, dJ/dqdd at every sample, each (N, n)."""

    value: float
    g_q: Array
    g_qd: Array
    g_qdd: Array


def quadrature_weights(times: Array, rule: str = "trapezoid") -> Array:
    """(N,) weights [s] of the composite trapezoid or Simpson rule on sample times [s]
    (Simpson: equally spaced, N odd)."""
    t = np.asarray(times, dtype=float)
    h = np.diff(t)
    if rule == "trapezoid":
        w = np.zeros_like(t)
        w[:-1] += h / 2
        w[1:] += h / 2
        return w
    if rule == "simpson":
        if len(t) % 2 == 0 or not np.allclose(h, h[0], rtol=1e-12, atol=0):
            raise ValueError("Simpson's rule needs an odd number of equally spaced samples")
        w = np.full(len(t), 2.0)
        w[1::2] = 4.0
        w[0] = w[-1] = 1.0
        return w * h[0] / 3
    raise ValueError(f"unknown quadrature rule {rule!r}")


class Objective(ABC):
    """An integral cost over the samples."""

    name: str
    unit: str

    @abstractmethod
    def evaluate(self, dyn: DynamicsEvaluation, qd: Array, weights: Array) -> ObjectiveValue:
        """J and its gradients, given the dynamics at the samples, qd (N, n) [rad/s] and the
        quadrature weights (N,) [s] (zero where a node is not a sample)."""

    @abstractmethod
    def density(self, qd: Array, tau: Array) -> Array:
        """(N,) the integrand at each sample, summed over joints (for plots and checks)."""

    @abstractmethod
    def curvature(self, qd: Array, tau: Array, weights: Array) -> tuple[str, Array]:
        """A Gauss-Newton model of the objective: ``(of, c)`` with c (N, n) such that
        ``J ~ sum c * X^2 / 2`` locally, X being the joint power (``of = "power"``) or the
        torque (``of = "torque"``). Used only to precondition the solver's variables."""


class PowerObjective(Objective):
    name = "power"
    unit = "W^2 s"

    def evaluate(self, dyn: DynamicsEvaluation, qd: Array, weights: Array) -> ObjectiveValue:
        tau = dyn.tau
        P = qd * tau
        wP = weights[:, None] * P
        value = float(np.sum(wP * P))
        dP = 2.0 * wP  # dJ/dP
        g_q, g_qd, g_qdd = dyn.vjp(dP * qd)
        return ObjectiveValue(value, g_q, g_qd + dP * tau, g_qdd)

    def density(self, qd: Array, tau: Array) -> Array:
        return np.sum((qd * tau) ** 2, axis=-1)

    def curvature(self, qd: Array, tau: Array, weights: Array) -> tuple[str, Array]:
        return "power", np.broadcast_to(2.0 * weights[:, None], qd.shape)


class EnergyObjective(Objective):
    name = "energy"
    unit = "J"

    def __init__(self, smoothing: float) -> None:
        if not smoothing > 0:
            raise ValueError("energy smoothing must be > 0")
        self.smoothing = float(smoothing)

    def evaluate(self, dyn: DynamicsEvaluation, qd: Array, weights: Array) -> ObjectiveValue:
        tau = dyn.tau
        P = qd * tau
        e = self.smoothing
        root = np.sqrt(P * P + e * e)
        value = float(np.sum(weights[:, None] * (root - e)))
        dP = weights[:, None] * P / root
        g_q, g_qd, g_qdd = dyn.vjp(dP * qd)
        return ObjectiveValue(value, g_q, g_qd + dP * tau, g_qdd)

    def density(self, qd: Array, tau: Array) -> Array:
        P = qd * tau
        return np.sum(np.sqrt(P * P + self.smoothing**2) - self.smoothing, axis=-1)

    def curvature(self, qd: Array, tau: Array, weights: Array) -> tuple[str, Array]:
        # |P| ~ P^2 / (2 |P0|) + const near P0 (iteratively reweighted least squares).
        P = qd * tau
        return "power", weights[:, None] / np.sqrt(P * P + self.smoothing**2)


class TorqueObjective(Objective):
    name = "torque"
    unit = "N^2 m^2 s"

    def evaluate(self, dyn: DynamicsEvaluation, qd: Array, weights: Array) -> ObjectiveValue:
        tau = dyn.tau
        wt = weights[:, None] * tau
        value = float(np.sum(wt * tau))
        g_q, g_qd, g_qdd = dyn.vjp(2.0 * wt)
        return ObjectiveValue(value, g_q, g_qd, g_qdd)

    def density(self, qd: Array, tau: Array) -> Array:
        return np.sum(tau * tau, axis=-1)

    def curvature(self, qd: Array, tau: Array, weights: Array) -> tuple[str, Array]:
        return "torque", np.broadcast_to(2.0 * weights[:, None], qd.shape)


def make_objective(name: str, energy_smoothing: float = 1e-3) -> Objective:
    """The objective called ``name`` (``power``, ``energy`` or ``torque``)."""
    if name == "power":
        return PowerObjective()
    if name == "energy":
        return EnergyObjective(energy_smoothing)
    if name == "torque":
        return TorqueObjective()
    raise ValueError(f"unknown objective {name!r}; known: power, energy, torque")
