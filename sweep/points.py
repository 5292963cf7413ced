"""The points of a sweep, generated lazily, each a full scenario with a stable hash.

Grid mode walks the product of the axes (the last axis fastest), zip mode walks them in
lockstep, random mode draws point ``i`` from its own generator seeded with ``(seed, i)``,
so a point does not depend on how many are drawn or in which order they run. A point's
``scenario_hash`` is the SHA-256 of the canonical form of its scenario data (without the
scenario's ``name``): the same scenario has the same hash in every run, whichever sweep
file or executor produced it.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import SweepError
from .keys import get_value, set_value
from .spec import SweepSpec
from .tomltext import canonical, dumps

__all__ = ["Point", "generate_points", "scenario_hash"]


@dataclass(frozen=True)
class Point:
    """One point of a sweep.

    Attributes:
        index: its place in the sweep (0-based, generation order).
        values: column name -> value, for every axis and derived key (a derived key that
            could not be computed is None).
        text: the point's scenario as TOML (read by :func:`planner.parse_scenario`).
        scenario_hash: 64 hex digits, see the module docstring.
        error: why the point is invalid before it is loaded (a derived key that divides by
            zero, ...); empty otherwise.
    """

    index: int
    values: dict[str, Any]
    text: str
    scenario_hash: str
    error: str = ""


def scenario_hash(data: dict[str, Any]) -> str:
    """The hash of scenario data (its ``name`` left out)."""
    body = {k: v for k, v in data.items() if k != "name"}
    return hashlib.sha256(canonical(body).encode()).hexdigest()


def _assignments(spec: SweepSpec) -> Iterator[tuple[Any, ...]]:
    axes = spec.axes
    if spec.mode == "grid":
        yield from itertools.product(*(a.values or () for a in axes))
    elif spec.mode == "zip":
        yield from zip(*(a.values or () for a in axes), strict=True)
    else:
        for i in range(spec.samples):
            rng = np.random.default_rng([spec.seed, i])
            row = []
            for a in axes:
                if a.values is None:
                    row.append(float(rng.uniform(a.low, a.high)))
                else:
                    row.append(a.values[int(rng.integers(len(a.values)))])
            yield tuple(row)


def generate_points(spec: SweepSpec) -> Iterator[Point]:
    """Every point of ``spec``, one at a time (memory independent of the sweep's size)."""
    by_name = {d.name: d for d in spec.derived}
    for index, assignment in enumerate(_assignments(spec)):
        data = spec.base_copy()
        values: dict[str, Any] = {}
        for axis, value in zip(spec.axes, assignment, strict=True):
            set_value(data, axis.key, copy.deepcopy(value))
            values[axis.name] = value
        errors = []
        for name in spec.order:
            d = by_name[name]
            failed = [k.text for k in d.expression.keys if values.get(k.text, 0) is None]
            if failed:
                errors.append(f'derived."{name}": needs {", ".join(failed)}, which failed')
                values[name] = None
                continue
            try:
                value = d.expression.evaluate(lambda k, data=data: get_value(data, k))
            except (ArithmeticError, TypeError, SweepError) as exc:
                errors.append(f'derived."{name}" = {d.expression.text}: {exc}')
                values[name] = None
                continue
            set_value(data, d.key, value)
            values[name] = value
        ordered = {c: values[c] for c in spec.columns}
        if errors:
            # No scenario to load: hash what defines the point (base and axis values).
            marker = {"data": data, "invalid": [d for d in spec.order if values[d] is None]}
            digest = hashlib.sha256(canonical(marker).encode()).hexdigest()
            yield Point(index, ordered, "", digest, "; ".join(errors))
        else:
            yield Point(index, ordered, dumps(data), scenario_hash(data))
