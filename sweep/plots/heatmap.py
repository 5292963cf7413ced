"""``heatmap_A__B.png``: the objective over two axes; in grid mode the best over the other
axes in each cell (annotated, the best cell boxed, cells with no solved point crossed), in
random mode every point coloured by its objective."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import LogNorm, Normalize
from matplotlib.patches import Rectangle

from ..labels import axis_label, fmt_value, slug
from .figure import BEST, PlotData, derived_note, figure, log_scale, save

__all__ = ["heatmap"]

#: Grids of at most this many cells have their values written in them, in a 7 pt font up
#: to MAX_LARGE_TEXT cells and 5.5 pt beyond.
MAX_ANNOTATED = 144
MAX_LARGE_TEXT = 64

_CROSS = "\u00d7"


def heatmap(d: PlotData, a: str, b: str, out: Path) -> Path:
    """Draw and write ``out/heatmap_A__B.png`` (``a`` across, ``b`` up); returns its path."""
    fig = figure(6.4, 5.0)
    ax = fig.add_subplot()
    norm = _norm(d.objective, d.ok)
    if d.spec.mode == "grid":
        image, title = _cells(ax, d, a, b, norm)
    else:
        image, title = _points(ax, d, a, b, norm)
    fig.colorbar(image, ax=ax, label=d.ylabel)
    derived_note(fig, d.spec)
    ax.set_xlabel(axis_label(a))
    ax.set_ylabel(axis_label(b))
    ax.set_title(title, fontsize=10)
    return save(fig, out / f"heatmap_{slug(a)}__{slug(b)}.png")


def _norm(y: np.ndarray, ok: np.ndarray) -> Normalize:
    """The colour scale of the solved objectives: logarithmic when they are all positive
    and span more than 30x."""
    positive = y[ok] > 0
    if ok.any() and positive.all() and log_scale(y[ok]):
        return LogNorm(y[ok].min(), y[ok].max())
    return Normalize(*(np.nanmin(y[ok]), np.nanmax(y[ok])) if ok.any() else (0, 1))


def _best_grid(
    xa: np.ndarray, xb: np.ndarray, y: np.ndarray, ok: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ua, ub, grid): the distinct values of each axis and the (len(ub), len(ua)) least
    solved objective in each cell (NaN where none was solved)."""
    ua, ub = np.unique(xa), np.unique(xb)
    grid = np.full((len(ub), len(ua)), np.nan)
    for i, vb in enumerate(ub):
        for j, va in enumerate(ua):
            sel = ok & (xa == va) & (xb == vb)
            if sel.any():
                grid[i, j] = y[sel].min()
    return ua, ub, grid


def _cells(ax: Any, d: PlotData, a: str, b: str, norm: Normalize) -> tuple[Any, str]:
    """Grid mode: the cells, annotated; returns the image and the title."""
    (xa, la), (xb, lb) = d.x(a), d.x(b)
    ua, ub, grid = _best_grid(xa, xb, d.objective, d.ok)
    image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis", norm=norm)
    _annotate(ax, grid, norm)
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
        title += f"; {_CROSS}: no solved point"
    return image, title


def _annotate(ax: Any, grid: np.ndarray, norm: Normalize) -> None:
    """Each cell's value (small grids only), dark on light cells; a red cross in each cell
    with no solved point."""
    for i, j in itertools.product(range(grid.shape[0]), range(grid.shape[1])):
        if np.isfinite(grid[i, j]):
            if grid.size <= MAX_ANNOTATED:
                shade = norm(grid[i, j])
                ax.text(
                    j,
                    i,
                    _cell_text(grid[i, j]),
                    ha="center",
                    va="center",
                    fontsize=7 if grid.size <= MAX_LARGE_TEXT else 5.5,
                    color="black" if shade > 0.6 else "white",
                )
        else:
            ax.text(j, i, _CROSS, ha="center", va="center", color="tab:red", fontsize=12)


def _points(ax: Any, d: PlotData, a: str, b: str, norm: Normalize) -> tuple[Any, str]:
    """Random mode: every solved point coloured by its objective, the others crossed, the
    best starred; returns the scatter and the title."""
    (xa, la), (xb, lb) = d.x(a), d.x(b)
    y, ok = d.objective, d.ok
    image = ax.scatter(xa[ok], xb[ok], c=y[ok], s=18, cmap="viridis", norm=norm, linewidths=0)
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
        ax.scatter([xa[k]], [xb[k]], **BEST)
    if la is not None:
        ax.set_xticks(range(len(la)), la)
    if lb is not None:
        ax.set_yticks(range(len(lb)), lb)
    return image, f"{d.spec.name}: objective of each point"


def _cell_text(v: float) -> str:
    return f"{v:.0f}" if 100 <= abs(v) < 1e5 else f"{v:.3g}"


def _box(j: float, i: float) -> Rectangle:
    """The outline of cell (i, j), for the best cell."""
    return Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="gold", linewidth=2.5)
