"""Helpers shared by the tests: random arms and states, hypothesis strategies."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from hypothesis import strategies as st

from planner import PlanarArm

ROOT = Path(__file__).resolve().parent.parent


def random_arm(rng: np.random.Generator, n: int, **overrides) -> PlanarArm:
    """An arm with link lengths 0.05-1 m, masses 0.2-5 kg, any COM fraction, inertias from
    zero to twice the uniform rod's, a random base and gravity 9.81."""
    lengths = rng.uniform(0.05, 1.0, n)
    masses = rng.uniform(0.2, 5.0, n)
    params = dict(
        lengths=lengths,
        masses=masses,
        com_fractions=rng.uniform(0.0, 1.0, n),
        inertias=rng.uniform(0.0, 2.0, n) * masses * lengths**2 / 12,
        base=rng.uniform(-1, 1, 2),
        gravity=9.81,
    )
    params.update(overrides)
    return PlanarArm(**params)


def random_states(
    rng: np.random.Generator, n: int, N: int, speed: float = 3.0, accel: float = 10.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """N states: q uniform on [-pi, pi], |qd| <= speed rad/s, |qdd| <= accel rad/s^2."""
    return (
        rng.uniform(-np.pi, np.pi, (N, n)),
        rng.uniform(-speed, speed, (N, n)),
        rng.uniform(-accel, accel, (N, n)),
    )


@st.composite
def arms_and_states(draw, n_min: int = 1, n_max: int = 8, N: int = 5):
    """(arm, q, qd, qdd) with a random arm of n_min..n_max links and N random states."""
    n = draw(st.integers(n_min, n_max))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    gravity = draw(st.sampled_from([0.0, 9.81, 1.62]))
    arm = random_arm(rng, n, gravity=gravity)
    return (arm, *random_states(rng, n, N))


def _toml_char(c: str) -> str:
    """A character inside a TOML basic string."""
    if c in '"\\':
        return "\\" + c
    if ord(c) < 32 or ord(c) == 127:
        return f"\\u{ord(c):04x}"
    return c


def toml_dumps(data: dict) -> str:
    """A minimal TOML writer for test scenarios: scalars, lists of scalars or of lists,
    inline tables for dicts inside a table, tables and arrays of tables at the top."""

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int):
            return str(v)
        if isinstance(v, float):
            if v != v:
                return "nan"
            if v in (float("inf"), float("-inf")):
                return "inf" if v > 0 else "-inf"
            return repr(v)
        if isinstance(v, str):
            return '"' + "".join(_toml_char(c) for c in v) + '"'
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        raise TypeError(type(v))

    lines: list[str] = []

    def table(prefix: str, d: dict) -> None:
        subs = []
        for k, v in d.items():
            if isinstance(v, dict) and prefix.count(".") < 1 and k in ("limits",):
                subs.append((k, v))
            else:
                lines.append(f"{k} = {value(v)}")
        for k, v in subs:
            lines.append(f"[{prefix}.{k}]")
            table(f"{prefix}.{k}", v)

    top_tables = []
    for k, v in data.items():
        if isinstance(v, dict) or (
            isinstance(v, list) and v and all(isinstance(x, dict) for x in v)
        ):
            top_tables.append((k, v))
        else:
            lines.append(f"{k} = {value(v)}")
    for k, v in top_tables:
        if isinstance(v, list):
            for item in v:
                lines.append(f"[[{k}]]")
                table(k, item)
        else:
            lines.append(f"[{k}]")
            table(k, v)
    return "\n".join(lines) + "\n"


def directional_difference(f, x, dx, h: float):
    """Central difference of ``f`` at ``x`` along ``dx`` with step ``h``:
    ``(f(x + h dx) - f(x - h dx)) / 2h``. Truncation error ~ h^2 |f'''| / 6, round-off
    ~ eps |f| / h."""
    return (f(x + h * dx) - f(x - h * dx)) / (2 * h)


def central_jacobian(f, x, h: float):
    """(..., len(x)) the Jacobian of ``f`` at the vector ``x`` by central differences of
    step ``h`` along each coordinate (last axis)."""
    x = np.asarray(x, dtype=float)
    return np.stack([directional_difference(f, x, e, h) for e in np.eye(len(x))], axis=-1)


def one_sided_jacobians(f, x, h: float):
    """(forward, backward) difference Jacobians of ``f`` at ``x``, each (..., len(x)). Where
    ``f`` has a kink within h of x they differ by O(1) instead of O(h): how a test tells a
    row that switches its active piece from a wrong derivative."""
    x = np.asarray(x, dtype=float)
    f0 = f(x)
    fwd = np.stack([(f(x + h * e) - f0) / h for e in np.eye(len(x))], axis=-1)
    bwd = np.stack([(f0 - f(x - h * e)) / h for e in np.eye(len(x))], axis=-1)
    return fwd, bwd
