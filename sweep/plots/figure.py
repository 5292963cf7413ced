"""What the sweep's figures share: the table's columns as arrays, the figure and its file,
the axes' style, the marks for unsolved points and the best point, the derived keys' note."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from planner.fileio import atomic_path

from ..labels import fmt_value
from ..spec import SweepSpec

__all__ = [
    "BEST",
    "PlotData",
    "derived_note",
    "figure",
    "floats",
    "log_scale",
    "mark_failures",
    "save",
    "style",
]

#: Resolution of every figure [dots per inch].
DPI = 150
#: How the best point is drawn.
BEST = dict(marker="*", s=180, color="gold", edgecolor="black", linewidth=0.8, zorder=5)


class PlotData:
    """The table's columns as arrays.

    Attributes:
        spec: the sweep. status: (P,) each row's status; solved: (P,) bool.
        objective, peak: (P,) the objective [unit] and peak power [W], NaN where null.
        unit: the objective's unit ("" without a plan). values: key column -> its values.
        numeric: key column -> whether its values are numbers (else categories).
    """

    def __init__(self, table: pa.Table, spec: SweepSpec) -> None:
        self.spec = spec
        self.status = np.array(table.column("status").to_pylist(), dtype=object)
        self.solved = self.status == "solved"
        self.objective = floats(table.column("objective").to_pylist())
        self.peak = floats(table.column("peak_power_w").to_pylist())
        units = [u for u in table.column("unit").to_pylist() if u]
        self.unit = units[0] if units else ""
        self.values = {c: table.column(c).to_pylist() for c in spec.columns}
        kinds = {a.name: a.kind for a in spec.axes}
        self.numeric = {c: kinds.get(c, "float") in ("int", "float") for c in spec.columns}

    @property
    def ok(self) -> np.ndarray:
        """(P,) the rows solved with a finite objective."""
        return self.solved & np.isfinite(self.objective)

    def x(self, key: str) -> tuple[np.ndarray, list[str] | None]:
        """Positions of ``key``'s values, and the tick labels of a categorical key."""
        raw = self.values[key]
        if self.numeric[key]:
            return floats(raw), None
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


def floats(values: Sequence[Any]) -> np.ndarray:
    """``values`` as floats, None as NaN."""
    return np.array([np.nan if v is None else float(v) for v in values], dtype=float)


def figure(width: float = 6.4, height: float = 4.4) -> Figure:
    """A figure of ``width`` x ``height`` inches on its own Agg canvas."""
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path: Path) -> Path:
    """Write ``fig`` to ``path`` as PNG, atomically."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=DPI)
    return path


def log_scale(y: np.ndarray) -> bool:
    """Whether the positive finite values of ``y`` span more than 30x (a log axis)."""
    y = y[np.isfinite(y) & (y > 0)]
    return len(y) > 1 and y.max() / y.min() > 30


def style(ax: Any) -> None:
    ax.grid(True, which="major", alpha=0.3)
    ax.grid(True, which="minor", alpha=0.1)
    ax.spines[["top", "right"]].set_visible(False)


def mark_failures(ax: Any, x: np.ndarray, failed: np.ndarray) -> Line2D | None:
    """Red crosses along the bottom of ``ax`` at the ``x`` of the ``failed`` points."""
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


def derived_note(fig: Figure, spec: SweepSpec) -> None:
    """The derived keys' expressions under the figure, wrapped to its width."""
    if spec.derived:
        text = "derived: " + "; ".join(f"{x.name} = {x.expression.text}" for x in spec.derived)
        width = int(fig.get_figwidth() * 17)
        fig.supxlabel(textwrap.fill(text, width), fontsize=7, color="0.35")
