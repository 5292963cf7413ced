"""Figures of a sweep for a design report, written next to the table (PNG, atomically).

* ``objective_vs_KEY.png`` for each axis (:mod:`.objective`): every solved point, the best
  over the other axes at each value (a lower envelope over bins for a random range), the
  best point starred, and the points that were not solved marked along the bottom.
* ``heatmap_A__B.png`` for pairs of axes (:mod:`.heatmap`): in grid mode the best objective
  over the other axes in each cell (annotated; cells with no solved point crossed); in
  random mode the points coloured by objective.
* ``pareto_duration.png`` when ``duration`` is an axis (:mod:`.pareto`): the objective and
  the peak power against the duration for each design (a combination of the other axes),
  with each design's Pareto front (shorter and cheaper: no other point of the design is
  both), and the best design at each duration.

matplotlib draws them through its Agg canvas directly (no pyplot, so a notebook's own
backend is left alone); what the figures share is in :mod:`.figure`.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import pyarrow as pa

from ..spec import SweepSpec
from .figure import PlotData
from .heatmap import heatmap
from .objective import objective_vs
from .pareto import pareto_figure, pareto_front

__all__ = ["pareto_front", "write_plots"]

#: At most this many heat maps (the first pairs of axes in file order).
MAX_PAIRS = 3


def write_plots(table: pa.Table, spec: SweepSpec, out_dir: str | Path) -> list[Path]:
    """Write the figures of the module docstring into ``out_dir``; returns their paths."""
    out = Path(out_dir)
    if table.num_rows == 0:
        return []
    d = PlotData(table, spec)
    paths = [objective_vs(d, a.name, out) for a in spec.axes]
    pairs = [
        (a.name, b.name) for a, b in itertools.combinations(spec.axes, 2) if spec.mode != "zip"
    ][:MAX_PAIRS]
    paths += [heatmap(d, a, b, out) for a, b in pairs]
    if "duration" in d.values and any(a.name == "duration" for a in spec.axes):
        paths.append(pareto_figure(d, out))
    return paths
