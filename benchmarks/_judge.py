"""An independent judge of a planned trajectory, for the benchmarks.

It shares no code with the planner's own checks: the scenario is read from its TOML text
with ``tomllib`` (defaults restated here from ``scenarios/README.md``), the joint motion is
re-evaluated from the trajectory file's basis and coefficients (``scipy.interpolate.BSpline``
on the clamped degree-5 knots in normalised time s = t / T, or ``np.polyval`` of the paper's
monomial coefficients for the quintic basis), the tip comes from forward kinematics written
here, clearances and corridor distances from shapely (an arc's distance in closed form, and
shapely on a fine polygon as a cross-check), and torques from MuJoCo's ``mj_inverse``
(``validate.mujoco_inverse_dynamics``).

Everything is measured on a grid ``dense`` times denser than the plan's samples (both ends
included): by default the scenario's ``dense_factor`` (10 unless set), the grid on which
``scenarios/README.md`` promises that limits and the corridor hold; the benchmarks also
judge on a grid of ``DENSE`` = 20 times and report that separately (it finds excesses
between the points of the contract's grid). Tolerances are the scenario's contract:

* rest at the ends, start configuration, joint goal: 1e-9 in their units (the planner
  eliminates these exactly, so they hold to round-off);
* tip goal, path start (when the start is free) and path end: ``feasibility_tolerance``
  times the reach [m];
* corridor: ``path_tolerance * (1 + feasibility_tolerance)`` [m]; backwards motion along
  the path at most ``path_tolerance`` [m];
* joint limits: ``feasibility_tolerance`` relative to each bound;
* clearance: ``margin`` beyond the link radius, less 1e-9 m of round-off;
* the file's samples against the re-evaluated motion: 1e-9 [rad, rad/s, rad/s^2]; the
  objective recomputed from MuJoCo's torques at the samples: 1e-8 relative.
"""

from __future__ import annotations

import io
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.interpolate import BSpline

import planner
import validate

Array = NDArray[np.float64]

#: The judge's grid is this many times denser than the plan's samples.
DENSE = 20
DEGREE = 5
ROUNDOFF = 1e-9  # [rad], [rad/s], [rad/s^2], [m]: what exactly-held conditions may miss by


@dataclass(frozen=True)
class Verdict:
    """One judged quantity: ``measured`` (an error or an excess over a bound, in ``unit``)
    against ``tolerance``; NaN never passes."""

    name: str
    measured: float
    tolerance: float
    unit: str
    where: str = ""
    times: tuple[float, ...] = field(default=(), repr=False, compare=False)

    @property
    def passed(self) -> bool:
        return bool(self.measured <= self.tolerance)

    def as_dict(self) -> dict[str, object]:
        return {
            "name": self.name,
            "measured": _finite_or_str(self.measured),
            "tolerance": self.tolerance,
            "unit": self.unit,
            "where": self.where,
            "passed": self.passed,
        }

    def describe(self) -> str:
        at = f" at {self.where}" if self.where else ""
        return (
            f"{self.name}: {self.measured:.3g} {self.unit} (tolerance {self.tolerance:.3g})"
            f"{at} {'ok' if self.passed else 'FAILED'}"
        )


@dataclass(frozen=True)
class Judgement:
    """Every verdict on one trajectory; ``passed`` when all pass. ``objective`` is J
    recomputed at the samples from MuJoCo's torques, ``objective_dense`` on the judge's
    grid (both in the objective's units)."""

    verdicts: tuple[Verdict, ...]
    objective: float
    objective_dense: float

    @property
    def passed(self) -> bool:
        return all(v.passed for v in self.verdicts)

    def failures(self) -> list[Verdict]:
        return [v for v in self.verdicts if not v.passed]

    def as_dict(self) -> dict[str, object]:
        return {
            "passed": self.passed,
            "objective_samples": _finite_or_str(self.objective),
            "objective_dense": _finite_or_str(self.objective_dense),
            "verdicts": [v.as_dict() for v in self.verdicts],
        }


def _finite_or_str(x: float) -> float | str:
    return float(x) if math.isfinite(x) else str(x)


# -- the scenario, read from its TOML text ------------------------------------------------


