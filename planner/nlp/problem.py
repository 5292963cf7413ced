"""The trajectory NLP over z (see :mod:`.layout` for the variables): the objective, the
constraint blocks stacked by kind, and their exact Jacobians, all evaluated through one
shared :class:`~.evaluation.Evaluation` per point.

Row order, per kind: the nonlinear blocks first, then the linear ones (their stacked rows are
one precomputed affine map). The linear equalities of the task (start state, rest, joint
goal) are not rows: they are eliminated by the variable map.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..model.arm import PlanarArm
from .constraints.base import Constraint, LinearEquality, Violation
from .evaluation import Evaluation
from .layout import Layout, VariableMap
from .objectives import Objective, ObjectiveValue

__all__ = ["TrajectoryProblem"]

Array = NDArray[np.float64]


class TrajectoryProblem:
    """The NLP over z.

    The solver-facing callables are :meth:`objective` (J and its gradient, divided by
    ``objective_scale``), :meth:`equalities` and :meth:`inequalities` (scaled values and
    Jacobians, ``= 0`` and ``>= 0``).

    Args:
        arm: the arm.
        layout: variables and nodes.
        objective: the cost.
        weights: (M,) quadrature weights [s], zero at nodes that are not samples.
        equalities: linear equalities, eliminated.
        constraints: blocks handed to the solver.
    """

    def __init__(
        self,
        arm: PlanarArm,
        layout: Layout,
        objective: Objective,
        weights: Array,
        equalities: Sequence[LinearEquality],
        constraints: Sequence[Constraint],
    ) -> None:
        self.arm = arm
        self.layout = layout
        self.cost = objective
        self.weights = np.asarray(weights, dtype=float)
        self.linear_equalities = tuple(equalities)
        maps, self.A_eq, self.b_eq = VariableMap.eliminating(layout, self.linear_equalities)
        self.constraints = tuple(
            [c for c in constraints if not c.linear] + [c for c in constraints if c.linear]
        )
        self.use_maps(maps)
        self.objective_scale = 1.0
        self.evaluations = 0

    @property
    def nz(self) -> int:
        return self.maps.nz

    def use_maps(self, maps: VariableMap) -> None:
        """Switch to new variable maps (for example rescaled z): rebinds every constraint and
        forgets the cached point."""
        self.maps = maps
        self._last: Evaluation | None = None
        self._last_key = b""
        for c in self.constraints:
            c.bind(maps)
        self._linear = {}
        for kind in ("eq", "ineq"):
            lin = [c for c in self.constraints if c.kind == kind and c.linear]
            A = np.vstack([c.A for c in lin]) if lin else np.zeros((0, maps.nz))
            b = np.concatenate([c.b for c in lin]) if lin else np.zeros(0)
            self._linear[kind] = (np.asfortranarray(A), b)

    def evaluate(self, z: Array) -> Evaluation:
        """The evaluation at ``z`` (the last one is kept: the solver asks for values and
        Jacobians at the same point separately)."""
        key = np.asarray(z, dtype=float).tobytes()
        if self._last is not None and self._last_key == key:
            return self._last
        # Solvers update their iterate in place: keep a copy.
        self._last = Evaluation(self.arm, self.maps, np.array(z, dtype=float))
        self._last_key = key
        self.evaluations += 1
        return self._last

    # -- values at an evaluation --------------------------------------------------------

    def objective_at(self, ev: Evaluation) -> tuple[float, Array]:
        """(J [objective units], dJ/dz) at ``ev``, unscaled."""
        if "objective" not in ev.results:
            ov: ObjectiveValue = self.cost.evaluate(ev.dyn, ev.qd, self.weights)
            G = self.maps.jacobian_flat
            k = ov.g_q.size
            ev.results["objective"] = (
                ov.value,
                ov.g_q.reshape(-1) @ G[:k]
                + ov.g_qd.reshape(-1) @ G[k : 2 * k]
                + ov.g_qdd.reshape(-1) @ G[2 * k :],
            )
        return ev.results["objective"]

    def gauss_newton(self, ev: Evaluation) -> Array:
        """(nz, nz) Gauss-Newton Hessian of the unscaled objective at ``ev`` (see
        :meth:`Objective.curvature`), positive semi-definite."""
        of, c = self.cost.curvature(ev.qd, ev.dyn.tau, self.weights)
        dX = ev.dtau_dz
        if of == "power":
            dX = ev.dyn.tau[..., None] * self.maps.dqd_dz + ev.qd[..., None] * dX
        R = (np.sqrt(c)[..., None] * dX).reshape(-1, self.maps.nz)
        return R.T @ R

    def block(self, ev: Evaluation, kind: str) -> tuple[Array, Array]:
        """Stacked scaled values and Jacobian of every constraint of ``kind`` at ``ev``."""
        if kind not in ev.results:
            ev.results[kind] = self._stack(ev, kind)
        return ev.results[kind]

    def _stack(self, ev: Evaluation, kind: str) -> tuple[Array, Array]:
        A, b = self._linear[kind]
        blocks = [c.evaluate(ev) for c in self.constraints if c.kind == kind and not c.linear]
        if not blocks:
            return b + A @ ev.z, A
        if not len(b):
            if len(blocks) == 1:
                return blocks[0]
            return np.concatenate([v for v, _ in blocks]), np.vstack([j for _, j in blocks])
        return (
            np.concatenate([*(v for v, _ in blocks), b + A @ ev.z]),
            np.vstack([*(j for _, j in blocks), A]),
        )

    def scaled_violation(self, ev: Evaluation) -> float:
        """The largest scaled violation among the rows handed to the solver at ``ev``."""
        eq, ineq = self.block(ev, "eq")[0], self.block(ev, "ineq")[0]
        worst = max(float(np.max(np.abs(eq), initial=0.0)), float(np.max(-ineq, initial=0.0)))
        return worst if np.isfinite(worst) else np.inf

    def violations(self, ev: Evaluation) -> list[Violation]:
        """The worst violation of every block (physical units), eliminated ones included."""
        out = []
        x = ev.x
        for e in self.linear_equalities:
            A, b = e.system(self.layout)
            worst = float(np.max(np.abs(A @ x - b), initial=0.0))
            out.append(Violation(e.name, worst, e.unit, None, None, worst))
        for c in self.constraints:
            values, _ = c.evaluate(ev)
            out.append(c.violation(values, self.layout.times))
        return out

    # -- the solver's callables ----------------------------------------------------------

    def objective(self, z: Array) -> tuple[float, Array]:
        """(J, dJ/dz), both divided by ``objective_scale``."""
        J, g = self.objective_at(self.evaluate(z))
        return J / self.objective_scale, g / self.objective_scale

    def equalities(self, z: Array) -> tuple[Array, Array]:
        """(values (R_eq,), Jacobian (R_eq, nz)) of the rows that must be 0."""
        return self.block(self.evaluate(z), "eq")

    def inequalities(self, z: Array) -> tuple[Array, Array]:
        """(values (R_in,), Jacobian (R_in, nz)) of the rows that must be >= 0."""
        return self.block(self.evaluate(z), "ineq")

    def counts(self) -> dict[str, int]:
        """Variables and constraint rows by kind."""
        return {
            "variables": self.layout.nx,
            "free variables": self.nz,
            "eliminated equalities": len(self.b_eq),
            "equality rows": sum(len(c.rows.node) for c in self.constraints if c.kind == "eq"),
            "inequality rows": sum(len(c.rows.node) for c in self.constraints if c.kind == "ineq"),
        }
