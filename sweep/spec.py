"""Sweep files: what to vary in a base scenario, read and checked before any plan runs.

A sweep file (TOML) names a base scenario, a mode and the axes to vary::

    base = "../scenarios/shelf_reach.toml"   # relative to the sweep file
    name = "shelf_link_split"                # default: the file's stem
    mode = "grid"                            # grid (product), zip (lockstep) or random
    samples = 200                            # random mode only
    seed = 1                                 # random mode only (default 0)
    save_trajectories = false                # write each plan's .npz next to the table

    [axes]
    "arm.lengths[0]" = [0.30, 0.35, 0.40]            # a list of values
    duration = { start = 1.5, stop = 4.0, num = 6 }  # evenly spaced, both ends included
    "arm.masses[2]" = { low = 0.5, high = 2.0 }      # random mode: uniform on [low, high]

    [derived]
    "arm.lengths[1]" = "1.0 - arm.lengths[0] - arm.lengths[2]"

Every problem raises :class:`~sweep.errors.SweepError` naming the key. In random mode a
list (or evenly spaced set) is drawn from uniformly, a range uniformly on [low, high].
"""

from __future__ import annotations

import copy
import difflib
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

import planner
import validate

from .errors import SweepError
from .expr import Expression, evaluation_order, parse_expression
from .keys import Key, get_value, parse_key, set_value
from .tomltext import dumps

__all__ = ["Axis", "Derived", "SweepSpec", "load_sweep", "parse_sweep"]

_TOP = ("base", "name", "mode", "samples", "seed", "axes", "derived", "save_trajectories")
MODES = ("grid", "zip", "random")
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}")
#: Largest number of points a sweep may have (beyond it the file is refused).
MAX_POINTS = 10_000_000


@dataclass(frozen=True)
class Axis:
    """One swept key: its discrete ``values`` or, in random mode only, a uniform range
    [``low``, ``high``]. ``kind`` is the column type: ``int``, ``float``, ``bool``,
    ``str``, ``list`` (of numbers) or ``json`` (anything else, stored as JSON text)."""

    key: Key
    values: tuple[Any, ...] | None
    low: float | None = None
    high: float | None = None
    kind: str = "float"

    @property
    def name(self) -> str:
        return self.key.text

    def first(self) -> Any:
        return self.values[0] if self.values is not None else self.low


@dataclass(frozen=True)
class Derived:
    """A key computed from others by ``expression`` (a float column)."""

    key: Key
    expression: Expression

    @property
    def name(self) -> str:
        return self.key.text


@dataclass(frozen=True, eq=False)
class SweepSpec:
    """A checked sweep.

    Attributes:
        name: the sweep's name (safe as a folder name). path: the sweep file, if any.
        base_path: the base scenario file; base_text its TOML; base_data its parsed data
            (copied for every point, never changed).
        mode: ``grid``, ``zip`` or ``random``; samples and seed: random mode's.
        axes: in file order; derived: in file order; order: derived names in evaluation
            order.
        save_trajectories: write every plan's trajectory file.
    """

    name: str
    path: Path | None
    base_path: Path
    base_text: str
    base_data: dict[str, Any]
    mode: Literal["grid", "zip", "random"]
    samples: int
    seed: int
    axes: tuple[Axis, ...]
    derived: tuple[Derived, ...]
    order: tuple[str, ...]
    save_trajectories: bool = False

    @property
    def columns(self) -> tuple[str, ...]:
        """The key columns of the results table, as written in the sweep file."""
        return tuple(a.name for a in self.axes) + tuple(d.name for d in self.derived)

    def count(self) -> int:
        """The number of points."""
        if self.mode == "random":
            return self.samples
        sizes = [len(a.values or ()) for a in self.axes]
        return math.prod(sizes) if self.mode == "grid" else sizes[0]

    def base_copy(self) -> dict[str, Any]:
        return copy.deepcopy(self.base_data)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _finite(v: Any, where: str) -> float:
    if not _is_number(v) or not math.isfinite(v):
        raise SweepError(f"{where} must be a finite number, got {v!r}")
    return float(v)


def _kind(values: tuple[Any, ...], where: str) -> str:
    if all(isinstance(v, bool) for v in values):
        return "bool"
    if all(type(v) is int for v in values):
        return "int"
    if all(_is_number(v) for v in values):
        return "float"
    if all(isinstance(v, str) for v in values):
        return "str"
    if all(isinstance(v, list) and all(_is_number(x) for x in v) for v in values):
        return "list"
    if any(isinstance(v, bool) for v in values) and any(_is_number(v) for v in values):
        raise SweepError(f"{where}: values mix booleans and numbers")
    return "json"


