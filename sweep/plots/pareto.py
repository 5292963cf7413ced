"""``pareto_duration.png``: power against duration. Left, the objective against the
duration for each design (a combination of the other axes) with its Pareto front, or for
many designs the front of all points; right, the peak mechanical power."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..labels import axis_label, fmt_value
from .figure import PlotData, derived_note, figure, floats, log_scale, mark_failures, save, style

__all__ = ["pareto_figure", "pareto_front"]

#: Designs drawn one line each up to this many (beyond: the front of all points).
MAX_DESIGNS = 8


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


def pareto_figure(d: PlotData, out: Path) -> Path:
    """Draw and write ``out/pareto_duration.png``; returns its path."""
    t = floats(d.values["duration"])
    ok = d.ok & np.isfinite(t)
    designs = _designs(d, len(t))
    fig = figure(11.0, 4.6)
    ax_j, ax_p = fig.subplots(1, 2, sharex=True)
    per_design = len(designs) <= MAX_DESIGNS and all(m.sum() >= 2 for m in designs.values())
    if per_design:
        _each_design(ax_j, ax_p, d, t, ok, designs)
    else:
        _all_points(ax_j, ax_p, d, t, ok)
    mark_failures(ax_j, t, ~d.solved)
    for ax, ylabel in ((ax_j, d.ylabel), (ax_p, "peak power [W]")):
        ax.set_xlabel(axis_label("duration"))
        ax.set_ylabel(ylabel)
        style(ax)
    if log_scale(d.objective[ok]):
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
    derived_note(fig, d.spec)
    return save(fig, out / "pareto_duration.png")


def _designs(d: PlotData, rows: int) -> dict[tuple[str, ...], np.ndarray]:
    """Each design (``key = value`` of every axis but duration, in file order) and the
    (rows,) mask of its points, in order of first appearance."""
    others = [a.name for a in d.spec.axes if a.name != "duration"]
    designs: dict[tuple[str, ...], np.ndarray] = {}
    for i in range(rows):
        key = tuple(f"{k} = {fmt_value(d.values[k][i])}" for k in others)
        designs.setdefault(key, np.zeros(rows, dtype=bool))[i] = True
    return designs


def _each_design(
    ax_j: Any,
    ax_p: Any,
    d: PlotData,
    t: np.ndarray,
    ok: np.ndarray,
    designs: dict[tuple[str, ...], np.ndarray],
) -> None:
    """One colour per design, best design first: its objective (front filled, dominated
    points hollow) and peak power against duration; under them, the best design at each
    duration."""
    ranked = sorted(designs, key=lambda k: np.min(np.where(ok & designs[k], d.objective, np.inf)))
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


def _all_points(ax_j: Any, ax_p: Any, d: PlotData, t: np.ndarray, ok: np.ndarray) -> None:
    """Every solved point in grey, and the Pareto front of them all as a step line."""
    front = np.zeros(len(t), dtype=bool)
    idx = np.flatnonzero(ok)
    front[idx] = pareto_front(t[idx], d.objective[idx])
    ax_j.scatter(t[ok], d.objective[ok], s=10, color="0.55", linewidths=0, label="solved points")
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
