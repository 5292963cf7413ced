"""The trajectory NLP: variables, their maps to joint motion, and the callables SLSQP needs.

Variables. x holds the basis coefficients C (K, n), row-major. The linear equalities (start
state, rest, joint goal) are eliminated exactly: ``x = x_p + Z z`` with x_p their
minimum-norm solution and Z a basis of their null space, so SLSQP works on z and those
equalities hold to round-off whatever it does.

Nodes. The objective is integrated over the N samples; constraints hold at every node: the
samples plus any check points added where a denser grid found a violation between samples.

Maps. Joint motion at the nodes is affine in z: ``q = q_p + Gq z`` (and likewise qd, qdd),
with ``Gq = (B0 (x) I_n) Z`` computed once. A :class:`Point` evaluates everything at
one z and caches it, so the objective, the constraints and all their Jacobians at the same z
share one dynamics evaluation.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from .arm import PlanarArm
from .basis import TrajectoryBasis
from .constraints.base import Constraint, LinearEquality, Violation
from .dynamics import DynamicsEvaluation
from .kinematics import tip_from_trig, tip_jacobian, tip_position, tip_position_and_jacobian
from .objectives import Objective, ObjectiveValue
from .paths import Path

__all__ = ["Layout", "Maps", "Point", "TrajectoryProblem"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Layout:
    """Where each variable lives in x, and the nodes.

    Attributes:
        basis: the trajectory basis.
        n: joints.
        times: (M,) node times [s], increasing; the samples are among them.
        sample_index: (N,) index of each sample in ``times``.
    """

    basis: TrajectoryBasis
    n: int
    times: Array
    sample_index: NDArray[np.int64]

    @property
    def K(self) -> int:
        return self.basis.K

    @property
    def M(self) -> int:
        return len(self.times)

    @property
    def n_coefficients(self) -> int:
        return self.K * self.n

    @property
    def nx(self) -> int:
        return self.n_coefficients

    def coefficient_index(self, k: int | slice, j: int) -> NDArray[np.int64]:
        """Indices in x of coefficient(s) k of joint j."""
        return np.arange(self.K)[k] * self.n + j


class Maps:
    """The affine maps from z to x and to the motion at the nodes (see module docstring).

    Args:
        layout: variables and nodes.
        x_p: (nx,) a particular solution of the eliminated equalities.
        Z: (nx, nz) a basis of their null space: ``x = x_p + Z z``.
    """

    def __init__(
        self,
        layout: Layout,
        x_p: Array,
        Z: Array,
        parent: Maps | None = None,
        T: Array | None = None,
    ) -> None:
        self.layout = layout
        self.x_p, self.Z = x_p, Z
        #: For reparameterised maps, the maps they came from and T with z_parent = T z.
        self.parent, self.T = parent, T
        self.Z_pinv = np.linalg.pinv(Z) if Z.size else np.zeros((Z.shape[1], Z.shape[0]))
        nz = Z.shape[1]
        self.nz = nz
        K, n, M = layout.K, layout.n, layout.M
        nc = layout.n_coefficients
        B = layout.basis.matrices(layout.times)
        Zc = Z[:nc].reshape(K, n * nz)
        Cp = x_p[:nc].reshape(K, n)
        self.G3 = np.stack([(Bk @ Zc).reshape(M, n, nz) for Bk in B])  # (3, M, n, nz)
        self.p3 = np.stack([Bk @ Cp for Bk in B])  # (3, M, n)
        self.G3_flat = self.G3.reshape(3 * M * n, nz)

    @classmethod
    def eliminating(
        cls, layout: Layout, equalities: Sequence[LinearEquality]
    ) -> tuple[Maps, Array, Array]:
        """Maps whose Z is an orthonormal null-space basis of the stacked equalities
        ``A x = b`` and x_p their minimum-norm solution; also returns (A, b)."""
        nx = layout.nx
        if equalities:
            systems = [e.system(layout) for e in equalities]
            A = np.vstack([s[0] for s in systems])
            b = np.concatenate([s[1] for s in systems])
        else:
            A, b = np.zeros((0, nx)), np.zeros(0)
        if len(A):
            U, S, Vt = np.linalg.svd(A)
            rank = int(np.sum(S[0] * 1e-12 < S)) if len(S) else 0
            x_p = Vt[:rank].T @ ((U[:, :rank].T @ b) / S[:rank])
            Z = Vt[rank:].T.copy()
        else:
            x_p, Z = np.zeros(nx), np.eye(nx)
        return cls(layout, x_p, Z), A, b

    def reparameterised(self, T: Array) -> Maps:
        """The same maps in new variables y with ``z = T y`` (T square, invertible)."""
        return Maps(self.layout, self.x_p, self.Z @ T, parent=self, T=T)

    @property
    def Gq(self) -> Array:
        return self.G3[0]

    @property
    def Gqd(self) -> Array:
        return self.G3[1]

    @property
    def Gqdd(self) -> Array:
        return self.G3[2]

    @property
    def q_p(self) -> Array:
        return self.p3[0]

    @property
    def qd_p(self) -> Array:
        return self.p3[1]

    @property
    def qdd_p(self) -> Array:
        return self.p3[2]

    def x(self, z: Array) -> Array:
        return self.x_p + self.Z @ z

    def z_of(self, x: Array) -> Array:
        """The z whose x is nearest to ``x`` (its projection onto the equalities)."""
        return self.Z_pinv @ (np.asarray(x, dtype=float) - self.x_p)


class Point:
    """Everything at one z, each piece computed on first use and shared."""

    def __init__(self, problem: TrajectoryProblem, z: Array) -> None:
        self.problem = problem
        self.z = z
        maps = problem.maps
        q3 = maps.p3 + (maps.G3_flat @ z).reshape(maps.p3.shape)
        self.q, self.qd, self.qdd = q3[0], q3[1], q3[2]

    @cached_property
    def x(self) -> Array:
        return self.problem.maps.x(self.z)

    @cached_property
    def coefficients(self) -> Array:
        lay = self.problem.layout
        return self.x.reshape(lay.K, lay.n)

    @cached_property
    def dyn(self) -> DynamicsEvaluation:
        return DynamicsEvaluation(self.problem.arm, self.q, self.qd, self.qdd)

    @cached_property
    def dtau_dz(self) -> Array:
        """(M, n, nz) torque Jacobian with respect to z."""
        d = self.dyn.derivatives
        G = self.problem.maps.G3
        return d.dtau_dq @ G[0] + d.dtau_dqd @ G[1] + d.mass @ G[2]

    @cached_property
    def tip(self) -> Array:
        """(M, 2) tip positions [m]."""
        return tip_position(self.problem.arm, self.q)

    @cached_property
    def tip_jac(self) -> Array:
        """(M, 2, n) tip Jacobians [m/rad]."""
        return tip_jacobian(self.problem.arm, self.q)

    def path_nearest(self, path: Path) -> tuple[Array, Array, Array]:
        """:meth:`Path.nearest` of the tip at every node (shared by the path blocks)."""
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
            arm = self.problem.arm
            if "dyn" in self.__dict__:
                cache[m] = tip_from_trig(arm, self.dyn.c[m], self.dyn.s[m])
            else:
                cache[m] = tip_position_and_jacobian(arm, self.q[m])
        return cache[m]

    @cached_property
    def objective(self) -> tuple[float, Array]:
        """(J [objective units], dJ/dz)."""
        prob = self.problem
        ov: ObjectiveValue = prob.objective.evaluate(self.dyn, self.qd, prob.weights)
        G = prob.maps.G3_flat
        k = ov.g_q.size
        return ov.value, (
            ov.g_q.reshape(-1) @ G[:k]
            + ov.g_qd.reshape(-1) @ G[k : 2 * k]
            + ov.g_qdd.reshape(-1) @ G[2 * k :]
        )

    def gauss_newton(self) -> Array:
        """(nz, nz) Gauss-Newton Hessian of the objective at this point (see
        :meth:`Objective.curvature`), positive semi-definite."""
        prob = self.problem
        of, c = prob.objective.curvature(self.qd, self.dyn.tau, prob.weights)
        dX = self.dtau_dz
        if of == "power":
            dX = self.dyn.tau[..., None] * prob.maps.Gqd + self.qd[..., None] * dX
        R = (np.sqrt(c)[..., None] * dX).reshape(-1, prob.maps.nz)
        return R.T @ R

    def block(self, kind: str) -> tuple[Array, Array]:
        """Stacked scaled values and Jacobian of every constraint of ``kind``: the
        nonlinear blocks first, then the linear ones (one precomputed affine map)."""
        prob = self.problem
        A, b = prob.linear_block(kind)
        blocks = [c.evaluate(self) for c in prob.constraints if c.kind == kind and not c.linear]
        if not blocks:
            return b + A @ self.z, A
        if not len(b):
            if len(blocks) == 1:
                return blocks[0]
            return np.concatenate([v for v, _ in blocks]), np.vstack([j for _, j in blocks])
        return (
            np.concatenate([*(v for v, _ in blocks), b + A @ self.z]),
            np.vstack([*(j for _, j in blocks), A]),
        )

    @cached_property
    def eq(self) -> tuple[Array, Array]:
        return self.block("eq")

    @cached_property
    def ineq(self) -> tuple[Array, Array]:
        return self.block("ineq")


class TrajectoryProblem:
    """The NLP over z. Callables for SLSQP: :meth:`fun` (objective and gradient, scaled by
    ``objective_scale``), :meth:`eq_fun`/:meth:`eq_jac` and :meth:`ineq_fun`/
    :meth:`ineq_jac`.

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
        self.objective = objective
        self.weights = np.asarray(weights, dtype=float)
        self.equalities = tuple(equalities)
        maps, self.A_eq, self.b_eq = Maps.eliminating(layout, self.equalities)
        # Order of the rows SLSQP sees: per kind, nonlinear blocks then linear blocks.
        self.constraints = tuple(
            [c for c in constraints if not c.linear] + [c for c in constraints if c.linear]
        )
        self.use_maps(maps)
        self.objective_scale = 1.0
        self.evaluations = 0

    @property
    def nz(self) -> int:
        return self.maps.nz

    def use_maps(self, maps: Maps) -> None:
        """Switch to new variable maps (for example a preconditioned z): rebinds every
        constraint and forgets the cached point."""
        self.maps = maps
        self._last: Point | None = None
        self._last_key = b""
        for c in self.constraints:
            c.bind(maps)
        self._linear = {}
        for kind in ("eq", "ineq"):
            lin = [c for c in self.constraints if c.kind == kind and c.linear]
            A = np.vstack([c.A for c in lin]) if lin else np.zeros((0, maps.nz))
            b = np.concatenate([c.b for c in lin]) if lin else np.zeros(0)
            self._linear[kind] = (np.asfortranarray(A), b)

    def linear_block(self, kind: str) -> tuple[Array, Array]:
        """(A, b) of the stacked linear blocks of ``kind``."""
        return self._linear[kind]

    def point(self, z: Array) -> Point:
        key = np.asarray(z, dtype=float).tobytes()
        if self._last is not None and self._last_key == key:
            return self._last
        # SLSQP updates its iterate in place: keep a copy.
        self._last = Point(self, np.array(z, dtype=float))
        self._last_key = key
        self.evaluations += 1
        return self._last

    def fun(self, z: Array) -> tuple[float, Array]:
        J, g = self.point(z).objective
        return J / self.objective_scale, g / self.objective_scale

    def eq_fun(self, z: Array) -> Array:
        return self.point(z).eq[0]

    def eq_jac(self, z: Array) -> Array:
        return self.point(z).eq[1]

    def ineq_fun(self, z: Array) -> Array:
        return self.point(z).ineq[0]

    def ineq_jac(self, z: Array) -> Array:
        return self.point(z).ineq[1]

    def counts(self) -> dict[str, int]:
        """Variables and constraint rows by kind."""
        return {
            "variables": self.layout.nx,
            "free variables": self.nz,
            "eliminated equalities": len(self.b_eq),
            "equality rows": sum(len(c.rows.node) for c in self.constraints if c.kind == "eq"),
            "inequality rows": sum(len(c.rows.node) for c in self.constraints if c.kind == "ineq"),
        }

    def violations(self, point: Point) -> list[Violation]:
        """The worst violation of every block (physical units), eliminated ones included."""
        out = []
        x = point.x
        for e in self.equalities:
            A, b = e.system(self.layout)
            worst = float(np.max(np.abs(A @ x - b), initial=0.0))
            out.append(Violation(e.name, worst, e.unit, None, None, worst))
        for c in self.constraints:
            values, _ = c.evaluate(point)
            out.append(c.violation(values, self.layout.times))
        return out