@dataclass(frozen=True)
class Spec:
    """What the judge needs from a scenario (SI units)."""

    duration: float
    lengths: Array
    masses: Array
    com_fractions: Array
    inertias: Array
    link_radius: float
    gravity: float
    base: Array
    limits: dict[str, Array]
    task: dict
    obstacles: tuple[Array, ...]
    objective: str
    samples: int
    quadrature: str
    rest_acceleration: bool
    path_tolerance: float
    avoid_obstacles: bool
    margin: float
    energy_smoothing: float
    feasibility_tolerance: float
    dense_factor: int

    @property
    def n(self) -> int:
        return len(self.lengths)

    @property
    def reach(self) -> float:
        return float(np.sum(self.lengths))

    def arm(self) -> planner.PlanarArm:
        """The arm for MuJoCo's model (limits are judged here, not there)."""
        return planner.PlanarArm(
            self.lengths,
            self.masses,
            com_fractions=self.com_fractions,
            inertias=self.inertias,
            link_radius=self.link_radius,
            gravity=self.gravity,
            base=self.base,
        )


def read_spec(text: str) -> Spec:
    """A :class:`Spec` from scenario TOML text, with the documented defaults."""
    d = tomllib.loads(text)
    arm, task, opts = d["arm"], d["task"], d.get("planner", {})
    lengths = np.asarray(arm["lengths"], dtype=float)
    masses = np.asarray(arm["masses"], dtype=float)
    n = len(lengths)
    com = np.asarray(arm.get("com_fractions", [0.5] * n), dtype=float)
    inertias = np.asarray(arm.get("inertias", masses * lengths**2 / 12.0), dtype=float)
    limits = {k: np.asarray(v, dtype=float) for k, v in arm.get("limits", {}).items()}
    obstacles = tuple(np.asarray(o["vertices"], dtype=float) for o in d.get("obstacles", []))
    return Spec(
        duration=float(d["duration"]),
        lengths=lengths,
        masses=masses,
        com_fractions=com,
        inertias=inertias,
        link_radius=float(arm.get("link_radius", 0.0)),
        gravity=float(arm.get("gravity", 9.81)),
        base=np.asarray(arm.get("base", [0.0, 0.0]), dtype=float),
        limits=limits,
        task=task,
        obstacles=obstacles,
        objective=opts.get("objective", "power"),
        samples=int(opts.get("samples", 101)),
        quadrature=opts.get("quadrature", "trapezoid"),
        rest_acceleration=bool(opts.get("rest_acceleration", False)),
        path_tolerance=float(opts.get("path_tolerance", 1e-4)),
        avoid_obstacles=bool(opts.get("avoid_obstacles", True)),
        margin=float(opts.get("margin", 0.0)),
        energy_smoothing=float(opts.get("energy_smoothing", 1e-3)),
        feasibility_tolerance=float(opts.get("feasibility_tolerance", 1e-8)),
        dense_factor=int(opts.get("dense_factor", 10)),
    )


# -- the motion, from the trajectory file --------------------------------------------------


def clamped_knots(K: int) -> Array:
    """p + 1 zeros, K - p - 1 uniform interior knots, p + 1 ones (p = 5), on s = t / T."""
    interior = np.linspace(0.0, 1.0, K - DEGREE + 1)[1:-1]
    return np.concatenate([np.zeros(DEGREE + 1), interior, np.ones(DEGREE + 1)])


def evaluate_bspline(C: Array, T: float, t: Array) -> tuple[Array, Array, Array]:
    """(q, qd, qdd), each (len(t), n), of the clamped degree-5 B-spline with control points
    C (K, n) [rad] on s = t / T."""
    spl = BSpline(clamped_knots(len(C)), C, DEGREE, extrapolate=False)
    s = np.clip(t / T, 0.0, 1.0)
    return spl(s), spl.derivative(1)(s) / T, spl.derivative(2)(s) / T**2


def evaluate_monomial(A: Array, t: Array) -> tuple[Array, Array, Array]:
    """(q, qd, qdd) of ``q_j(t) = a t^5 + ... + f`` with A (6, n) the paper's a..f, t in s."""
    cols = [A[:, j] for j in range(A.shape[1])]
    q = np.stack([np.polyval(c, t) for c in cols], axis=1)
    qd = np.stack([np.polyval(np.polyder(c, 1), t) for c in cols], axis=1)
    qdd = np.stack([np.polyval(np.polyder(c, 2), t) for c in cols], axis=1)
    return q, qd, qdd


