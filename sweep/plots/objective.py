"""``objective_vs_KEY.png``: the objective against one axis, with the best over the other
axes at each value (or, for a random range, the lowest in each tenth of the points)."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np

from ..labels import axis_label, slug
from ..spec import Axis
from .figure import BEST, PlotData, derived_note, figure, log_scale, mark_failures, save, style

__all__ = ["objective_vs"]


def objective_vs(d: PlotData, key: str, out: Path) -> Path:
    """Draw and write ``out/objective_vs_KEY.png``; returns its path."""
    x, labels = d.x(key)
    y, ok = d.objective, d.ok
    fig = figure()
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
    _lowest(ax, axis, x, y, ok, others)
    if ok.any():
        i = int(np.nanargmin(np.where(ok, y, np.nan)))
        ax.scatter([x[i]], [y[i]], label=f"best: J = {y[i]:.4g}", **BEST)
    mark_failures(ax, x, ~d.solved)
    if labels is not None:
        ax.set_xticks(range(len(labels)), labels, rotation=20 if len(labels) > 3 else 0)
    if log_scale(y[ok]):
        ax.set_yscale("log")
    ax.set_xlabel(axis_label(key))
    ax.set_ylabel(d.ylabel)
    ax.set_title(f"{d.spec.name}: objective against {key}", fontsize=11)
    derived_note(fig, d.spec)
    style(ax)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, frameon=False)
    return save(fig, out / f"objective_vs_{slug(key)}.png")


def _lowest(
    ax: Any, axis: Axis, x: np.ndarray, y: np.ndarray, ok: np.ndarray, others: bool
) -> None:
    """The line of the lowest objective: at each of the axis's values, or (a random range
    with at least 10 solved points) over each tenth of the points."""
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
