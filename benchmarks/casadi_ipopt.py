"""A CasADi + IPOPT baseline, written the way an optimal-control expert would: symbolic
dynamics, exact Hessians by automatic differentiation, the samples of q, qd and qdd as
variables tied linearly to the B-spline control points, and for paths a path parameter and
a scaled deviation per node. It is given armplan's between-sample guarantee: after each
IPOPT solve the motion is re-checked on the scenario's dense grid (by the independent judge,
``_judge.py``), nodes are added where a constraint fails between the nodes, and IPOPT solves
again from the last solution, for a few rounds.

    python benchmarks/casadi_ipopt.py [--cases b1,polyline_5r] [--scan 6] [--repeats 5]
        [--path-repeats 1] [--rounds 6] [--label NAME]

Needs the ``bench`` extra (``pip install -e '.[bench]'``: casadi 3.8 with IPOPT and MUMPS).

Formulation for a scenario with n joints, K control points C (K, n) and nodes t_m (the N
samples, then any check points added; objective on the samples only):

* variables C, and Q, Qd, Qdd (M, n) with ``Q = B0(t) C``, ``Qd = B1(t) C``,
  ``Qdd = B2(t) C`` as linear equalities (B from ``planner.TrajectoryBasis(...).matrices``);
* objective: the scenario's quadrature over the samples of ``sum_i (Qd_i tau_i)^2`` with
  tau from the closed-form Lagrange dynamics in CasADi SX (checked against
  ``planner.inverse_dynamics`` at random states to 1e-12 relative before any solve);
* rest at both ends and the start configuration as bounds, ``|Qdd| <= qdd_max`` (and any
  position or speed limit) as bounds, ``|tau| <= tau_max`` as constraints;
* point to point: ``tip(Q_M) = goal``;
* path (lines and polylines): each node m is assigned a segment of the path and has an arc
  length ``s_m`` within it, ``s`` non-decreasing over the nodes, ``s = 0`` at the start and
  ``L`` at the end, and ``tip(Q_m) = P(s_m) + tol' e_m`` with ``|e_m|^2 <= 1`` (``tol'`` is
  the corridor less 0.1%, the reserve armplan keeps at its nodes; ``e`` vanishes at the
  ends). The corner of a polyline is passed between the last sample on one segment and the
  first on the next: that sample index selects a local optimum. It starts from the IK guess's
  crossing; for paths every one of armplan's initial guesses is solved too, and ``--scan W``
  solves the best one's every crossing within W samples of its own (extending the range by
  3 samples at a time, up to 3 W, while the best certified crossing is near its edge).

Initial guess: armplan's first (``planner.initial_guesses``: minimum-jerk to the first IK
branch for B1, inverse kinematics tracked along the path for paths), fitted to the basis.

Timing (BLAS on one thread): ``build`` is setting up the symbolic problem and IPOPT,
``solve`` IPOPT itself, ``check`` the dense re-checks; all rounds included; median of
``--repeats`` runs. Writes ``benchmarks/results/casadi-<label>.json``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import shapely
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

try:
    import casadi as ca
except ImportError:  # pragma: no cover - the bench extra is not installed
    sys.exit("casadi_ipopt.py needs casadi: pip install -e '.[bench]'")

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _b1
import _judge

import planner

Array = NDArray[np.float64]
ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
#: Share of the corridor kept in reserve at the nodes (as armplan does).
PATH_BUFFER = 1e-3
#: Check points added on each side of a violation, in dense-grid steps (as armplan does).
AROUND = 5
#: IPOPT from the previous round's primal and dual point (refinement rounds).
WARM_OPTIONS = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-6,
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_bound_frac": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_frac": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
}
IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "print_time": 0,
    "ipopt.linear_solver": "mumps",
    "ipopt.tol": 1e-9,
    "ipopt.constr_viol_tol": 1e-10,
    "ipopt.max_iter": 3000,
    "ipopt.sb": "yes",
}


# -- dynamics ------------------------------------------------------------------------------


def lagrange_torque(arm: planner.PlanarArm) -> ca.Function:
    """tau(q, qd, qdd) [N m] of the planar n-link arm in CasADi SX, in closed form.

    With absolute angles phi = cumsum(q), the kinetic energy is
    ``1/2 sum_jk (W_jk cos(phi_j - phi_k) + delta_jk I_j) phid_j phid_k`` and the potential
    ``g sum_k w_k sin(phi_k)``, where ``w_k = m_k r_k + l_k sum_{i>k} m_i``,
    ``W_jk = l_j w_k`` (j < k) and ``W_jj = m_j r_j^2 + l_j^2 sum_{i>j} m_i``. Lagrange's
    equations in phi give
    ``Q_j = sum_k M_jk phidd_k + sum_k W_jk sin(phi_j - phi_k) phid_k^2 + g w_j cos(phi_j)``,
    and the joint torques are ``tau_i = sum_{j>=i} Q_j`` (phi = S q with S lower-triangular
    ones, so tau = S^T Q)."""
    n = arm.n
    lengths = np.asarray(arm.lengths)
    m = np.asarray(arm.masses)
    r = np.asarray(arm.com_fractions) * lengths
    inertia = np.asarray(arm.inertias)
    outboard = np.array([m[i + 1 :].sum() for i in range(n)])
    w = m * r + lengths * outboard
    W = np.empty((n, n))
    for j in range(n):
        for k in range(n):
            W[j, k] = (
                m[j] * r[j] ** 2 + lengths[j] ** 2 * outboard[j]
                if j == k
                else lengths[min(j, k)] * w[max(j, k)]
            )
    q, qd, qdd = (ca.SX.sym(name, n) for name in ("q", "qd", "qdd"))
    phi = ca.cumsum(q)
    phid = ca.cumsum(qd)
    phidd = ca.cumsum(qdd)
    Q = []
    for j in range(n):
        e = arm.gravity * w[j] * ca.cos(phi[j]) + inertia[j] * phidd[j]
        for k in range(n):
            e += W[j, k] * (
                ca.cos(phi[j] - phi[k]) * phidd[k] + ca.sin(phi[j] - phi[k]) * phid[k] ** 2
            )
        Q.append(e)
    tau = ca.vertcat(*[sum(Q[i:]) for i in range(n)])
    return ca.Function("tau", [q, qd, qdd], [tau])


def tip_expr(arm: planner.PlanarArm, q: ca.SX) -> ca.SX:
    phi = ca.cumsum(q)
    lengths = np.asarray(arm.lengths)
    x = arm.base[0] + sum(lengths[i] * ca.cos(phi[i]) for i in range(arm.n))
    y = arm.base[1] + sum(lengths[i] * ca.sin(phi[i]) for i in range(arm.n))
    return ca.vertcat(x, y)


def check_dynamics(arm: planner.PlanarArm, states: int = 500, seed: int = 0) -> float:
    """Largest ``|tau_casadi - tau_planner|_inf / |tau_planner|_inf`` over random states
    (q, qd, qdd uniform in [-2, 2]); raises when it exceeds 1e-12."""
    f = lagrange_torque(arm)
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-2.0, 2.0, (3, states, arm.n))
    ref = planner.inverse_dynamics(arm, q, qd, qdd)
    got = np.array(f.map(states)(q.T, qd.T, qdd.T)).T
    err = float(np.max(np.abs(got - ref).max(axis=1) / np.abs(ref).max(axis=1)))
    if not err <= 1e-12:
        raise SystemExit(f"CasADi dynamics disagree with planner.inverse_dynamics: {err:.3g}")
    return err


# -- the path ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Polyline:
    """Vertices (V, 2) [m] and their arc lengths (V,) [m]."""

    points: Array
    cum: Array

    @classmethod
    def of(cls, path: planner.Path) -> Polyline:
        if not isinstance(path, planner.PolylinePath):
            raise SystemExit("casadi_ipopt.py handles line and polyline paths only")
        pts = np.asarray(path.points, dtype=float)
        return cls(pts, np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])

    @property
    def segments(self) -> int:
        return len(self.points) - 1

    def direction(self, k: int) -> Array:
        d = self.points[k + 1] - self.points[k]
        return d / np.linalg.norm(d)

    def point(self, k: int, s: Array) -> Array:
        return self.points[k] + (np.asarray(s) - self.cum[k])[..., None] * self.direction(k)

    def project(self, tip: Array) -> Array:
        line = shapely.LineString(self.points)
        return shapely.line_locate_point(line, shapely.points(tip))

    def segment_of(self, s: Array) -> Array:
        return np.clip(np.searchsorted(self.cum, s, side="right") - 1, 0, self.segments - 1)


# -- one NLP ---------------------------------------------------------------------------------


@dataclass
class Start:
    """A primal point: control points C (K, n) and, for paths, s per node and each node's
    segment."""

    C: Array
    s: Array | None = None
    seg: Array | None = None


@dataclass
class Round:
    nodes: int
    iterations: int
    status: str
    objective: float
    build: float
    solve: float
    check: float
    dense_passed: bool
    failures: list[str] = field(default_factory=list)


class Problem:
    """The NLP of a scenario on a set of node times (samples first, then check points)."""

    def __init__(self, scenario: planner.Scenario, extra: Array) -> None:
        self.sc = scenario
        arm, opts = scenario.arm, scenario.options
        self.n, T = arm.n, scenario.duration
        K = 6 if opts.basis == "quintic" else opts.control_points
        self.basis = planner.TrajectoryBasis(opts.basis, T, K)
        self.K = K
        self.samples = np.linspace(0.0, T, opts.samples)
        times = np.r_[self.samples, np.asarray(extra, dtype=float)]
        self.order = np.argsort(times, kind="stable")  # node order in time
        self.t = times
        self.M = len(times)
        self.path = (
            Polyline.of(scenario.task.path) if isinstance(scenario.task, planner.PathTask) else None
        )

    # primal helpers
    def warm(self, C: Array, prev_s: Array | None = None, seg: Array | None = None) -> Start:
        """A start from control points C: s per node from the tip's projection (kept
        monotone in time and inside each node's segment). ``seg`` (and ``prev_s``) give
        the segments (and s) of the first nodes (the previous round's); the others take
        theirs from the projection."""
        if self.path is None:
            return Start(C)
        q = self.basis.evaluate(C, self.t)[0]
        tip = planner.tip_position(self.sc.arm, q)
        s = self.path.project(tip)
        proj_seg = self.path.segment_of(s)
        if seg is None:
            seg_new = proj_seg.copy()
        else:
            seg_new = np.empty(self.M, dtype=int)
            seg_new[: len(seg)] = seg
            seg_new[len(seg) :] = proj_seg[len(seg) :]
            if prev_s is not None:
                s[: len(prev_s)] = prev_s
        # Segments non-decreasing in time; s monotone and inside its segment.
        o = self.order
        known = np.zeros(self.M, dtype=bool)
        known[: self.M if seg is None else len(seg)] = True
        sseg = seg_new[o]
        kn = known[o]
        lo_run = np.maximum.accumulate(np.where(kn, sseg, 0))
        hi_run = np.minimum.accumulate(np.where(kn, sseg, self.path.segments - 1)[::-1])[::-1]
        sseg = np.where(kn, sseg, np.clip(sseg, lo_run, hi_run))
        sseg = np.maximum.accumulate(sseg)
        seg_new[o] = sseg
        lo = self.path.cum[seg_new]
        hi = self.path.cum[seg_new + 1]
        s = np.clip(s, lo, hi)
        so = np.maximum.accumulate(s[o])
        s[o] = np.clip(so, lo[o], hi[o])
        s[o[0]], s[o[-1]] = 0.0, self.path.cum[-1]
        return Start(C, s, seg_new)

    def solve(self, start: Start, warm: Solution | None = None) -> Solution:
        """Build the NLP and solve it from ``start``; with ``warm`` (the previous round's
        solution) IPOPT also starts from its multipliers (zero for new rows)."""
        t0 = time.perf_counter()
        sc, arm, opts = self.sc, self.sc.arm, self.sc.options
        n, K, M = self.n, self.K, self.M
        B = self.basis.matrices(self.t)
        inf = np.inf
        xs: list[ca.SX] = []
        x0: list[Array] = []
        lbx: list[Array] = []
        ubx: list[Array] = []
        xkeys: list[tuple] = []
        g: list[ca.SX] = []
        lbg: list[Array] = []
        ubg: list[Array] = []
        gkeys: list[tuple] = []

        def var(name: str, rows: int, cols: int, init: Array, lo: Array, hi: Array) -> ca.SX:
            """A (rows, cols) block of variables, stored column by column (CasADi's vec)."""
            v = ca.SX.sym(name, rows, cols)
            xs.append(ca.vec(v))
            for a, out in ((init, x0), (lo, lbx), (hi, ubx)):
                out.append(np.broadcast_to(a, (rows, cols)).reshape(-1, order="F").astype(float))
            xkeys.extend((name, r, c) for c in range(cols) for r in range(rows))
            return v

        def con(name: str, expr: ca.SX, lo: Array | float, hi: Array | float, keys: list) -> None:
            g.append(ca.vec(expr))
            size = expr.numel()
            lbg.append(np.broadcast_to(lo, size).astype(float).copy())
            ubg.append(np.broadcast_to(hi, size).astype(float).copy())
            gkeys.extend((name, *k) for k in keys)

        def col_keys(rows: int, cols: int) -> list[tuple]:
            return [(r, c) for c in range(cols) for r in range(rows)]

        first, last = int(self.order[0]), int(self.order[-1])
        lim = arm.limits
        q_init, qd_init, qdd_init = (b @ start.C for b in B)
        lo_q = np.full((M, n), -inf) if lim.q_min is None else np.tile(lim.q_min, (M, 1))
        hi_q = np.full((M, n), inf) if lim.q_max is None else np.tile(lim.q_max, (M, 1))
        if sc.task.q_start is not None:
            lo_q[first] = hi_q[first] = sc.task.q_start
        vmax = np.full(n, inf) if lim.qd_max is None else lim.qd_max
        lo_qd, hi_qd = np.tile(-vmax, (M, 1)), np.tile(vmax, (M, 1))
        lo_qd[[first, last]] = hi_qd[[first, last]] = 0.0  # rest at both ends
        amax = np.full(n, inf) if lim.qdd_max is None else lim.qdd_max
        lo_qdd, hi_qdd = np.tile(-amax, (M, 1)), np.tile(amax, (M, 1))
        if opts.rest_acceleration:
            lo_qdd[[first, last]] = hi_qdd[[first, last]] = 0.0
        C = var("C", K, n, start.C, -inf, inf)
        Q = var("Q", M, n, q_init, lo_q, hi_q)
        Qd = var("Qd", M, n, qd_init, lo_qd, hi_qd)
        Qdd = var("Qdd", M, n, qdd_init, lo_qdd, hi_qdd)
        for name, V, b in (("tie.q", Q, B.B0), ("tie.qd", Qd, B.B1), ("tie.qdd", Qdd, B.B2)):
            Bs = ca.DM(sp.csc_matrix(np.where(np.abs(b) > 0, b, 0.0)))
            con(name, V - ca.mtimes(Bs, C), 0.0, 0.0, col_keys(M, n))
        tau_f = lagrange_torque(arm)
        taus = [tau_f(Q[m, :].T, Qd[m, :].T, Qdd[m, :].T) for m in range(M)]
        # The objective on the samples (the first N nodes).
        N = opts.samples
        h = self.samples[1] - self.samples[0]
        if opts.quadrature == "simpson":
            wq = np.ones(N)
            wq[1:-1:2], wq[2:-1:2] = 4.0, 2.0
            wq *= h / 3
        else:
            wq = np.full(N, h)
            wq[[0, -1]] = h / 2
        J = 0
        for m in range(N):
            if opts.objective == "power":
                J += wq[m] * ca.sumsqr(Qd[m, :].T * taus[m])
            elif opts.objective == "torque":
                J += wq[m] * ca.sumsqr(taus[m])
            else:
                e = opts.energy_smoothing
                P = Qd[m, :].T * taus[m]
                J += wq[m] * ca.sum1(ca.sqrt(P**2 + e * e) - e)
        if lim.tau_max is not None:
            tmax = np.where(np.isfinite(lim.tau_max), lim.tau_max, 1e20)
            con(
                "tau",
                ca.horzcat(*taus),
                np.tile(-tmax, M),
                np.tile(tmax, M),
                [(m, j) for m in range(M) for j in range(n)],
            )
        if isinstance(sc.task, planner.PointToPointTask):
            if sc.task.q_goal is not None:
                con("goal", Q[last, :].T - sc.task.q_goal, 0.0, 0.0, [(j,) for j in range(n)])
            else:
                con("goal", tip_expr(arm, Q[last, :].T) - sc.task.goal, 0.0, 0.0, [(0,), (1,)])
        if self.path is not None:
            path = self.path
            tol = opts.path_tolerance * (1 - PATH_BUFFER)
            feet = np.array([path.point(int(start.seg[m]), start.s[m]) for m in range(M)])
            e0 = (planner.tip_position(arm, q_init) - feet) / tol
            e0 /= np.maximum(np.linalg.norm(e0, axis=1), 1.0)[:, None]
            slo = path.cum[start.seg].astype(float)
            shi = path.cum[start.seg + 1].astype(float)
            slo[first] = shi[first] = 0.0
            slo[last] = shi[last] = path.cum[-1]
            elo, ehi = np.full((M, 2), -1.0), np.full((M, 2), 1.0)
            elo[[first, last]] = ehi[[first, last]] = 0.0  # the ends exactly on the path
            S = var("s", M, 1, start.s[:, None], slo[:, None], shi[:, None])
            E = var("e", M, 2, e0, elo, ehi)
            rows = []
            for m in range(M):
                k = int(start.seg[m])
                foot = path.points[k] + (S[m] - path.cum[k]) * path.direction(k)
                rows.append(tip_expr(arm, Q[m, :].T) - foot - tol * E[m, :].T)
            con("tip", ca.horzcat(*rows), 0.0, 0.0, [(m, c) for m in range(M) for c in range(2)])
            con("disc", ca.sum2(E**2), -inf, 1.0, [(m,) for m in range(M)])
            o = self.order
            con(
                "monotone",
                S[o[1:]] - S[o[:-1]],
                0.0,
                inf,
                [(int(a), int(b)) for a, b in itertools.pairwise(o)],
            )
        nlp = {"x": ca.vertcat(*xs), "f": J, "g": ca.vertcat(*g)}
        options = dict(IPOPT_OPTIONS)
        args: dict[str, Array] = {}
        if warm is not None:
            options |= WARM_OPTIONS
            args["lam_x0"] = np.array([warm.lam_x.get(k, 0.0) for k in xkeys])
            args["lam_g0"] = np.array([warm.lam_g.get(k, 0.0) for k in gkeys])
        solver = ca.nlpsol("armplan_casadi", "ipopt", nlp, options)
        t1 = time.perf_counter()
        sol = solver(
            x0=np.concatenate(x0),
            lbx=np.concatenate(lbx),
            ubx=np.concatenate(ubx),
            lbg=np.concatenate(lbg),
            ubg=np.concatenate(ubg),
            **args,
        )
        t2 = time.perf_counter()
        st = solver.stats()
        x = np.array(sol["x"]).reshape(-1)
        values = dict(zip(xkeys, x, strict=True))
        C_out = np.array([[values[("C", k, j)] for j in range(n)] for k in range(K)])
        s_out = np.array([values[("s", m, 0)] for m in range(M)]) if self.path is not None else None
        return Solution(
            C_out,
            s_out,
            float(sol["f"]),
            int(st["iter_count"]),
            str(st["return_status"]),
            t1 - t0,
            t2 - t1,
            dict(zip(xkeys, np.array(sol["lam_x"]).reshape(-1), strict=True)),
            dict(zip(gkeys, np.array(sol["lam_g"]).reshape(-1), strict=True)),
        )


@dataclass
class Solution:
    """One IPOPT solve: control points, s per node, J, iterations, IPOPT's status, build
    and solve times [s], and the multipliers by variable and row."""

    C: Array
    s: Array | None
    objective: float
    iterations: int
    status: str
    build: float
    solve: float
    lam_x: dict[tuple, float]
    lam_g: dict[tuple, float]


# -- the dense re-check and refinement ------------------------------------------------------


def _file(scenario: planner.Scenario, C: Array, J: float) -> _judge.TrajectoryFile:
    """The plan as armplan's trajectory file (through ``planner.Trajectory``), read back by
    the judge."""
    opts, arm, T = scenario.options, scenario.arm, scenario.duration
    K = 6 if opts.basis == "quintic" else opts.control_points
    basis = planner.TrajectoryBasis(opts.basis, T, K)
    t = np.linspace(0.0, T, opts.samples)
    q, qd, qdd = basis.evaluate(C, t)
    traj = planner.Trajectory(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        tau=planner.inverse_dynamics(arm, q, qd, qdd),
        tip=planner.tip_position(arm, q),
        basis=opts.basis,
        duration=T,
        coefficients=C,
        objective=opts.objective,
        objective_value=J,
        scenario_text=scenario.source,
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "plan.npz"
        traj.save(path)
        return _judge.TrajectoryFile.load(path)


@dataclass
class Outcome:
    C: Array
    objective: float
    iterations: int
    rounds: list[Round]
    dense_passed: bool
    judge20: _judge.Judgement
    time: float
    nodes: int
    corner_samples: list[int]

    def as_dict(self) -> dict[str, object]:
        return {
            "objective": self.objective,
            "iterations": self.iterations,
            "time": self.time,
            "build": sum(r.build for r in self.rounds),
            "solve": sum(r.solve for r in self.rounds),
            "check": sum(r.check for r in self.rounds),
            "dense_check_passed": self.dense_passed,
            "judge_20x_passed": self.judge20.passed,
            "judge_20x_failures": [v.describe() for v in self.judge20.failures()],
            "judge_objective": self.judge20.objective,
            "nodes": self.nodes,
            "corner_samples": self.corner_samples,
            "rounds": [r.__dict__ for r in self.rounds],
        }


def plan_casadi(
    scenario: planner.Scenario,
    rounds: int,
    corner_samples: list[int] | None = None,
    guess: int = 0,
    dual_warm: bool = False,
) -> Outcome:
    """Solve, re-check on the dense grid (``options.dense_factor``), add check points where
    a constraint fails between nodes, solve again warm; at most ``rounds`` extra solves.
    ``corner_samples``: for each corner of a polyline, the first sample on the next segment
    (default: where the IK guess crosses it). Each re-solve starts from the last solution's
    primal point; ``dual_warm`` also passes IPOPT its multipliers (``WARM_OPTIONS``), which
    took more iterations than a primal start on polyline_5r (102 against 44 in round 2)."""
    t0 = time.perf_counter()
    opts = scenario.options
    g = planner.initial_guesses(scenario)[guess]
    prob = Problem(scenario, np.zeros(0))
    C0 = prob.basis.fit(g.t, g.q)
    start = prob.warm(C0)
    if prob.path is not None and start.seg is not None:
        if corner_samples is not None:
            seg = np.zeros(prob.M, dtype=int)
            for k in corner_samples:
                seg[k:] += 1
            start = prob.warm(C0, seg=seg)
        corner_samples = [int(np.argmax(start.seg >= c)) for c in range(1, prob.path.segments)]
    text = scenario.source
    history: list[Round] = []
    extra: list[float] = []
    step = scenario.duration / (opts.dense_factor * (opts.samples - 1))
    sol: Solution | None = None
    while True:
        sol = prob.solve(start, sol if dual_warm else None)
        C, s, J, it, status, tb, ts = (
            sol.C,
            sol.s,
            sol.objective,
            sol.iterations,
            sol.status,
            sol.build,
            sol.solve,
        )
        tc = time.perf_counter()
        verdict = _judge.judge(text, _file(scenario, C, J), dense=opts.dense_factor)
        tc = time.perf_counter() - tc
        ok = status == "Solve_Succeeded" and verdict.passed
        history.append(
            Round(
                prob.M,
                it,
                status,
                J,
                tb,
                ts,
                tc,
                verdict.passed,
                [v.describe() for v in verdict.failures()],
            )
        )
        if (
            ok
            or len(history) > rounds
            or status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        ):
            break
        new = sorted(
            {
                float(x)
                for v in verdict.failures()
                for t in v.times
                for x in np.clip(t + step * np.arange(-AROUND, AROUND + 1), 0.0, scenario.duration)
            }
            - set(extra)
            - set(prob.samples.tolist())
        )
        if not new:
            break
        extra += new
        prev_seg = start.seg
        prob = Problem(scenario, np.array(extra))
        # The old nodes keep their segments and s; new ones take them from the projection.
        start = prob.warm(C, s, prev_seg)
    judge20 = _judge.judge(text, _file(scenario, C, J), dense=_judge.DENSE)
    return Outcome(
        C,
        J,
        sum(r.iterations for r in history),
        history,
        bool(history[-1].dense_passed and status == "Solve_Succeeded"),
        judge20,
        time.perf_counter() - t0,
        prob.M,
        corner_samples or [],
    )


# -- the cases ------------------------------------------------------------------------------


def load_case(name: str) -> planner.Scenario:
    if name == "b1":
        return _b1.b1_scenario()
    path = ROOT / "scenarios" / f"{name}.toml"
    return planner.load_scenario(path)


def _line(label: str, o: Outcome, runs: list[Outcome] | None = None) -> str:
    """One row of the table; with ``runs`` the times are their medians."""
    runs = runs or [o]
    t = statistics.median(r.time for r in runs)
    build = statistics.median(sum(x.build for x in r.rounds) for r in runs)
    ipopt = statistics.median(sum(x.solve for x in r.rounds) for r in runs)
    return (
        f"{label:<34} {t:>8.2f} s {build:>8.2f} s {ipopt:>8.2f} s {o.iterations:>6d} "
        f"{len(o.rounds):>6d} {o.nodes:>6d} {o.objective:>12.7g} "
        f"{'pass' if o.dense_passed else 'FAIL':>9} {'pass' if o.judge20.passed else 'FAIL':>9}"
    )


HEADER = (
    f"{'case / run':<34} {'total':>10} {'build':>10} {'IPOPT':>10} {'iter':>6} "
    f"{'solves':>6} {'nodes':>6} {'J':>12} {'dense 10x':>9} {'judge 20x':>9}"
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default="b1,polyline_5r", help="b1 and/or scenario names")
    ap.add_argument("--repeats", type=int, default=5, help="runs from the first guess (median)")
    ap.add_argument(
        "--path-repeats", type=int, default=1, help="the same for path tasks (each is long)"
    )
    ap.add_argument("--rounds", type=int, default=6, help="re-solves after dense checks")
    ap.add_argument(
        "--scan", type=int, default=6, help="corner samples within W of the best start's"
    )
    ap.add_argument("--label", default="latest")
    args = ap.parse_args(argv)
    out: dict[str, object] = {
        "casadi": ca.__version__,
        "ipopt_options": IPOPT_OPTIONS,
        "rounds": args.rounds,
        "load_average_start": os.getloadavg(),
    }
    lines = [HEADER]
    with threadpool_limits(limits=1):
        for name in [c.strip() for c in args.cases.split(",") if c.strip()]:
            scenario = load_case(name)
            err = check_dynamics(scenario.arm)
            path_task = isinstance(scenario.task, planner.PathTask)
            repeats = args.path_repeats if path_task else args.repeats
            runs = [plan_casadi(scenario, args.rounds) for _ in range(repeats)]
            first = runs[0]
            rec: dict[str, object] = {
                "dynamics_check_max_relative_error": err,
                "first_guess": {
                    "time_median": statistics.median(r.time for r in runs),
                    "build_median": statistics.median(sum(x.build for x in r.rounds) for r in runs),
                    "ipopt_median": statistics.median(sum(x.solve for x in r.rounds) for r in runs),
                    "times": [r.time for r in runs],
                    **first.as_dict(),
                },
            }
            lines.append(_line(f"{name}: first guess (median of {len(runs)})", first, runs))
            print(lines[-1], flush=True)
            if path_task:
                count = len(planner.initial_guesses(scenario))
                starts = [first] + [
                    plan_casadi(scenario, args.rounds, guess=g) for g in range(1, count)
                ]
                rec["starts"] = [o.as_dict() for o in starts]
                for g, o in enumerate(starts):
                    lines.append(_line(f"{name}: guess {g + 1}", o))
                    print(lines[-1], flush=True)
                good = [g for g, o in enumerate(starts) if o.dense_passed]
                if good and args.scan > 0 and len(starts[good[0]].corner_samples) == 1:
                    g = min(good, key=lambda i: starts[i].objective)
                    k0 = starts[g].corner_samples[0]
                    last = scenario.options.samples - 2
                    todo = list(range(max(1, k0 - args.scan), min(last, k0 + args.scan) + 1))
                    scan: list[dict[str, object]] = []
                    done: set[int] = set()
                    while todo:
                        k = todo.pop(0)
                        done.add(k)
                        o = plan_casadi(scenario, args.rounds, [k], guess=g)
                        scan.append({"guess": g + 1, "corner_sample": k, **o.as_dict()})
                        lines.append(_line(f"{name}: guess {g + 1}, corner at {k}", o))
                        print(lines[-1], flush=True)
                        if todo:
                            continue
                        # While the best certified crossing is within 2 samples of the scanned
                        # range's edge, extend the range there (at most 3 W beyond).
                        ok = [r for r in scan if r["dense_check_passed"]]
                        if not ok:
                            break
                        kb = int(min(ok, key=lambda r: r["objective"])["corner_sample"])
                        for edge, step in ((min(done), -1), (max(done), 1)):
                            nxt = edge + step
                            if (
                                abs(kb - edge) <= 2
                                and 1 <= nxt <= last
                                and abs(nxt - k0) <= 3 * args.scan
                            ):
                                todo += [
                                    x
                                    for x in range(nxt, nxt + 3 * step, step)
                                    if 1 <= x <= last and x not in done
                                ]
                    scan.sort(key=lambda r: int(r["corner_sample"]))
                    rec["scan"] = scan
                    ok = [r for r in scan if r["dense_check_passed"]]
                    if ok:
                        b = min(ok, key=lambda r: r["objective"])
                        rec["scan_best"] = {
                            "guess": b["guess"],
                            "corner_sample": b["corner_sample"],
                            "objective": b["objective"],
                            "judge_20x_passed": b["judge_20x_passed"],
                        }
            out[name] = rec
    out["load_average_end"] = os.getloadavg()
    print()
    print("\n".join(lines))
    for name in args.cases.split(","):
        best = (
            out.get(name.strip(), {}).get("scan_best")
            if isinstance(out.get(name.strip()), dict)
            else None
        )
        if best:
            print(
                f"{name}: best certified local optimum of the scan: J = {best['objective']:.7g} "
                f"(guess {best['guess']}, corner passed at sample {best['corner_sample']})"
            )
    path = RESULTS / f"casadi-{args.label}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".casadi", suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(out, f, indent=1, default=float)
    os.replace(tmp, path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
