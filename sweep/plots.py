"""Figures of a sweep for a design report, written next to the table (PNG, atomically).

* ``objective_vs_KEY.png`` for each axis: every solved point, the best over the other axes
  at each value (a lower envelope over bins for a random range), the best point starred,
  and the points that were not solved marked along the bottom.
* ``heatmap_A__B.png`` for pairs of axes: in grid mode the best objective over the other
  axes in each cell (annotated; cells with no solved point crossed); in random mode the
  points coloured by objective.
* ``pareto_duration.png`` when ``duration`` is an axis: the objective and the peak power
  against the duration for each design (a combination of the other axes), with each
  design's Pareto front (shorter and cheaper: no other point of the design is both), and
  the best design at each duration.

matplotlib draws them through its Agg canvas directly (no pyplot, so a notebook's own
backend is left alone).
"""

from __future__ import annotations

import itertools
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from planner.fileio import atomic_path

from .labels import axis_label, fmt_value, slug
from .spec import SweepSpec

__all__ = ["pareto_front", "write_plots"]

_DPI = 150
_MAX_DESIGNS = 8
_MAX_PAIRS = 3
_BEST = dict(marker="*", s=180, color="gold", edgecolor="black", linewidth=0.8, zorder=5)


class _Data:
    """The table's columns as arrays."""

    def __init__(self, table: pa.Table, spec: SweepSpec) -> None:
        self.spec = spec
        self.status = np.array(table.column("status").to_pylist(), dtype=object)
        self.solved = self.status == "solved"
        self.objective = _floats(table.column("objective").to_pylist())
        self.peak = _floats(table.column("peak_power_w").to_pylist())
        units = [u for u in table.column("unit").to_pylist() if u]
        self.unit = units[0] if units else ""
        self.values = {c: table.column(c).to_pylist() for c in spec.columns}
        kinds = {a.name: a.kind for a in spec.axes}
        self.numeric = {c: kinds.get(c, "float") in ("int", "float") for c in spec.columns}

    def x(self, key: str) -> tuple[np.ndarray, list[str] | None]:
        """Positions of ``key``'s values, and the tick labels of a categorical key."""
        raw = self.values[key]
        if self.numeric[key]:
            return _floats(raw), None
        labels: list[str] = []
        pos = []
        for v in raw:
            text = fmt_value(v)
            if text not in labels:
                labels.append(text)
            pos.append(labels.index(text))
        return np.array(pos, dtype=float), labels

    @property
    def ylabel(self) -> str:
        return f"objective J [{self.unit}]" if self.unit else "objective J"


def _floats(values: Sequence[Any]) -> np.ndarray:
    return np.array([np.nan if v is None else float(v) for v in values], dtype=float)


def _figure(width: float = 6.4, height: float = 4.4) -> Figure:
    fig = Figure(figsize=(width, height), dpi=_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=_DPI)
    return path


def _log_scale(y: np.ndarray) -> bool:
    y = y[np.isfinite(y) & (y > 0)]
    return len(y) > 1 and y.max() / y.min() > 30


def _style(ax: Any) -> None:
    ax.grid(True, which="major", alpha=0.3)
    ax.grid(True, which="minor", alpha=0.1)
    ax.spines[["top", "right"]].set_visible(False)


def _mark_failures(ax: Any, x: np.ndarray, failed: np.ndarray) -> Line2D | None:
    if not failed.any():
        return None
    trans = ax.get_xaxis_transform()
    (h,) = ax.plot(
        x[failed],
        np.full(failed.sum(), 0.02),
        "x",
        color="tab:red",
        transform=trans,
        markersize=6,
        clip_on=False,
        label=f"not solved ({int(failed.sum())})",
    )
    return h


def _objective_vs(d: _Data, key: str, out: Path) -> Path:
    x, labels = d.x(key)
    y, ok = d.objective, d.solved & np.isfinite(d.objective)
    fig = _figure()
    ax = fig.add_subplot()
    others = len(d.spec.axes) > 1
    ax.scatter(
        x[ok],
        y[ok],
        s=14 if others else 30,
        color="0.55" if others else "tab:blue",
        alpha=0.6 if others else 1.0,
        linewidths=0,
        label="solved points" if others else "solved",
        zorder=2,
    )
    axis = next(a for a in d.spec.axes if a.name == key)
    if axis.values is not None:
        xs = np.unique(x[ok])
        best = [y[ok][x[ok] == v].min() for v in xs]
        label = "best over the other axes" if others else None
        ax.plot(
            xs, best, "-o", color="tab:blue", markersize=5, linewidth=1.6, label=label, zorder=3
        )
    elif ok.sum() >= 10:
        edges = np.quantile(x[ok], np.linspace(0, 1, 11))
        mid, low = [], []
        for a, b in itertools.pairwise(edges):
            sel = ok & (x >= a) & (x <= b)
            if sel.any():
                mid.append(0.5 * (a + b))
                low.append(y[sel].min())
        label = "lowest per tenth of the points"
        ax.plot(mid, low, "-", color="tab:blue", linewidth=1.8, label=label, zorder=3)
    if ok.any():
        i = int(np.nanargmin(np.where(ok, y, np.nan)))
        ax.scatter([x[i]], [y[i]], label=f"best: J = {y[i]:.4g}", **_BEST)
    _mark_failures(ax, x, ~d.solved)
    if labels is not None:
        ax.set_xticks(range(len(labels)), labels, rotation=20 if len(labels) > 3 else 0)
    if _log_scale(y[ok]):
        ax.set_yscale("log")
    ax.set_xlabel(axis_label(key))
    ax.set_ylabel(d.ylabel)
    ax.set_title(f"{d.spec.name}: objective against {key}", fontsize=11)
    _derived_note(fig, d.spec)
    _style(ax)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, frameon=False)
    return _save(fig, out / f"objective_vs_{slug(key)}.png")


