"""Seeded scenarios for the benchmark suite, each feasible by construction.

Every case is built around a *witness*: a joint motion in the case's own trajectory basis that
meets every constraint of the case with room to spare, checked here on a fine grid. The
limits are then set from the witness (so it satisfies them), obstacles are placed clear of
it, and a path's B-spline gets enough control points for the witness to hold its corridor.
The planner does not see the witness; it only guarantees that a feasible plan exists.

Classes (five; n = number of links):

* ``p2p``: point to point, n = 3..7. Witness: the minimum-jerk joint motion to a random
  goal configuration (a quintic, so in both bases). Quintic basis for even indices, B-spline
  with 8 control points for odd ones.
* ``obstacles``: point to point past 1-3 obstacles (rectangles, triangles, pentagons, or
  L-shapes, which are non-convex), n = 3..7, B-spline with 8 control points. Witness: the
  minimum-jerk motion plus a detour ``v 16 s^2 (1 - s)^2`` (still a quintic, at rest at both
  ends). Each obstacle is placed across the straight (minimum-jerk) motion, so that motion
  collides, and at least ``margin`` plus 1 cm beyond the link radius from the detour.
* ``line``, ``arc``, ``polyline``: the tip along a path inside the reachable annulus
  (0.3 to 0.8 of the reach from the base), n = 3..5, B-spline basis, 0.5 mm corridor, free
  start; polylines have 3 or 4 points with corners of 60 to 120 degrees. Witness: inverse
  kinematics tracked along the path under a minimum-jerk time law, fitted by least squares
  with the start and the end held exactly. A polyline's witness follows the polyline with
  each corner rounded by a fillet within 0.2 mm of it, slowing to 1% of its speed around
  each fillet (so that the joint motion turns smoothly enough for the B-spline). The
  control points are the fewest (from 8 for lines, 10 for arcs, 14 for polylines, up to 28)
  for which the witness keeps within 60% of the corridor on a 4001-point grid, backs up by
  no more than a fifth of the corridor, and steps forward along the local tangent between
  the 101 samples (the planner's heading rows).

Limits: acceleration on every joint (1.3 to 2 times the witness's peak), torque on about
half of the cases (1.2 to 1.6 times the witness's peak on each joint), speed and joint
ranges on some point-to-point cases.

Each case draws from its own generator ``numpy.random.default_rng([seed, class, index])``,
so case k of a class is the same whatever the number of cases asked for.
"""

from __future__ import annotations

import hashlib
import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.interpolate import BSpline, CubicSpline
from scipy.optimize import brentq

import planner

Array = NDArray[np.float64]

CLASSES = ("p2p", "obstacles", "line", "arc", "polyline")
DEGREE = 5
CORRIDOR = 5e-4  # [m] path_tolerance of every path case
WITNESS_CORRIDOR = 0.6  # the witness stays within this share of the corridor
FINE = 4001  # points of the grid the witness is checked on
#: Polyline witnesses: fillets within this distance of the corner's segments [m], passed at
#: DWELL of the speed in a dip of width DWELL_WIDTH[corners] T (wide enough for the B-spline
#: to resolve the turn in joint space); a polyline gets CORNER_TIME [s] more per corner.
FILLET_DEVIATION = 2e-4
DWELL = 0.01
DWELL_WIDTH = {1: 0.25, 2: 0.2}
CORNER_TIME = 0.8
TRACK_STRIDE = 4  # inverse kinematics is tracked on every 4th point, then refined on all


@dataclass(frozen=True)
class Case:
    """One generated scenario: its TOML text (``planner.parse_scenario`` reads it) and
    what the witness measured (``witness``: peak |qdd|, |tau| per joint, corridor use, ...)."""

    name: str
    cls: str
    index: int
    seed: int
    n: int
    text: str
    witness: dict[str, object] = field(default_factory=dict)

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()

    def scenario(self) -> planner.Scenario:
        return planner.parse_scenario(self.text, name=self.name)


# -- TOML writing --------------------------------------------------------------------------