@dataclass(frozen=True)
class TrajectoryFile:
    """The parts of an armplan trajectory file (.npz) the judge reads."""

    basis: str
    duration: float
    coefficients: Array
    monomial: Array | None
    t: Array
    q: Array
    qd: Array
    qdd: Array
    objective_value: float

    @classmethod
    def from_bytes(cls, data: bytes) -> TrajectoryFile:
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            header = json.loads(str(z["header"]))
            mono = z["monomial_coefficients"] if "monomial_coefficients" in z.files else None
            return cls(
                basis=header["basis"],
                duration=float(header["duration"]),
                coefficients=np.array(z["coefficients"], dtype=float),
                monomial=None if mono is None else np.array(mono, dtype=float),
                t=np.array(z["t"], dtype=float),
                q=np.array(z["q"], dtype=float),
                qd=np.array(z["qd"], dtype=float),
                qdd=np.array(z["qdd"], dtype=float),
                objective_value=float(header["objective_value"]),
            )

    @classmethod
    def load(cls, path: str | Path) -> TrajectoryFile:
        return cls.from_bytes(Path(path).read_bytes())

    def evaluate(self, t: Array) -> tuple[Array, Array, Array]:
        if self.basis == "quintic":
            if self.monomial is None:
                raise ValueError("a quintic trajectory file must carry monomial_coefficients")
            return evaluate_monomial(self.monomial, t)
        return evaluate_bspline(self.coefficients, self.duration, t)


# -- kinematics and geometry ---------------------------------------------------------------


def joints(spec: Spec, q: Array) -> Array:
    """(N, n + 1, 2) the base, every joint and the tip [m] for configurations q (N, n)."""
    phi = np.cumsum(q, axis=-1)
    steps = spec.lengths[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    pts = np.cumsum(steps, axis=-2) + spec.base
    start = np.broadcast_to(spec.base, (*q.shape[:-1], 1, 2))
    return np.concatenate([start, pts], axis=-2)


def clearance(spec: Spec, q: Array) -> tuple[Array, int, int, int]:
    """Clearance [m] beyond the link radius of every link from every obstacle, (N, n, O), by
    shapely distances between link segments and obstacle polygons (0 when they touch or
    overlap, so an overlap counts as -radius); and the (time, link, obstacle) of the least."""
    P = joints(spec, q)
    N, n = q.shape
    segs = np.stack([P[:, :-1], P[:, 1:]], axis=2).reshape(N * n, 2, 2)
    lines = shapely.linestrings(segs)
    out = np.empty((N * n, len(spec.obstacles)))
    for k, verts in enumerate(spec.obstacles):
        out[:, k] = shapely.distance(lines, shapely.Polygon(verts)) - spec.link_radius
    out = out.reshape(N, n, -1)
    i, j, k = np.unravel_index(int(np.argmin(out)), out.shape)
    return out, int(i), int(j), int(k)


def arc_points(task: dict, count: int) -> Array:
    p = task["path"]
    a = np.linspace(p["start_angle"], p["end_angle"], count)
    return np.asarray(p["center"]) + p["radius"] * np.stack([np.cos(a), np.sin(a)], axis=1)


def path_geometry(task: dict) -> tuple[Array, Array, float]:
    """The path's start and end [m] and its length [m]."""
    p = task["path"]
    if p["type"] == "line":
        a, b = np.asarray(p["start"], float), np.asarray(p["end"], float)
        return a, b, float(np.linalg.norm(b - a))
    if p["type"] == "polyline":
        pts = np.asarray(p["points"], float)
        return pts[0], pts[-1], float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
    ends = arc_points(task, 2)
    return ends[0], ends[1], abs(p["end_angle"] - p["start_angle"]) * p["radius"]


def path_distance(task: dict, tip: Array) -> tuple[Array, Array]:
    """(distance [m], arc length of the nearest path point [m]) for tip points (N, 2):
    shapely for lines and polylines; the closed form for arcs (within the angular span, the
    distance to the circle; outside it, to the nearer end)."""
    p = task["path"]
    pts = shapely.points(tip)
    if p["type"] in ("line", "polyline"):
        verts = [p["start"], p["end"]] if p["type"] == "line" else p["points"]
        line = shapely.LineString(verts)
        return shapely.distance(pts, line), shapely.line_locate_point(line, pts)
    c = np.asarray(p["center"], float)
    R, a0, a1 = float(p["radius"]), float(p["start_angle"]), float(p["end_angle"])
    sign = 1.0 if a1 > a0 else -1.0
    span = abs(a1 - a0)
    r = tip - c
    rel = np.mod(sign * (np.arctan2(r[:, 1], r[:, 0]) - a0), 2 * np.pi)
    rho = np.linalg.norm(r, axis=1)
    ends = arc_points(task, 2)
    d0 = np.linalg.norm(tip - ends[0], axis=1)
    d1 = np.linalg.norm(tip - ends[1], axis=1)
    on = rel <= span
    dist = np.where(on, np.abs(rho - R), np.minimum(d0, d1))
    sigma = np.where(on, rel * R, np.where(d0 <= d1, 0.0, span * R))
    return dist, sigma


def arc_distance_crosscheck(task: dict, tip: Array) -> float:
    """Largest difference [m] between the closed-form arc distance and shapely's distance to
    the arc as a polygon of 20,000 chords, less the chords' sagitta (so <= 0 is agreement)."""
    p = task["path"]
    count = 20001
    line = shapely.LineString(arc_points(task, count))
    d_shapely = shapely.distance(shapely.points(tip), line)
    d_exact, _ = path_distance(task, tip)
    step = abs(p["end_angle"] - p["start_angle"]) / (count - 1)
    sagitta = p["radius"] * (1 - math.cos(step / 2))
    return float(np.max(np.abs(d_shapely - d_exact)) - sagitta)


# -- objective -----------------------------------------------------------------------------


def integrand(spec: Spec, qd: Array, tau: Array) -> Array:
    """(N,) the objective's integrand at each state."""
    if spec.objective == "power":
        return np.sum((qd * tau) ** 2, axis=1)
    if spec.objective == "energy":
        e = spec.energy_smoothing
        return np.sum(np.sqrt((qd * tau) ** 2 + e * e) - e, axis=1)
    return np.sum(tau**2, axis=1)


def quadrature(spec: Spec, t: Array, f: Array) -> float:
    if spec.quadrature == "simpson" and (len(t) - 1) % 2 == 0:
        h = t[1] - t[0]
        return float(h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum()))
    return float(np.trapezoid(f, t))