def _heatmap(d: _Data, a: str, b: str, out: Path) -> Path:
    xa, la = d.x(a)
    xb, lb = d.x(b)
    ok = d.solved & np.isfinite(d.objective)
    y = d.objective
    fig = _figure(6.4, 5.0)
    ax = fig.add_subplot()
    positive = y[ok] > 0
    norm = (
        LogNorm(y[ok].min(), y[ok].max())
        if ok.any() and positive.all() and _log_scale(y[ok])
        else Normalize(*(np.nanmin(y[ok]), np.nanmax(y[ok])) if ok.any() else (0, 1))
    )
    if d.spec.mode == "grid":
        ua, ub = np.unique(xa), np.unique(xb)
        grid = np.full((len(ub), len(ua)), np.nan)
        for i, vb in enumerate(ub):
            for j, va in enumerate(ua):
                sel = ok & (xa == va) & (xb == vb)
                if sel.any():
                    grid[i, j] = y[sel].min()
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis", norm=norm)
        for i, j in itertools.product(range(len(ub)), range(len(ua))):
            if np.isfinite(grid[i, j]):
                if grid.size <= 144:
                    shade = norm(grid[i, j])
                    ax.text(
                        j,
                        i,
                        _cell_text(grid[i, j]),
                        ha="center",
                        va="center",
                        fontsize=7 if grid.size <= 64 else 5.5,
                        color="black" if shade > 0.6 else "white",
                    )
            else:
                ax.text(j, i, "\u00d7", ha="center", va="center", color="tab:red", fontsize=12)
        if np.isfinite(grid).any():
            i, j = np.unravel_index(np.nanargmin(grid), grid.shape)
            ax.add_patch(_box(j, i))
        ax.set_xticks(
            range(len(ua)),
            la if la is not None else [fmt_value(v) for v in ua],
            rotation=45 if len(ua) > 6 else 0,
        )
        ax.set_yticks(range(len(ub)), lb if lb is not None else [fmt_value(v) for v in ub])
        others = [c.name for c in d.spec.axes if c.name not in (a, b)]
        note = f" (best over {', '.join(others)})" if others else ""
        title = f"{d.spec.name}: best objective in each cell{note}"
        if any(np.isnan(grid).ravel()):
            title += "; \u00d7: no solved point"
    else:
        im = ax.scatter(xa[ok], xb[ok], c=y[ok], s=18, cmap="viridis", norm=norm, linewidths=0)
        bad = ~d.solved
        if bad.any():
            ax.scatter(
                xa[bad],
                xb[bad],
                marker="x",
                s=14,
                color="tab:red",
                label=f"not solved ({int(bad.sum())})",
            )
            ax.legend(fontsize=8, frameon=False, loc="upper right")
        if ok.any():
            k = int(np.nanargmin(np.where(ok, y, np.nan)))
            ax.scatter([xa[k]], [xb[k]], **_BEST)
        title = f"{d.spec.name}: objective of each point"
        if la is not None:
            ax.set_xticks(range(len(la)), la)
        if lb is not None:
            ax.set_yticks(range(len(lb)), lb)
    fig.colorbar(im, ax=ax, label=d.ylabel)
    _derived_note(fig, d.spec)
    ax.set_xlabel(axis_label(a))
    ax.set_ylabel(axis_label(b))
    ax.set_title(title, fontsize=10)
    return _save(fig, out / f"heatmap_{slug(a)}__{slug(b)}.png")


def _derived_note(fig: Figure, spec: SweepSpec) -> None:
    """The derived keys' expressions under the figure, wrapped to its width."""
    if spec.derived:
        text = "derived: " + "; ".join(f"{x.name} = {x.expression.text}" for x in spec.derived)
        width = int(fig.get_figwidth() * 17)
        fig.supxlabel(textwrap.fill(text, width), fontsize=7, color="0.35")


def _cell_text(v: float) -> str:
    return f"{v:.0f}" if 100 <= abs(v) < 1e5 else f"{v:.3g}"


def _box(j: float, i: float) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="gold", linewidth=2.5)