def _num(x: float) -> str:
    x = float(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(x)


def _vec(v: Iterable[float]) -> str:
    return "[" + ", ".join(_num(x) for x in v) + "]"


def _pts(p: Array) -> str:
    return "[" + ", ".join(_vec(r) for r in p) + "]"


def _toml(
    name: str,
    T: float,
    arm: dict[str, object],
    limits: dict[str, Array],
    task: list[str],
    planner_keys: dict[str, object],
    obstacles: list[Array] = (),  # type: ignore[assignment]
) -> str:
    lines = [f'name = "{name}"', f"duration = {_num(T)}", "", "[arm]"]
    for k, v in arm.items():
        lines.append(f"{k} = {_vec(v) if isinstance(v, np.ndarray) else _num(v)}")  # type: ignore[arg-type]
    lines += ["", "[arm.limits]"] + [f"{k} = {_vec(v)}" for k, v in limits.items()]
    lines += ["", "[task]", *task]
    for i, o in enumerate(obstacles):
        lines += ["", "[[obstacles]]", f'name = "obstacle {i + 1}"', f"vertices = {_pts(o)}"]
    lines += ["", "[planner]"]
    for k, v in planner_keys.items():
        val = f'"{v}"' if isinstance(v, str) else (str(v).lower() if isinstance(v, bool) else v)
        lines.append(f"{k} = {val if isinstance(v, (str, bool, int)) else _num(v)}")  # type: ignore[arg-type]
    return "\n".join(lines) + "\n"


# -- kinematics (the generator's own) ------------------------------------------------------


def _tip(lengths: Array, q: Array) -> Array:
    phi = np.cumsum(q, axis=-1)
    return np.stack(
        [np.sum(lengths * np.cos(phi), axis=-1), np.sum(lengths * np.sin(phi), axis=-1)], axis=-1
    )


def _jacobian(lengths: Array, q: Array) -> Array:
    """(2, n) d tip / d q."""
    phi = np.cumsum(q)
    gx = -lengths * np.sin(phi)
    gy = lengths * np.cos(phi)
    return np.stack([np.cumsum(gx[::-1])[::-1], np.cumsum(gy[::-1])[::-1]])


def _links(lengths: Array, q: Array) -> Array:
    """(N, n, 2, 2) each link's segment for configurations q (N, n)."""
    phi = np.cumsum(q, axis=-1)
    steps = lengths[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    pts = np.concatenate([np.zeros((*q.shape[:-1], 1, 2)), np.cumsum(steps, axis=-2)], axis=-2)
    return np.stack([pts[..., :-1, :], pts[..., 1:, :]], axis=-2)


def _ik(lengths: Array, target: Array, q: Array) -> Array | None:
    """Damped least squares to ``target`` from ``q``: the solution (to 1e-13 of the reach)
    or None."""
    q = np.array(q, dtype=float)
    reach = float(np.sum(lengths))
    for _ in range(100):
        e = target - _tip(lengths, q)
        if np.linalg.norm(e) < 1e-13 * reach:
            return q
        J = _jacobian(lengths, q)
        dq = J.T @ np.linalg.solve(J @ J.T + 1e-12 * reach**2 * np.eye(2), e)
        step = np.linalg.norm(dq)
        q = q + (dq if step < 0.3 else dq * 0.3 / step)
    return None


# -- witnesses -----------------------------------------------------------------------------


def _quintic_motion(q0: Array, dq: Array, v: Array, T: float, t: Array) -> tuple[Array, ...]:
    """q, qd, qdd of ``q0 + dq (10 s^3 - 15 s^4 + 6 s^5) + v 16 s^2 (1 - s)^2``, s = t / T."""
    s = (t / T)[:, None]
    m = 10 * s**3 - 15 * s**4 + 6 * s**5
    m1 = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
    m2 = (60 * s - 180 * s**2 + 120 * s**3) / T**2
    b = 16 * s**2 * (1 - s) ** 2
    b1 = 16 * (2 * s - 6 * s**2 + 4 * s**3) / T
    b2 = 16 * (2 - 12 * s + 12 * s**2) / T**2
    return q0 + dq * m + v * b, dq * m1 + v * b1, dq * m2 + v * b2


def _design(K: int, s: Array, nu: int = 0) -> Array:
    interior = np.linspace(0.0, 1.0, K - DEGREE + 1)[1:-1]
    knots = np.concatenate([np.zeros(DEGREE + 1), interior, np.ones(DEGREE + 1)])
    spl = BSpline(knots, np.eye(K), DEGREE, extrapolate=False)
    return (spl if nu == 0 else spl.derivative(nu))(np.clip(s, 0.0, 1.0))


def _fit(K: int, s: Array, q: Array) -> Array:
    """(K, n) control points: C0 = C1 = q[0] and C_{K-2} = C_{K-1} = q[-1] (start, end and
    rest held exactly), the rest by least squares on q (len(s), n)."""
    B = _design(K, s)
    C = np.zeros((K, q.shape[1]))
    C[:2], C[-2:] = q[0], q[-1]
    rhs = q - B[:, [0, 1, K - 2, K - 1]] @ C[[0, 1, K - 2, K - 1]]
    A = B[:, 2:-2]
    C[2:-2] = np.linalg.solve(A.T @ A, A.T @ rhs)  # normal equations: A is well conditioned
    return C


def _smoothstep5(u: Array) -> Array:
    """0 to 1 with zero first and second derivatives at both ends (minimum jerk)."""
    return 10 * u**3 - 15 * u**4 + 6 * u**5


# -- arms and limits -----------------------------------------------------------------------


def _arm(rng: np.random.Generator, n: int) -> dict[str, object]:
    reach = rng.uniform(0.8, 1.2)
    shape = np.linspace(1.0, 0.55, n) * rng.uniform(0.85, 1.15, n)
    lengths = np.round(reach * shape / shape.sum(), 4)
    density = np.linspace(6.0, 2.0, n) * rng.uniform(0.8, 1.2, n)  # [kg/m]
    masses = np.round(density * lengths, 3)
    return {
        "lengths": lengths,
        "masses": masses,
        "com_fractions": np.round(rng.uniform(0.4, 0.5, n), 3),
        "link_radius": float(np.round(rng.uniform(0.015, 0.025), 4)),
        "gravity": 9.81,
    }


def _peaks(arm: dict[str, object], q: Array, qd: Array, qdd: Array) -> dict[str, Array]:
    a = planner.PlanarArm(
        arm["lengths"], arm["masses"], com_fractions=arm["com_fractions"], gravity=arm["gravity"]
    )
    tau = planner.inverse_dynamics(a, q, qd, qdd)
    return {
        "qd": np.abs(qd).max(axis=0),
        "qdd": np.abs(qdd).max(axis=0),
        "tau": np.abs(tau).max(axis=0),
    }


def _limits(
    rng: np.random.Generator,
    peaks: dict[str, Array],
    q: Array,
    *,
    torque: bool,
    speed: bool = False,
    ranges: bool = False,
) -> dict[str, Array]:
    n = len(peaks["qdd"])
    lim: dict[str, Array] = {}
    if ranges:
        lim["q_min"] = np.round(q.min(axis=0) - rng.uniform(0.3, 0.8, n), 3)
        lim["q_max"] = np.round(q.max(axis=0) + rng.uniform(0.3, 0.8, n), 3)
    if speed:
        lim["qd_max"] = np.round(np.maximum(peaks["qd"] * rng.uniform(1.3, 1.8, n), 0.5), 3)
    lim["qdd_max"] = np.round(np.maximum(peaks["qdd"] * rng.uniform(1.3, 2.0, n), 1.0), 3)
    if torque:
        lim["tau_max"] = np.round(np.maximum(peaks["tau"] * rng.uniform(1.2, 1.6, n), 0.05), 3)
    return lim


def _p2p_configs(rng: np.random.Generator, lengths: Array) -> tuple[Array, Array]:
    """A start and a goal configuration with the tip at 0.3 to 0.85 of the reach."""
    n, reach = len(lengths), float(np.sum(lengths))
    while True:
        q0 = np.r_[rng.uniform(-1.5, 0.5), rng.uniform(-1.2, 1.2, n - 1)]
        dq = rng.choice([-1.0, 1.0], n) * rng.uniform(0.3, 1.1, n)
        q1 = q0 + dq
        r0, r1 = (np.linalg.norm(_tip(lengths, x)) / reach for x in (q0, q1))
        if (
            0.3 < r0 < 0.85
            and 0.3 < r1 < 0.85
            and np.linalg.norm(_tip(lengths, q0) - _tip(lengths, q1)) > 0.15 * reach
        ):
            return q0, q1


# -- the classes ---------------------------------------------------------------------------


def _p2p(rng: np.random.Generator, name: str, index: int) -> tuple[str, dict[str, object]]:
    n = 3 + index % 5
    arm = _arm(rng, n)
    lengths = arm["lengths"]
    q0, q1 = _p2p_configs(rng, lengths)  # type: ignore[arg-type]
    T = float(np.round(rng.uniform(1.5, 3.0), 2))
    t = np.linspace(0.0, T, FINE)
    q, qd, qdd = _quintic_motion(q0, q1 - q0, np.zeros(n), T, t)
    peaks = _peaks(arm, q, qd, qdd)
    limits = _limits(
        rng, peaks, q, torque=index % 2 == 1, speed=index % 3 == 0, ranges=index % 4 == 2
    )
    goal = _tip(lengths, q1)  # type: ignore[arg-type]
    task = ['type = "point_to_point"', f"q_start = {_vec(q0)}", f"goal = {_vec(goal)}"]
    keys: dict[str, object] = {"objective": "power"}
    keys |= {"basis": "quintic"} if index % 2 == 0 else {"basis": "bspline", "control_points": 8}
    keys["samples"] = 101
    text = _toml(name, T, arm, limits, task, keys)
    return text, {"q_goal": q1.tolist(), "peaks": {k: v.tolist() for k, v in peaks.items()}}


def _shape(rng: np.random.Generator, center: Array, kind: str) -> Array:
    a = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    if kind == "rectangle":
        w, h = rng.uniform(0.02, 0.06, 2)
        p = np.array([[-w, -h], [w, -h], [w, h], [-w, h]])
    elif kind == "triangle":
        ang = np.sort(rng.uniform(0, 2 * np.pi, 3))
        while np.max(np.diff(np.r_[ang, ang[0] + 2 * np.pi])) > 0.75 * 2 * np.pi:
            ang = np.sort(rng.uniform(0, 2 * np.pi, 3))
        r = rng.uniform(0.04, 0.07, 3)
        p = np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
    elif kind == "pentagon":
        ang = np.linspace(0, 2 * np.pi, 6)[:-1] + rng.uniform(-0.2, 0.2, 5)
        r = rng.uniform(0.03, 0.05, 5)
        p = np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
    else:  # an L: two bars of thickness w sharing a corner square; not convex
        a1, a2 = rng.uniform(0.07, 0.14, 2)
        w = rng.uniform(0.025, 0.045)
        p = np.array([[0, 0], [a1, 0], [a1, w], [w, w], [w, a2], [0, a2]]) - [a1 / 3, a2 / 3]
    return np.round(center + p @ R.T, 4)


def _obstacles(rng: np.random.Generator, name: str, index: int) -> tuple[str, dict[str, object]]:
    n = 3 + index % 5
    count = 1 + index % 3
    while True:
        arm = _arm(rng, n)
        lengths = arm["lengths"]
        radius = float(arm["link_radius"])  # type: ignore[arg-type]
        margin = float(np.round(rng.uniform(0.005, 0.01), 4))
        q0, q1 = _p2p_configs(rng, lengths)  # type: ignore[arg-type]
        v = np.zeros(n)
        joints = rng.choice(n, size=min(n, 2), replace=False)
        v[joints] = rng.choice([-1.0, 1.0], len(joints)) * rng.uniform(0.5, 1.0, len(joints))
        T = float(np.round(rng.uniform(2.0, 3.5), 2))
        t = np.linspace(0.0, T, 1001)
        straight = _quintic_motion(q0, q1 - q0, np.zeros(n), T, t)[0]
        detour, dqd, _ = _quintic_motion(q0, q1 - q0, v, T, t)
        # Between grid times a point of the arm moves at most (sum |qd|) reach dt.
        reach = float(np.sum(lengths))  # type: ignore[arg-type]
        drift = float(np.max(np.sum(np.abs(dqd), axis=1))) * reach * (t[1] - t[0]) / 2
        free_sweep = shapely.multilinestrings(_links(lengths, detour).reshape(-1, 2, 2))  # type: ignore[arg-type]
        need = radius + margin + 0.01 + drift
        placed: list[Array] = []
        for _ in range(60 * count):
            if len(placed) == count:
                break
            k = int(rng.integers(300, 701))
            link = int(rng.integers(0, n))
            seg = _links(lengths, straight[k])[link]  # type: ignore[arg-type]
            center = seg[0] + rng.uniform(0.3, 1.0) * (seg[1] - seg[0])
            kind = ("rectangle", "triangle", "pentagon", "L")[int(rng.integers(0, 4))]
            poly = shapely.Polygon(_shape(rng, center, kind))
            if not poly.is_valid or shapely.distance(poly, free_sweep) < need:
                continue
            if shapely.distance(poly, shapely.Point(0.0, 0.0)) < 0.15:
                continue
            if any(shapely.distance(poly, shapely.Polygon(o)) < 0.03 for o in placed):
                continue
            placed.append(np.asarray(poly.exterior.coords)[:-1])
        if len(placed) < count:
            continue
        straight_sweep = _links(lengths, straight).reshape(-1, 2, 2)  # type: ignore[arg-type]
        hits = [
            bool(
                shapely.distance(shapely.Polygon(o), shapely.multilinestrings(straight_sweep))
                < radius
            )
            for o in placed
        ]
        break
    tt = np.linspace(0.0, T, FINE)
    q, qd, qdd = _quintic_motion(q0, q1 - q0, v, T, tt)
    peaks = _peaks(arm, q, qd, qdd)
    limits = _limits(rng, peaks, q, torque=index % 2 == 0)
    goal = _tip(lengths, q1)  # type: ignore[arg-type]
    task = ['type = "point_to_point"', f"q_start = {_vec(q0)}", f"goal = {_vec(goal)}"]
    keys = {"objective": "power", "basis": "bspline", "control_points": 8, "samples": 101}
    keys["margin"] = margin
    text = _toml(name, T, arm, limits, task, keys, placed)
    clear = float(
        shapely.distance(shapely.MultiPolygon([shapely.Polygon(o) for o in placed]), free_sweep)
    )
    return text, {
        "detour": v.tolist(),
        "q_goal": q1.tolist(),
        "witness_clearance": clear - radius - margin,
        "straight_hits": hits,
        "peaks": {k: v.tolist() for k, v in peaks.items()},
    }


def _in_annulus(pts: Array, reach: float) -> bool:
    rho = np.linalg.norm(pts, axis=1) / reach
    return bool(np.all((rho > 0.3) & (rho < 0.8)))


def _path(rng: np.random.Generator, kind: str, reach: float) -> tuple[list[str], Array, Array]:
    """(TOML line of the path, its vertices or fine points, the per-segment split of the
    arc length for the time law)."""
    while True:
        a0 = rng.uniform(-1.2, 1.4)
        p0 = rng.uniform(0.35, 0.75) * reach * np.array([np.cos(a0), np.sin(a0)])
        if kind == "line":
            d = rng.uniform(0, 2 * np.pi)
            p1 = p0 + rng.uniform(0.25, 0.5) * reach * np.array([np.cos(d), np.sin(d)])
            pts = np.round(np.array([p0, p1]), 4)
            fine = pts[0] + np.linspace(0, 1, 400)[:, None] * (pts[1] - pts[0])
            if _in_annulus(fine, reach):
                return (
                    [f'path = {{ type = "line", start = {_vec(pts[0])}, end = {_vec(pts[1])} }}'],
                    pts,
                    pts,
                )
        elif kind == "polyline":
            count = int(rng.integers(3, 5))
            d = rng.uniform(0, 2 * np.pi)
            pts = [p0]
            for _ in range(count - 1):
                pts.append(
                    pts[-1] + rng.uniform(0.2, 0.35) * reach * np.array([np.cos(d), np.sin(d)])
                )
                d += rng.choice([-1.0, 1.0]) * np.radians(rng.uniform(60.0, 120.0))
            pts = np.round(np.array(pts), 4)
            fine = np.concatenate(
                [a + np.linspace(0, 1, 200)[:, None] * (b - a) for a, b in itertools.pairwise(pts)]
            )
            if _in_annulus(fine, reach) and _corners_ok(pts):
                return [f'path = {{ type = "polyline", points = {_pts(pts)} }}'], pts, pts
        else:
            c = rng.uniform(0.35, 0.6) * reach * np.array([np.cos(a0), np.sin(a0)])
            r = float(np.round(rng.uniform(0.12, 0.25) * reach, 4))
            s0 = float(np.round(rng.uniform(-np.pi, np.pi), 4))
            s1 = float(np.round(s0 + rng.choice([-1.0, 1.0]) * rng.uniform(1.0, 3.0), 4))
            c = np.round(c, 4)
            ang = np.linspace(s0, s1, 400)
            fine = c + r * np.stack([np.cos(ang), np.sin(ang)], axis=1)
            if _in_annulus(fine, reach):
                line = (
                    f'path = {{ type = "arc", center = {_vec(c)}, radius = {_num(r)}, '
                    f"start_angle = {_num(s0)}, end_angle = {_num(s1)} }}"
                )
                return [line], np.array([c, [r, 0.0], [s0, s1]]), fine


def _corners_ok(pts: Array) -> bool:
    """Every interior angle between consecutive segments in [60, 120] degrees."""
    for a, b, c in zip(pts[:-2], pts[1:-1], pts[2:], strict=True):
        u, w = a - b, c - b
        ang = np.degrees(np.arccos(np.dot(u, w) / np.linalg.norm(u) / np.linalg.norm(w)))
        if not 60.0 <= ang <= 120.0:
            return False
    return True


def _path_points(kind: str, geo: Array, sigma: Array) -> tuple[Array, Array]:
    """Points at arc lengths sigma (M,) along the path, and the segment boundaries' arc
    lengths (straight pieces; an arc is one piece)."""
    if kind == "arc":
        c, (r, _), (s0, s1) = geo
        sign = 1.0 if s1 > s0 else -1.0
        ang = s0 + sign * sigma / r
        return c + r * np.stack([np.cos(ang), np.sin(ang)], axis=1), np.array(
            [0.0, abs(s1 - s0) * r]
        )
    seg = np.linalg.norm(np.diff(geo, axis=0), axis=1)
    cum = np.r_[0.0, np.cumsum(seg)]
    i = np.clip(np.searchsorted(cum, sigma, side="right") - 1, 0, len(seg) - 1)
    d = np.diff(geo, axis=0) / seg[:, None]
    return geo[i] + (sigma - cum[i])[:, None] * d[i], cum


def _path_distance(kind: str, geo: Array, tip: Array) -> Array:
    if kind == "arc":
        c, (r, _), (s0, s1) = geo
        sign = 1.0 if s1 > s0 else -1.0
        rel = np.mod(sign * (np.arctan2(*(tip - c).T[::-1]) - s0), 2 * np.pi)
        ends = c + r * np.array([[np.cos(s0), np.sin(s0)], [np.cos(s1), np.sin(s1)]])
        d_end = np.min(np.linalg.norm(tip[:, None] - ends, axis=2), axis=1)
        return np.where(rel <= abs(s1 - s0), np.abs(np.linalg.norm(tip - c, axis=1) - r), d_end)
    return shapely.distance(shapely.points(tip), shapely.LineString(geo))


def _progress(kind: str, geo: Array, tip: Array) -> tuple[Array, Array]:
    """Arc length of the nearest path point (M,) [m] and the path's unit tangent there
    (M, 2), for tip points (M, 2)."""
    if kind == "arc":
        c, (r, _), (s0, s1) = geo
        sign = 1.0 if s1 > s0 else -1.0
        rel = np.mod(sign * (np.arctan2(*(tip - c).T[::-1]) - s0), 2 * np.pi)
        rel = np.where(rel > abs(s1 - s0) + np.pi, 0.0, np.minimum(rel, abs(s1 - s0)))
        ang = s0 + sign * rel
        return rel * r, sign * np.stack([-np.sin(ang), np.cos(ang)], axis=1)
    line = shapely.LineString(geo)
    sigma = shapely.line_locate_point(line, shapely.points(tip))
    seg = np.linalg.norm(np.diff(geo, axis=0), axis=1)
    cum = np.r_[0.0, np.cumsum(seg)]
    i = np.clip(np.searchsorted(cum, sigma, side="right") - 1, 0, len(seg) - 1)
    return sigma, (np.diff(geo, axis=0) / seg[:, None])[i]


def _witness_ok(kind: str, geo: Array, lengths: Array, K: int, C: Array, s: Array) -> float | None:
    """The witness's largest corridor deviation [m] if it holds the corridor (within
    WITNESS_CORRIDOR of it on the fine grid s), never backs up along the path by more than
    a fifth of the corridor, and steps forward along the local tangent between the 101 samples (the
    planner's heading rows); else None."""
    tip = _tip(lengths, _design(K, s) @ C)
    dev = float(np.max(_path_distance(kind, geo, tip)))
    sigma, _ = _progress(kind, geo, tip)
    back = float(np.max(np.maximum.accumulate(sigma) - sigma))
    if dev > WITNESS_CORRIDOR * CORRIDOR or back > CORRIDOR / 5:
        return None
    tip_s = _tip(lengths, _design(K, np.linspace(0.0, 1.0, 101)) @ C)
    _, tan = _progress(kind, geo, tip_s)
    if np.any(np.sum(np.diff(tip_s, axis=0) * tan[:-1], axis=1) < 0):
        return None
    return dev


def _refine(lengths: Array, pts: Array, q: Array) -> Array | None:
    """Newton steps (minimum norm) from each row of q (M, n) onto the matching point of pts
    (M, 2), all at once; None unless every point is reached to 1e-12 of the reach."""
    reach = float(np.sum(lengths))
    for _ in range(8):
        e = pts - _tip(lengths, q)
        if np.max(np.linalg.norm(e, axis=1)) < 1e-12 * reach:
            return q
        phi = np.cumsum(q, axis=1)
        gx = np.cumsum((-lengths * np.sin(phi))[:, ::-1], axis=1)[:, ::-1]
        gy = np.cumsum((lengths * np.cos(phi))[:, ::-1], axis=1)[:, ::-1]
        J = np.stack([gx, gy], axis=1)  # (M, 2, n)
        y = np.linalg.solve(J @ J.swapaxes(1, 2), e[..., None])
        q = q + (J.swapaxes(1, 2) @ y)[..., 0]
    return None


def _track(lengths: Array, pts: Array, q0: Array) -> Array | None:
    """Joint angles (M, n) putting the tip at each of ``pts`` (M, 2), continued from q0:
    each step a small null-space pull towards q0's posture, then Newton onto the point;
    None when tracking fails or nears a singularity."""
    out = [q0]
    q = q0
    reach = float(np.sum(lengths))
    for p in pts[1:]:
        J = _jacobian(lengths, q)
        Jp = np.linalg.pinv(J)
        q = _ik(lengths, p, q + 0.01 * (np.eye(len(q)) - Jp @ J) @ (q0 - q))
        if q is None or np.linalg.norm(q - out[-1]) > 0.05:
            return None
        if np.linalg.svd(_jacobian(lengths, q), compute_uv=False)[-1] < 0.05 * reach:
            return None
        out.append(q)
    return np.array(out)


def _fillet(pts: Array) -> tuple[list[tuple], Array]:
    """The polyline with each corner rounded by a circular fillet that stays within
    FILLET_DEVIATION of the polyline: pieces ("line", a, b) and ("arc", centre, radius,
    angle0, angle1), and the arc lengths (pieces + 1,) where they meet. A fillet of radius
    rho at an interior angle alpha comes within rho (1 - sin(alpha / 2)) of the corner's
    segments, at its midpoint."""
    pieces: list[tuple] = []
    cur = pts[0]
    for a, b, c in zip(pts[:-2], pts[1:-1], pts[2:], strict=True):
        u, w = (a - b) / np.linalg.norm(a - b), (c - b) / np.linalg.norm(c - b)
        alpha = np.arccos(np.clip(u @ w, -1.0, 1.0))
        rho = FILLET_DEVIATION / (1 - np.sin(alpha / 2))
        cut = rho / np.tan(alpha / 2)  # from the corner to where the fillet meets a segment
        p1, p2 = b + cut * u, b + cut * w
        bis = (u + w) / np.linalg.norm(u + w)
        centre = b + rho / np.sin(alpha / 2) * bis
        a1 = np.arctan2(*(p1 - centre)[::-1])
        a2 = np.arctan2(*(p2 - centre)[::-1])
        turn = np.pi - alpha
        a2 = a1 + np.sign(np.angle(np.exp(1j * (a2 - a1)))) * turn
        pieces += [("line", cur, p1), ("arc", centre, rho, a1, a2)]
        cur = p2
    pieces.append(("line", cur, pts[-1]))
    lengths = [
        np.linalg.norm(p[2] - p[1]) if p[0] == "line" else p[2] * abs(p[4] - p[3]) for p in pieces
    ]
    return pieces, np.r_[0.0, np.cumsum(lengths)]


def _fillet_points(pieces: list[tuple], cum: Array, sigma: Array) -> Array:
    i = np.clip(np.searchsorted(cum, sigma, side="right") - 1, 0, len(pieces) - 1)
    out = np.empty((len(sigma), 2))
    for k, p in enumerate(pieces):
        m = i == k
        r = sigma[m] - cum[k]
        if p[0] == "line":
            d = (p[2] - p[1]) / np.linalg.norm(p[2] - p[1])
            out[m] = p[1] + r[:, None] * d
        else:
            ang = p[3] + np.sign(p[4] - p[3]) * r / p[2]
            out[m] = p[1] + p[2] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return out


def _sigma(T: float, L: float, tc: Array, t: Array, width: float) -> Array:
    u = t / T
    v = 30 * u**2 * (1 - u) ** 2
    for c in tc:
        v = v * (1 - (1 - DWELL) * np.exp(-(((t - c) / (width * T)) ** 2)))
    sigma = np.r_[0.0, np.cumsum((v[1:] + v[:-1]) / 2 * np.diff(t))]
    return sigma * L / sigma[-1]


def _time_law(T: float, L: float, corners: Array, t: Array) -> Array:
    """Arc length sigma(t) [m] from 0 to L at the times t: a minimum-jerk speed profile
    times a Gaussian dip to DWELL of itself, of width DWELL_WIDTH[corners] T, centred on the
    time the tip passes each of ``corners`` (arc lengths [m]). Those times are solved for
    (Brent's method per corner, Gauss-Seidel over the corners)."""
    width = DWELL_WIDTH[min(len(corners), max(DWELL_WIDTH))]
    tc = corners / L * T
    for _ in range(20):
        old = tc.copy()
        for i in range(len(tc)):

            def miss(x: float, i: int = i) -> float:
                trial = tc.copy()
                trial[i] = x
                return float(np.interp(x, t, _sigma(T, L, trial, t, width))) - corners[i]

            tc[i] = brentq(miss, 1e-6 * T, T * (1 - 1e-6), xtol=1e-12 * T)
        if np.max(np.abs(tc - old), initial=0.0) < 1e-10 * T:
            break
    return _sigma(T, L, tc, t, width)


def _path_case(
    rng: np.random.Generator, name: str, index: int, kind: str
) -> tuple[str, dict[str, object]]:
    n = 3 + index % 3
    K0 = {"line": 8, "arc": 10, "polyline": 14}[kind]
    while True:
        arm = _arm(rng, n)
        lengths = arm["lengths"]
        reach = float(np.sum(lengths))  # type: ignore[arg-type]
        task_line, geo, _ = _path(rng, kind, reach)
        _, cum = _path_points(kind, geo, np.zeros(1))
        L = float(cum[-1])
        corners = len(cum) - 2 if kind == "polyline" else 0
        T = L / rng.uniform(0.15, 0.3) + CORNER_TIME * corners
        T = float(np.round(np.clip(T, 1.5, 4.0 + CORNER_TIME * corners), 2))
        t = np.linspace(0.0, T, FINE)
        if kind == "polyline":
            pieces, fcum = _fillet(geo)
            mid = (fcum[1:-1:2] + fcum[2::2]) / 2  # the fillets' midpoints
            pts = _fillet_points(pieces, fcum, _time_law(T, float(fcum[-1]), mid, t))
        else:
            pts, _ = _path_points(kind, geo, L * _smoothstep5(t / T))
        start = pts[0]
        seed = np.r_[
            np.arctan2(start[1], start[0]) - 0.6,
            rng.choice([-1.0, 1.0]) * rng.uniform(0.4, 1.0, n - 1),
        ]
        q0 = _ik(lengths, start, seed)  # type: ignore[arg-type]
        if q0 is None:
            continue
        coarse = _track(lengths, pts[::TRACK_STRIDE], q0)  # type: ignore[arg-type]
        if coarse is None:
            continue
        q = _refine(lengths, pts, CubicSpline(t[::TRACK_STRIDE], coarse)(t))  # type: ignore[arg-type]
        if q is None:
            continue
        s = t / T
        for K in range(K0, 29):
            C = _fit(K, s, q)
            dev = _witness_ok(kind, geo, lengths, K, C, s)  # type: ignore[arg-type]
            if dev is not None:
                break
        else:
            continue
        qf = _design(K, s) @ C
        qd = _design(K, s, 1) @ C / T
        qdd = _design(K, s, 2) @ C / T**2
        peaks = _peaks(arm, qf, qd, qdd)
        limits = _limits(rng, peaks, qf, torque=index % 2 == 1)
        keys = {
            "objective": "power",
            "basis": "bspline",
            "control_points": K,
            "samples": 101,
            "path_tolerance": CORRIDOR,
        }
        text = _toml(name, T, arm, limits, ['type = "path"', *task_line], keys)
        return text, {
            "q_start": q0.tolist(),
            "witness_deviation": dev,
            "witness_coefficients": C.tolist(),
            "peaks": {k: v.tolist() for k, v in peaks.items()},
        }


def witness_coefficients(case: Case) -> tuple[str, Array]:
    """The case's witness in its own basis: ("quintic", the paper's monomial coefficients
    a..f (6, n) with t in s) or ("bspline", control points (K, n))."""
    scenario = case.scenario()
    T, n = scenario.duration, case.n
    if "witness_coefficients" in case.witness:
        return "bspline", np.asarray(case.witness["witness_coefficients"])
    q0 = np.asarray(scenario.task.q_start)
    dq = np.asarray(case.witness["q_goal"]) - q0
    v = np.asarray(case.witness.get("detour", np.zeros(n)))
    # q0 + dq (10 s^3 - 15 s^4 + 6 s^5) + v 16 (s^2 - 2 s^3 + s^4), s = t / T; highest first.
    powers = np.zeros((6, n))
    powers[5 - 0] = q0
    powers[5 - 2] = 16 * v
    powers[5 - 3] = 10 * dq - 32 * v
    powers[5 - 4] = -15 * dq + 16 * v
    powers[5 - 5] = 6 * dq
    mono = powers / (T ** np.arange(5, -1, -1))[:, None]
    if scenario.options.basis == "quintic":
        return "quintic", mono
    t = np.linspace(0.0, T, 400)
    q = np.stack([np.polyval(mono[:, j], t) for j in range(n)], axis=1)
    return "bspline", _fit(scenario.options.control_points, t / T, q)


def make_case(seed: int, cls: str, index: int) -> Case:
    """Case ``index`` of class ``cls`` for ``seed``."""
    rng = np.random.default_rng([seed, CLASSES.index(cls), index])
    n = 3 + index % (5 if cls in ("p2p", "obstacles") else 3)
    name = f"{cls}-{index:02d}-{n}R"
    if cls == "p2p":
        text, witness = _p2p(rng, name, index)
    elif cls == "obstacles":
        text, witness = _obstacles(rng, name, index)
    else:
        text, witness = _path_case(rng, name, index, cls)
    return Case(name, cls, index, seed, n, text, witness)


def make_cases(seed: int, classes: Iterable[str], per_class: int) -> list[Case]:
    """``per_class`` cases of each of ``classes``, class by class."""
    return [make_case(seed, cls, i) for cls in classes for i in range(per_class)]