def _peak_times(t: Array, excess: Array, limit: int = 12) -> tuple[float, ...]:
    """Times of the largest local maxima of ``excess`` (len(t),) above zero."""
    e = np.where(np.isnan(excess), np.inf, excess)
    over = e > 0
    if not over.any():
        return ()
    left = np.r_[-np.inf, e[:-1]]
    right = np.r_[e[1:], -np.inf]
    idx = np.flatnonzero(over & (e >= left) & (e >= right))
    idx = idx[np.argsort(-e[idx])][:limit]
    return tuple(float(x) for x in t[np.sort(idx)])


# -- the judge -----------------------------------------------------------------------------


def judge(scenario_text: str, trajectory: TrajectoryFile, dense: int | None = None) -> Judgement:
    """Judge a trajectory against its scenario (see the module docstring for what and how)
    on a grid ``dense`` times denser than the samples (default: the scenario's
    ``dense_factor``, the grid its contract names)."""
    spec = read_spec(scenario_text)
    dense = spec.dense_factor if dense is None else dense
    T, N = spec.duration, spec.samples
    feas = spec.feasibility_tolerance
    out: list[Verdict] = []

    def add(
        name: str, value: float, tol: float, unit: str, where: str = "", times: tuple = ()
    ) -> None:
        v = float(value) if np.isfinite(value) else math.inf
        out.append(Verdict(name, v, tol, unit, where, times))

    t = np.linspace(0.0, T, dense * (N - 1) + 1)
    q, qd, qdd = trajectory.evaluate(t)
    ts = trajectory.t
    qs, qds, qdds = trajectory.evaluate(ts)
    add(
        "file.samples",
        max(
            np.max(np.abs(qs - trajectory.q)),
            np.max(np.abs(qds - trajectory.qd)),
            np.max(np.abs(qdds - trajectory.qdd)),
        ),
        ROUNDOFF,
        "rad",
    )
    add("file.duration", abs(trajectory.duration - T), 0.0, "s")
    task = spec.task
    if "q_start" in task:
        add("start.q", np.max(np.abs(q[0] - np.asarray(task["q_start"]))), ROUNDOFF, "rad")
    add("start.qd", np.max(np.abs(qd[0])), ROUNDOFF, "rad/s")
    add("end.qd", np.max(np.abs(qd[-1])), ROUNDOFF, "rad/s")
    if spec.rest_acceleration:
        add("start.qdd", np.max(np.abs(qdd[0])), ROUNDOFF, "rad/s^2")
        add("end.qdd", np.max(np.abs(qdd[-1])), ROUNDOFF, "rad/s^2")
    P = joints(spec, q)
    tip = P[:, -1]
    goal_tol = feas * spec.reach
    if task["type"] == "point_to_point":
        if "q_goal" in task:
            add("goal.q", np.max(np.abs(q[-1] - np.asarray(task["q_goal"]))), ROUNDOFF, "rad")
        else:
            add("goal.tip", np.linalg.norm(tip[-1] - np.asarray(task["goal"])), goal_tol, "m")
            if "goal_angle" in task:
                err = np.angle(np.exp(1j * (np.sum(q[-1]) - task["goal_angle"])))
                add("goal.angle", abs(err), ROUNDOFF, "rad")
    else:
        start, end, _ = path_geometry(task)
        dist, sigma = path_distance(task, tip)
        i = int(np.argmax(np.where(np.isnan(dist), np.inf, dist)))
        tol = spec.path_tolerance * (1 + feas)
        add("path.deviation", dist[i], tol, "m", f"t = {t[i]:.4g} s", _peak_times(t, dist - tol))
        start_tol = spec.path_tolerance if "q_start" in task else goal_tol
        add("path.start", np.linalg.norm(tip[0] - start), start_tol, "m")
        add("path.end", np.linalg.norm(tip[-1] - end), goal_tol, "m")
        back = np.maximum.accumulate(sigma) - sigma
        add("path.backtrack", np.max(back), spec.path_tolerance, "m")
        if task["path"]["type"] == "arc":
            add("path.arc_crosscheck", arc_distance_crosscheck(task, tip), 1e-12, "m")
    arm = spec.arm()
    tau = validate.mujoco_inverse_dynamics(arm, q, qd, qdd)
    for name, values in (("qd_max", qd), ("qdd_max", qdd), ("tau_max", tau)):
        if name in spec.limits:
            _bound(
                out,
                "limits." + name.removesuffix("_max"),
                t,
                np.abs(values),
                spec.limits[name],
                feas,
            )
    if "q_min" in spec.limits:
        _bound(out, "limits.q_min", t, -q, -spec.limits["q_min"], feas)
    if "q_max" in spec.limits:
        _bound(out, "limits.q_max", t, q, spec.limits["q_max"], feas)
    if spec.obstacles and spec.avoid_obstacles:
        c, i, j, k = clearance(spec, q)
        worst = spec.margin - c.min(axis=(1, 2))
        add(
            "clearance",
            spec.margin - c[i, j, k],
            ROUNDOFF,
            "m",
            f"t = {t[i]:.4g} s, link {j + 1}, obstacle {k + 1}",
            _peak_times(t, worst - ROUNDOFF),
        )
    tau_s = validate.mujoco_inverse_dynamics(arm, qs, qds, qdds)
    J = quadrature(spec, ts, integrand(spec, qds, tau_s))
    J_dense = float(np.trapezoid(integrand(spec, qd, tau), t))
    ref = max(abs(J), 1e-300)
    add("objective.recomputed", abs(J - trajectory.objective_value) / ref, 1e-8, "relative")
    return Judgement(tuple(out), J, J_dense)


def _bound(
    out: list[Verdict], name: str, t: Array, values: Array, bound: Array, feas: float
) -> None:
    """The worst excess of ``values`` (N, n) over ``bound`` (n,), relative to |bound|."""
    finite = np.isfinite(bound)
    if not finite.any():
        return
    scale = np.where(finite & (np.abs(bound) > 0), np.abs(bound), 1.0)
    rel = np.where(finite, (values - np.where(finite, bound, 0.0)) / scale, -np.inf)
    rel = np.where(np.isnan(rel), np.inf, rel)
    i, j = np.unravel_index(int(np.argmax(rel)), rel.shape)
    where = f"t = {t[i]:.4g} s, joint {j + 1}"
    times = _peak_times(t, rel.max(axis=1) - feas)
    out.append(Verdict(name, float(rel[i, j]), feas, "relative", where, times))