def pareto_front(t: np.ndarray, j: np.ndarray) -> np.ndarray:
    """A boolean mask of the points not dominated when both ``t`` and ``j`` are to be
    small (no other point has t' <= t and j' <= j with one of them strictly smaller)."""
    order = np.lexsort((j, t))
    keep = np.zeros(len(t), dtype=bool)
    best = np.inf
    for k in order:
        if j[k] < best:
            keep[k] = True
            best = j[k]
    return keep


def _pareto(d: _Data, out: Path) -> Path:
    t = _floats(d.values["duration"])
    ok = d.solved & np.isfinite(d.objective) & np.isfinite(t)
    others = [a.name for a in d.spec.axes if a.name != "duration"]
    designs: dict[tuple[str, ...], np.ndarray] = {}
    for i in range(len(t)):
        key = tuple(f"{k} = {fmt_value(d.values[k][i])}" for k in others)
        designs.setdefault(key, np.zeros(len(t), dtype=bool))[i] = True
    fig = _figure(11.0, 4.6)
    ax_j, ax_p = fig.subplots(1, 2, sharex=True)
    per_design = len(designs) <= _MAX_DESIGNS and all(m.sum() >= 2 for m in designs.values())
    if per_design:
        ranked = sorted(
            designs, key=lambda k: np.min(np.where(ok & designs[k], d.objective, np.inf))
        )
        colors = [f"C{k}" for k in range(len(ranked))]
        for key, color in zip(ranked, colors, strict=True):
            m = designs[key] & ok
            if not m.any():
                continue
            label = ", ".join(key) if key else "the base design"
            idx = np.flatnonzero(m)[np.argsort(t[m])]
            front = pareto_front(t[idx], d.objective[idx])
            ax_j.plot(t[idx], d.objective[idx], "-", color=color, linewidth=1.4, label=label)
            ax_j.scatter(t[idx][front], d.objective[idx][front], color=color, s=22, zorder=3)
            ax_j.scatter(
                t[idx][~front],
                d.objective[idx][~front],
                facecolor="white",
                edgecolor=color,
                s=22,
                zorder=3,
            )
            ax_p.plot(t[idx], d.peak[idx], "-o", color=color, markersize=4, linewidth=1.4)
        ts = np.unique(t[ok])
        best = [np.nanmin(np.where(ok & (t == v), d.objective, np.nan)) for v in ts]
        ax_j.plot(
            ts,
            best,
            color="black",
            linewidth=5,
            alpha=0.15,
            solid_capstyle="round",
            label="best design at each duration",
            zorder=1,
        )
    else:
        front = np.zeros(len(t), dtype=bool)
        idx = np.flatnonzero(ok)
        front[idx] = pareto_front(t[idx], d.objective[idx])
        ax_j.scatter(
            t[ok], d.objective[ok], s=10, color="0.55", linewidths=0, label="solved points"
        )
        ax_p.scatter(t[ok], d.peak[ok], s=10, color="0.55", linewidths=0)
        f = np.flatnonzero(front)[np.argsort(t[front])]
        ax_j.step(
            t[f],
            d.objective[f],
            where="post",
            color="tab:blue",
            linewidth=1.6,
            label=f"Pareto front ({len(f)} points)",
        )
        ax_j.scatter(t[f], d.objective[f], color="tab:blue", s=18, zorder=3)
    fail = ~d.solved
    _mark_failures(ax_j, t, fail)
    for ax, ylabel in ((ax_j, d.ylabel), (ax_p, "peak power [W]")):
        ax.set_xlabel(axis_label("duration"))
        ax.set_ylabel(ylabel)
        _style(ax)
    if _log_scale(d.objective[ok]):
        ax_j.set_yscale("log")
    ax_j.set_title(
        "objective against duration (filled: each design's Pareto front)"
        if per_design
        else "objective against duration, Pareto front of all points",
        fontsize=10,
    )
    ax_p.set_title("peak mechanical power, max over t of sum_i |qd_i tau_i|", fontsize=10)
    ax_j.legend(fontsize=7.5, frameon=False)
    fig.suptitle(f"{d.spec.name}: power against duration", fontsize=12)
    _derived_note(fig, d.spec)
    return _save(fig, out / "pareto_duration.png")


def write_plots(table: pa.Table, spec: SweepSpec, out_dir: str | Path) -> list[Path]:
    """Write the figures of the module docstring into ``out_dir``; returns their paths."""
    out = Path(out_dir)
    if table.num_rows == 0:
        return []
    d = _Data(table, spec)
    paths = [_objective_vs(d, a.name, out) for a in spec.axes]
    pairs = [
        (a.name, b.name) for a, b in itertools.combinations(spec.axes, 2) if spec.mode != "zip"
    ][:_MAX_PAIRS]
    paths += [_heatmap(d, a, b, out) for a, b in pairs]
    if "duration" in d.values and any(a.name == "duration" for a in spec.axes):
        paths.append(_pareto(d, out))
    return paths