def _axis(key: Key, raw: Any, mode: str, where: str) -> Axis:
    if isinstance(raw, list):
        if not raw:
            raise SweepError(f"{where}: the list of values is empty")
        for i, v in enumerate(raw):
            if isinstance(v, float) and not math.isfinite(v):
                raise SweepError(f"{where}[{i}] must be finite, got {v!r}")
        values = tuple(raw)
        return Axis(key, values, kind=_kind(values, where))
    if isinstance(raw, dict) and set(raw) == {"start", "stop", "num"}:
        start = _finite(raw["start"], f"{where}.start")
        stop = _finite(raw["stop"], f"{where}.stop")
        num = raw["num"]
        if type(num) is not int or num < 1:
            raise SweepError(f"{where}.num must be an integer >= 1, got {num!r}")
        values = tuple(float(x) for x in np.linspace(start, stop, num))
        return Axis(key, values, kind="float")
    if isinstance(raw, dict) and set(raw) == {"low", "high"}:
        if mode != "random":
            raise SweepError(
                f'{where}: a range {{ low, high }} needs mode = "random"; in {mode} mode '
                "give a list of values or { start, stop, num }"
            )
        low = _finite(raw["low"], f"{where}.low")
        high = _finite(raw["high"], f"{where}.high")
        if not low < high:
            raise SweepError(f"{where}: low must be < high, got low = {low!r}, high = {high!r}")
        return Axis(key, None, low, high, kind="float")
    raise SweepError(
        f"{where} must be a list of values, {{ start, stop, num }} or, in random mode, "
        f"{{ low, high }}; got {raw!r}"
    )


def _table(raw: Any, where: str) -> dict[str, Any]:
    if not isinstance(raw, dict):
        raise SweepError(f"{where} must be a table, got {raw!r}")
    return raw


def parse_sweep(text: str, path: str | Path | None = None, name: str | None = None) -> SweepSpec:
    """A sweep from its TOML ``text``; ``base`` is relative to ``path``'s folder (to the
    working folder without a path)."""
    data = _top_level(text)
    file = Path(path) if path is not None else None
    sweep_name = _sweep_name(data, file, name)
    mode = _mode(data)
    samples, seed = _random_settings(data, mode)
    save = data.get("save_trajectories", False)
    if not isinstance(save, bool):
        raise SweepError(f"save_trajectories must be true or false, got {save!r}")
    base_path, base_text, base_data = _base(data, file)
    axes = _axes(data, mode)
    derived = _derived(data)
    _check_overlaps(axes, derived)
    order = evaluation_order({d.name: d.expression for d in derived}, "derived")
    spec = SweepSpec(
        sweep_name,
        file,
        base_path,
        base_text,
        base_data,
        mode,
        samples,
        seed,
        axes,
        derived,
        tuple(order),
        save,
    )
    if spec.count() > MAX_POINTS:
        raise SweepError(f"axes: {spec.count()} points is more than the {MAX_POINTS} allowed")
    _probe(spec)
    return spec


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file; messages start with the file's path."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SweepError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"{p}: cannot read: {exc}") from None
    try:
        return parse_sweep(text, p)
    except SweepError as exc:
        raise SweepError(f"{p}: {exc}") from None


