"""Extreme but well-formed input is refused fast, by key, before any work: magnitudes outside
the physical ranges of planner.ranges, sizes beyond the documented maxima, and problems
whose working memory would exceed the budget. Within the ranges, no warning floods the
terminal and no NaN reaches a file."""

from __future__ import annotations

import subprocess
import sys
import time
import tracemalloc
import warnings

import numpy as np
import pytest
from support import ROOT, toml_dumps
from test_scenario import GOOD, PATH, with_

from planner import ScenarioError, parse_scenario, plan
from planner.ranges import LIMITS, Range

ARMPLAN = [sys.executable, "-m", "cli"]


@pytest.mark.parametrize(
    ("base", "key", "value", "message"),
    [
        (GOOD, "arm.lengths", [1e308, 0.3, 0.2], "arm.lengths[0] must be in [0.0001, 100] m"),
        (GOOD, "arm.lengths", [1e-9, 0.3, 0.2], "arm.lengths[0] must be in [0.0001, 100] m"),
        (GOOD, "arm.masses", [1.0, 1e12, 1.0], "arm.masses[1] must be in (1e-06, 1e+06] kg"),
        (GOOD, "arm.gravity", 1e5, "arm.gravity must be in [0, 100] m/s^2"),
        (GOOD, "arm.link_radius", 50.0, "arm.link_radius must be in [0, 10] m"),
        (GOOD, "arm.base", [1e9, 0.0], "arm.base[0] must be in [-1000, 1000] m"),
        (GOOD, "duration", 1e-9, "duration must be in [0.001, 10000] s, got 1e-09"),
        (GOOD, "duration", 1e9, "duration must be in [0.001, 10000] s"),
        (GOOD, "task.goal_angle", 1e308, "task.goal_angle must be in [-1000, 1000] rad"),
        (GOOD, "task.q_start", [0.0, 1e6, 0.0], "task.q_start[1] = 1000000.0 is outside"),
        (GOOD, "arm.limits.qdd_max", [3.0, 1e30, 3.0], "arm.limits.qdd_max[1] must be in"),
        (GOOD, "arm.limits.tau_max", [1e300, 1.0, 1.0], "arm.limits.tau_max[0] must be in"),
        (
            PATH,
            "task.path",
            {
                "type": "arc",
                "center": [0.2, 0.2],
                "radius": 0.1,
                "start_angle": 1.0,
                "end_angle": 1.0,
            },
            "task.path.end_angle must differ from task.path.start_angle (both 1.0)",
        ),
        (
            PATH,
            "task.path",
            {
                "type": "arc",
                "center": [0.2, 0.2],
                "radius": 1e-300,
                "start_angle": 0.0,
                "end_angle": 1.0,
            },
            "task.path.radius must be in [1e-06, 10000] m",
        ),
        (GOOD, "planner.samples", 20001, None),  # within range alone ...
        (
            GOOD,
            "planner",
            {"samples": 20001, "dense_factor": 1000},
            "make a dense grid of 20000001 points",
        ),
    ],
)
def test_out_of_range_values_are_refused_by_key(base, key, value, message):
    text = toml_dumps(with_(base, key, value))
    t0 = time.perf_counter()
    if message is None:
        parse_scenario(text)
        return
    with pytest.raises(ScenarioError, match=None) as info:
        parse_scenario(text)
    assert message in str(info.value), str(info.value)
    assert time.perf_counter() - t0 < 2.0


def test_sizes_beyond_the_maxima_are_refused_fast():
    ang = np.linspace(0, 2 * np.pi, 100_000, endpoint=False)
    ring = np.c_[0.5 + 0.1 * np.cos(ang), 0.5 + 0.1 * np.sin(ang)].tolist()
    cases = [
        (with_(GOOD, "obstacles", [{"vertices": ring}]), "obstacles[0].vertices must have at most"),
        (
            {
                **GOOD,
                "arm": {**GOOD["arm"], "lengths": [0.005] * 200, "masses": [0.1] * 200},
                "task": {"type": "point_to_point", "q_start": [0.1] * 200, "goal": [0.5, 0.5]},
            },
            "arm.lengths must have at most 50 entries (links), got 200",
        ),
        (
            with_(GOOD, "planner", {"samples": 20001, "basis": "bspline", "control_points": 200}),
            "MiB of working memory",
        ),
    ]
    for data, message in cases:
        t0 = time.perf_counter()
        with pytest.raises(ScenarioError) as info:
            parse_scenario(toml_dumps(data))
        assert message in str(info.value), str(info.value)
        assert time.perf_counter() - t0 < 5.0


