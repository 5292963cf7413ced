"""The sweep's figures: written for grid, random and list-valued axes, each a real PNG of
report size; the Pareto front against a brute-force reference."""

from __future__ import annotations

import struct

import numpy as np
import pyarrow as pa
from sweep_cases import PAPER

import sweep
from sweep.plots import pareto_front, write_plots
from sweep.row import failure_row, schema


def table_for(spec, objective):
    """A results table for every point of ``spec`` with ``objective(values)`` (None: the
    point is infeasible)."""
    rows = []
    for p in sweep.generate_points(spec):
        values = {k: (float(v) if isinstance(v, int) else v) for k, v in p.values.items()}
        j = objective(p.values)
        row = failure_row("infeasible" if j is None else "solved", "")
        row.update(objective=j, unit="W^2 s", peak_power_w=None if j is None else 2 * j)
        rows.append({**values, **row, "scenario_hash": p.scenario_hash})
    return pa.Table.from_pylist(rows, schema=schema(spec))


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    width, height = struct.unpack(">II", data[16:24])
    return len(data), width, height


def check_pngs(paths, names):
    assert sorted(p.name for p in paths) == sorted(names)
    for p in paths:
        size, width, height = png_size(p)
        assert size > 15_000 and width >= 900 and height >= 600, (p.name, size, width, height)


def spec(body, head=""):
    return sweep.parse_sweep(f'base = "{PAPER}"\nname = "fig"\n{head}\n{body}')


def test_grid_figures(tmp_path):
    s = spec('[axes]\n"arm.masses[1]" = [1.0, 2.0, 3.0]\nduration = [4.0, 6.0, 8.0, 10.0]')

    def j(v):
        return (
            None
            if v["duration"] == 4.0 and v["arm.masses[1]"] == 3.0
            else v["arm.masses[1]"] / v["duration"] ** 3
        )

    paths = write_plots(table_for(s, j), s, tmp_path)
    check_pngs(
        paths,
        [
            "objective_vs_arm_masses_1.png",
            "objective_vs_duration.png",
            "heatmap_arm_masses_1__duration.png",
            "pareto_duration.png",
        ],
    )
    assert not list(tmp_path.glob(".*"))  # no temporary files left


def test_random_and_list_valued_figures(tmp_path):
    s = spec(
        "[axes]\nduration = { low = 4.0, high = 12.0 }\n"
        '"arm.masses[1]" = { low = 1.0, high = 3.0 }',
        'mode = "random"\nsamples = 120\nseed = 2',
    )
    paths = write_plots(
        table_for(s, lambda v: v["arm.masses[1]"] / v["duration"] ** 3), s, tmp_path
    )
    check_pngs(
        paths,
        [
            "objective_vs_duration.png",
            "objective_vs_arm_masses_1.png",
            "heatmap_duration__arm_masses_1.png",
            "pareto_duration.png",
        ],
    )
    s = spec('[axes]\n"arm.masses" = [[1.0, 2.0, 1.0], [1.5, 1.5, 1.0]]\nduration = [5.0, 10.0]')
    out = tmp_path / "lists"
    paths = write_plots(table_for(s, lambda v: sum(v["arm.masses"]) / v["duration"]), s, out)
    check_pngs(
        paths,
        [
            "objective_vs_arm_masses.png",
            "objective_vs_duration.png",
            "heatmap_arm_masses__duration.png",
            "pareto_duration.png",
        ],
    )


def test_pareto_front_matches_brute_force():
    rng = np.random.default_rng(0)
    for _ in range(50):
        t = rng.integers(0, 6, 30).astype(float)
        j = rng.integers(0, 6, 30).astype(float)
        brute = np.array(
            [
                not any(
                    (t[k] <= t[i] and j[k] <= j[i]) and (t[k] < t[i] or j[k] < j[i])
                    for k in range(30)
                )
                for i in range(30)
            ]
        )
        front = pareto_front(t, j)
        # Equal points: the front keeps one of each (the first in order), brute force all.
        assert set(zip(t[front], j[front], strict=True)) == set(
            zip(t[brute], j[brute], strict=True)
        )
        assert front.sum() == len(set(zip(t[brute], j[brute], strict=True)))