def _top_level(text: str) -> dict[str, Any]:
    """The sweep file's TOML ``text`` decoded, refused when invalid or with a top-level key
    not in ``_TOP`` (naming the closest known one)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"invalid TOML: {exc}") from None
    for k in data:
        if k not in _TOP:
            hint = difflib.get_close_matches(k, _TOP, n=1)
            did = f"; did you mean '{hint[0]}'?" if hint else ""
            known = ", ".join(_TOP)
            raise SweepError(f"unknown key '{k}' at the top level{did or ';'} known keys: {known}")
    return data


def _sweep_name(data: dict[str, Any], file: Path | None, name: str | None) -> str:
    """The sweep's ``name`` key, else ``name``, else the file's stem, else 'sweep'; refused
    unless it matches ``_NAME``."""
    sweep_name = data.get("name", name or (file.stem if file else "sweep"))
    if not isinstance(sweep_name, str) or not _NAME.fullmatch(sweep_name):
        raise SweepError(
            f"name must be 1-100 letters, digits, '_', '.' or '-' (starting with a letter or "
            f"digit), got {sweep_name!r}"
        )
    return sweep_name


def _mode(data: dict[str, Any]) -> Literal["grid", "zip", "random"]:
    """The ``mode`` key, one of ``MODES`` (default 'grid')."""
    mode = data.get("mode", "grid")
    if mode not in MODES:
        raise SweepError(f"mode must be one of {', '.join(repr(m) for m in MODES)}, got {mode!r}")
    return mode


def _axes(data: dict[str, Any], mode: str) -> tuple[Axis, ...]:
    """The ``[axes]`` table's axes in file order: at least one, and in zip mode all with as
    many values."""
    axes_raw = _table(data.get("axes"), "axes") if "axes" in data else {}
    if not axes_raw:
        raise SweepError("axes: give at least one key to vary, e.g. [axes] duration = [1.0, 2.0]")
    axes = tuple(
        _axis(parse_key(k, f'axes."{k}"'), v, mode, f'axes."{k}"') for k, v in axes_raw.items()
    )
    if mode == "zip":
        lengths = {a.name: len(a.values or ()) for a in axes}
        if len(set(lengths.values())) > 1:
            sizes = ", ".join(f'"{k}" {n}' for k, n in lengths.items())
            raise SweepError(f"axes: in zip mode every axis needs as many values ({sizes})")
    return axes


def _derived(data: dict[str, Any]) -> tuple[Derived, ...]:
    """The ``[derived]`` table's keys and their expressions, in file order (none without
    the table)."""
    derived_raw = _table(data.get("derived"), "derived") if "derived" in data else {}
    return tuple(
        Derived(parse_key(k, f'derived."{k}"'), parse_expression(v, f'derived."{k}"'))
        for k, v in derived_raw.items()
    )


def _random_settings(data: dict[str, Any], mode: str) -> tuple[int, int]:
    if mode != "random":
        for k in ("samples", "seed"):
            if k in data:
                raise SweepError(f'{k} is for mode = "random" only (mode is {mode!r})')
        return 0, 0
    samples = data.get("samples")
    if samples is None:
        raise SweepError('samples is required in mode = "random" (the number of points)')
    if type(samples) is not int or not 1 <= samples <= MAX_POINTS:
        raise SweepError(f"samples must be an integer in [1, {MAX_POINTS}], got {samples!r}")
    seed = data.get("seed", 0)
    if type(seed) is not int or seed < 0:
        raise SweepError(f"seed must be an integer >= 0, got {seed!r}")
    return samples, seed


def _base(data: dict[str, Any], file: Path | None) -> tuple[Path, str, dict[str, Any]]:
    base = data.get("base")
    if not isinstance(base, str) or not base:
        raise SweepError("base is required: the scenario file to vary, relative to the sweep file")
    base_path = (file.parent if file is not None else Path()) / base
    try:
        text = base_path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SweepError(f"base: {base_path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(f"base: {base_path}: cannot read: {exc}") from None
    try:
        validate.parse_scenario(text, name=base_path.stem, source_path=str(base_path))
    except planner.ArmplanError as exc:
        raise SweepError(f"base: {base_path}: {exc}") from None
    return base_path, text, tomllib.loads(text)


def _check_overlaps(axes: tuple[Axis, ...], derived: tuple[Derived, ...]) -> None:
    named = [(f'axes."{a.name}"', a.key) for a in axes] + [
        (f'derived."{d.name}"', d.key) for d in derived
    ]
    for i, (wa, ka) in enumerate(named):
        if ka.parts == ("name",):
            raise SweepError(f"{wa}: the scenario's name is not a design parameter")
        for wb, kb in named[:i]:
            if ka.overlaps(kb):
                raise SweepError(f"{wa} and {wb} set the same value")


def _probe(spec: SweepSpec) -> None:
    """Build the first point and check that every key is one the loader knows and that
    every derived expression reads numbers; a point's own values may still be invalid
    (that point becomes an ``invalid`` row), but a misspelt key is the file's fault."""
    data = spec.base_copy()
    for a in spec.axes:
        try:
            set_value(data, a.key, a.first())
        except SweepError as exc:
            raise SweepError(f'axes."{a.name}": {exc}') from None
    by_name = {d.name: d for d in spec.derived}
    for name in spec.order:
        d = by_name[name]
        where = f'derived."{name}"'
        for k in d.expression.keys:
            try:
                value = get_value(data, k)
            except SweepError as exc:
                raise SweepError(f"{where}: {exc}") from None
            if not _is_number(value):
                raise SweepError(f"{where}: {k.text} is {value!r}, not a number")
        try:
            value = d.expression.evaluate(lambda k: get_value(data, k))
        except (ArithmeticError, TypeError):
            value = 1.0  # the value is a point's problem; here only the keys are checked
        try:
            set_value(data, d.key, value)
        except SweepError as exc:
            raise SweepError(f"{where}: {exc}") from None
    try:
        validate.parse_scenario(dumps(data), name=spec.name, source_path=str(spec.base_path))
    except planner.ArmplanError as exc:
        message = str(exc)
        if message.startswith("unknown key"):
            bad = message.split("'")[1] if "'" in message else ""
            culprit = next(
                (
                    f'{"axes" if isinstance(x, Axis) else "derived"}."{x.name}"'
                    for x in (*spec.axes, *spec.derived)
                    if bad in x.key.parts
                ),
                "a key",
            )
            raise SweepError(f"{culprit} is not a scenario key: {message}") from None