def test_a_star_obstacle_of_many_pieces_is_refused_naming_it():
    V = 600
    ang = np.linspace(0, 2 * np.pi, V, endpoint=False)
    r = 0.05 + 0.03 * (np.arange(V) % 2)
    star = np.c_[0.6 + r * np.cos(ang), 0.6 + r * np.sin(ang)].tolist()
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError, match=r"convex pieces; at most 256 are supported"):
        parse_scenario(toml_dumps(with_(GOOD, "obstacles", [{"vertices": star, "name": "star"}])))
    assert time.perf_counter() - t0 < 5.0


def _star(points: int) -> list[list[float]]:
    ang = np.linspace(0, 2 * np.pi, points, endpoint=False)
    r = 0.05 + 0.03 * (np.arange(points) % 2)
    return np.c_[0.6 + r * np.cos(ang), 0.6 + r * np.sin(ang)].tolist()


def test_a_refused_star_is_refused_before_its_pieces_are_built():
    """1000 vertices make 501 pieces, one of 500 vertices: padded to it they would take a
    gigabyte; the refusal comes first, within 200 MiB of Python allocations."""
    data = with_(GOOD, "obstacles", [{"vertices": _star(1000), "name": "star"}])
    text = toml_dumps(data)
    tracemalloc.start()
    try:
        with pytest.raises(ScenarioError, match=r"501 convex pieces; at most 256"):
            parse_scenario(text)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 200 * 2**20


def test_pieces_times_their_largest_vertex_count_is_bounded():
    """A 500-point star: 251 pieces (within 256), one of 250 vertices: 62750 slots."""
    data = with_(GOOD, "obstacles", [{"vertices": _star(500), "name": "star"}])
    with pytest.raises(ScenarioError) as info:
        parse_scenario(toml_dumps(data))
    assert str(info.value) == (
        "obstacles split into 251 convex pieces of up to 250 vertices (star), 62750 vertex "
        "slots in the distance arrays; at most 4096 are supported (simplify the outline of star)"
    )


def test_every_range_is_documented_with_its_numbers():
    lines = (ROOT / "scenarios" / "README.md").read_text().splitlines()
    for key, r in LIMITS.items():
        rows = [line for line in lines if line.startswith(f"| `{key.removesuffix('[]')}` |")]
        assert any(line.endswith(f"| {r.describe().removeprefix('in ')} |") for line in rows), key


def test_ranges_hold_for_tasks_built_in_code():
    from planner import PointToPointTask

    with pytest.raises(ScenarioError, match=r"task\.q_start\[1\] must be in \[-1000, 1000\] rad"):
        PointToPointTask(q_start=[0.0, 1e6, 0.0], goal=[0.5, 0.5])


def test_nan_in_a_range_check_fails():
    assert not Range(0.0, 1.0).contains(float("nan"))


def test_extreme_but_valid_scenarios_plan_without_warnings(tmp_path):
    """The edges of the ranges: a 1 mm arm in 1 ms, and a heavy 10 m arm over an hour. Any
    RuntimeWarning (overflow, invalid value) is an error here."""
    cases = [
        {
            "duration": 0.001,
            "arm": {"lengths": [0.001, 0.001], "masses": [0.01, 0.01]},
            "task": {"type": "point_to_point", "q_start": [0.0, 0.5], "goal": [0.0012, 0.001]},
        },
        {
            "duration": 3600.0,
            "arm": {"lengths": [10.0, 10.0], "masses": [1e4, 1e4]},
            "task": {"type": "point_to_point", "q_start": [0.0, 0.5], "goal": [12.0, 10.0]},
        },
    ]
    for data in cases:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            result = plan(parse_scenario(toml_dumps({"name": "edge", **data})))
        assert result.success, result.message
        assert np.all(np.isfinite(result.trajectory.tau))
        # Through the command line too: nothing but the summary, no warning on stderr.
        f = tmp_path / "edge.toml"
        f.write_text(toml_dumps({"name": "edge", **data}))
        r = subprocess.run(
            [*ARMPLAN, "plan", str(f), "-q", "-o", str(tmp_path / "edge.npz")],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=600,
        )
        assert r.returncode == 0 and r.stderr == "", r.stderr
