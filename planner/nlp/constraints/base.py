"""The constraint interface.

A constraint is a block of rows, each either an equality (``g = 0``) or an inequality
(``g >= 0``). It gives its values and their exact Jacobian with respect to the solver's
variables z at an :class:`~planner.nlp.evaluation.Evaluation`; the problem stacks the blocks
for the solver.
Values are *scaled*: a row's physical value is ``value * scale`` in ``unit`` (for example
rad/s^2 of margin to an acceleration limit, divided by that limit), so every row is O(1).

Linear equalities in the coefficients (start state, rest, joint goal) are a separate kind,
:class:`LinearEquality`: the problem eliminates them exactly (a null-space parameterisation)
instead of handing them to the solver.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ..evaluation import Evaluation
from ..layout import Layout, VariableMap

__all__ = ["Constraint", "LinearEquality", "RowInfo", "Violation"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RowInfo:
    """Where each row of a block applies, for reports: the node index (-1: none), the joint
    (0-based, -1: none) and the physical size of one scaled unit."""

    node: NDArray[np.int64]
    joint: NDArray[np.int64]
    scale: Array


@dataclass(frozen=True)
class Violation:
    """The worst row of a constraint block, in physical units (0 when satisfied)."""

    name: str
    amount: float
    unit: str
    time: float | None
    joint: int | None
    scaled: float
    per: str = "joint"

    def describe(self) -> str:
        where = []
        if self.joint is not None:
            where.append(f"{self.per} {self.joint + 1}")
        if self.time is not None:
            where.append(f"t = {self.time:.4g} s")
        at = f" ({', '.join(where)})" if where else ""
        return f"{self.name} violated by {self.amount:.3g} {self.unit}{at}"


class Constraint(ABC):
    """A block of constraint rows with exact Jacobians."""

    name: str
    kind: Literal["eq", "ineq"]
    unit: str
    linear: bool = False
    #: what a row's index in RowInfo.joint counts: joints, or links for clearance rows
    per: str = "joint"

    def bind(self, maps: VariableMap) -> None:
        """Called once the variable maps exist; linear blocks precompute here."""
        self._maps = maps

    @property
    @abstractmethod
    def rows(self) -> RowInfo:
        """Row metadata; its length is the number of rows."""

    @abstractmethod
    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        """(values (R,), Jacobian (R, nz)), scaled."""

    def violation(self, values: Array, times: Array) -> Violation:
        """The worst violation among scaled ``values`` at node ``times``."""
        info = self.rows
        bad = np.abs(values) if self.kind == "eq" else np.maximum(-values, 0.0)
        bad = np.where(np.isnan(values), np.inf, bad)
        if len(bad) == 0:
            return Violation(self.name, 0.0, self.unit, None, None, 0.0)
        r = int(np.argmax(bad))
        node, joint = int(info.node[r]), int(info.joint[r])
        return Violation(
            self.name,
            float(bad[r] * info.scale[r]),
            self.unit,
            float(times[node]) if node >= 0 else None,
            joint if joint >= 0 else None,
            float(bad[r]),
            self.per,
        )


class LinearConstraint(Constraint):
    """A block whose rows are affine in z: ``values = b + A z``. Subclasses give the physical
    rows through the maps in :meth:`affine`; binding precomputes A and b."""

    linear = True

    @abstractmethod
    def affine(self, maps: VariableMap) -> tuple[Array, Array]:
        """(A (R, nz), b (R,)), scaled."""

    def bind(self, maps: VariableMap) -> None:
        super().bind(maps)
        # In rescaled variables (z_parent = transform z) the rows are A_parent transform:
        # computed once for the parent maps, then one product per rescaling.
        base = maps.parent or maps
        if getattr(self, "_base", None) is not base:
            self._A_base, self.b = self.affine(base)
            self._base = base
        self.A = self._A_base if maps.transform is None else self._A_base @ maps.transform

    def evaluate(self, point: Evaluation) -> tuple[Array, Array]:
        return self.b + self.A @ point.z, self.A


class LinearEquality(ABC):
    """Rows ``A x = b`` in the full variable vector x (coefficients, then path parameters),
    eliminated by the problem."""

    name: str
    unit: str

    @abstractmethod
    def system(self, layout: Layout) -> tuple[Array, Array]:
        """(A (R, nx), b (R,)) in physical units."""
