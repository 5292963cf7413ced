"""Scenario loading: every kind of bad input is refused with a ScenarioError naming the key;
random breakage never produces any other exception."""

from __future__ import annotations

import copy
import math
import tomllib

import pytest
from hypothesis import given
from hypothesis import strategies as st
from support import ROOT, toml_dumps

import validate
from planner import (
    ArcPath,
    LinePath,
    PathTask,
    PointToPointTask,
    PolylinePath,
    ScenarioError,
    load_scenario,
    parse_scenario,
)

GOOD = {
    "name": "good",
    "duration": 2.0,
    "arm": {
        "lengths": [0.4, 0.3, 0.2],
        "masses": [1.0, 2.0, 1.0],
        "link_radius": 0.01,
        "limits": {
            "qdd_max": [3.0, 3.0, 3.0],
            "q_min": [-3.0, -3.0, -3.0],
            "q_max": [3.0, 3.0, 3.0],
        },
    },
    "task": {"type": "point_to_point", "q_start": [0.1, 0.5, 0.5], "goal": [0.4, 0.4]},
    "planner": {"objective": "power", "samples": 51},
}

PATH = {
    "name": "path",
    "duration": 2.0,
    "arm": {"lengths": [0.4, 0.3, 0.2], "masses": [1.0, 2.0, 1.0]},
    "task": {"type": "path", "path": {"type": "line", "start": [0.5, 0.2], "end": [0.3, 0.5]}},
}


def with_(base: dict, dotted: str, value) -> dict:
    """A copy of ``base`` with the key at ``dotted`` set to ``value`` (or removed)."""
    d = copy.deepcopy(base)
    *head, last = dotted.split(".")
    t = d
    for k in head:
        if not isinstance(t.get(k), dict):
            t[k] = {}
        t = t[k]
    if value is DELETE:
        t.pop(last, None)
    else:
        t[last] = value
    return d


DELETE = object()


def test_good_scenarios_load():
    s = parse_scenario(toml_dumps(GOOD))
    assert s.name == "good" and s.arm.n == 3 and isinstance(s.task, PointToPointTask)
    p = parse_scenario(toml_dumps(PATH))
    assert isinstance(p.task, PathTask) and isinstance(p.task.path, LinePath)
    assert p.task.q_start is None


@pytest.mark.parametrize(
    ("dotted", "value", "message"),
    [
        ("arm.lenghts", [0.4, 0.3, 0.2], "unknown key 'lenghts' in [arm]; did you mean 'lengths'?"),
        ("extra", 1, "unknown key 'extra' in the top level"),
        ("planner.samples", 3, "planner.samples must be an integer in [5, 20001], got 3"),
        ("planner.samples", 10.5, "planner.samples must be an integer, got 10.5"),
        (
            "planner.objective",
            "speed",
            "planner.objective must be one of 'power', 'energy', 'torque', got 'speed'",
        ),
        ("planner.basis", "spline", "planner.basis must be one of"),
        ("planner.control_points", 4, "planner.control_points must be an integer in [6, 200]"),
        ("planner.path_tolerance", -1.0, "planner.path_tolerance must be > 0, got -1.0"),
        ("planner.rest_acceleration", 1, "planner.rest_acceleration must be true or false"),
        ("planner.margin", math.nan, "planner.margin must be a finite number, got nan"),
        ("arm.masses", [1.0, -1.0, 1.0], "arm.masses[1] must be > 0, got -1.0"),
        ("arm.masses", [1.0, 2.0], "arm.masses must have 3 entries (one per joint), got 2"),
        ("arm.lengths", [0.4, math.inf, 0.2], "arm.lengths[1] must be finite, got inf"),
        ("arm.lengths", [0.4, math.nan, 0.2], "arm.lengths[1] must be a finite number, got nan"),
        ("arm.lengths", "0.4", "arm.lengths must be a list of numbers"),
        ("arm.com_fractions", [0.5, 2.0, 0.5], "arm.com_fractions[1] must be in [0, 1]"),
        ("arm.gravity", -1.0, "arm.gravity must be >= 0"),
        ("arm.limits.qdd_max", [3.0, 0.0, 3.0], "arm.limits.qdd_max[1] must be > 0"),
        (
            "arm.limits.q_min",
            [-3.0, 4.0, -3.0],
            "arm.limits.q_min[1] must be < arm.limits.q_max[1]",
        ),
        ("arm.limits.tau_max", [1.0, 2.0], "arm.limits.tau_max must have 3 entries"),
        ("arm.limits.speed", [1.0, 2.0, 3.0], "unknown key 'speed' in [arm.limits]"),
        ("arm", DELETE, "arm is required"),
        ("duration", DELETE, "duration is required"),
        ("duration", 0.0, "duration must be > 0 [s], got 0.0"),
        ("duration", "2 s", "duration must be a number, got str '2 s'"),
        ("task.type", "wave", "task.type must be one of 'point_to_point', 'path', got 'wave'"),
        ("task.q_start", [0.1, 0.5], "task.q_start must have 3 entries, got 2"),
        ("task.q_start", [0.1, 3.5, 0.5], "task.q_start[1] = 3.5 is outside the joint limits"),
        ("task.q_start", DELETE, "task.q_start is required for task.type = 'point_to_point'"),
        (
            "task.goal",
            [2.0, 0.0],
            "task.goal is out of reach: (2, 0) m is 2 m from the base, the arm reaches 0.9 m",
        ),
        ("task.goal", [0.4], "task.goal must have 2 entries, got 1"),
        ("task.goal", DELETE, "task needs exactly one of goal"),
        ("task.q_goal", [0.0, 0.0, 0.0], "task needs exactly one of goal"),
        ("task.goal_angle", "up", "task.goal_angle must be a number"),
        (
            "task.path",
            {"type": "line", "start": [0, 0], "end": [1, 1]},
            "task.path belongs to task.type = 'path'",
        ),
    ],
)
def test_bad_scenarios_name_the_key(dotted, value, message):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(toml_dumps(with_(GOOD, dotted, value)))
    assert message in str(info.value)


@pytest.mark.parametrize(
    ("dotted", "value", "message"),
    [
        (
            "task.path",
            {"type": "curve"},
            "task.path.type must be one of 'line', 'polyline', 'arc', got 'curve'",
        ),
        ("task.path", {"type": "line", "start": [0.5, 0.2]}, "task.path.end is required"),
        ("task.path", {"type": "line", "start": [0.5, 0.2], "end": [0.5, 0.2]}, "must differ"),
        (
            "task.path",
            {"type": "line", "start": [0.5, 0.2], "end": [1.5, 0.2]},
            "task.path leaves the workspace: its point (1.5, 0.2) m is 1.51327 m from the base, "
            "beyond the reach 0.9 m",
        ),
        (
            "task.path",
            {"type": "line", "start": [0.5, 0.2], "end": [0.3, 0.5], "radius": 1.0},
            "unknown key 'radius' in [task.path]",
        ),
        (
            "task.path",
            {"type": "polyline", "points": [[0.5, 0.2]]},
            "task.path.points must be a list of at least 2",
        ),
        (
            "task.path",
            {
                "type": "arc",
                "center": [0.3, 0.2],
                "radius": -0.1,
                "start_angle": 0.0,
                "end_angle": 1.0,
            },
            "task.path.radius must be > 0, got -0.1",
        ),
        (
            "task.path",
            {
                "type": "arc",
                "center": [0.3, 0.2],
                "radius": 0.1,
                "start_angle": 0.0,
                "end_angle": 7.0,
            },
            "task.path.end_angle must be within one turn (2 pi) of task.path.start_angle, "
            "got 0.0 and 7.0",
        ),
        (
            "task.q_start",
            [0.0, 0.0, 0.0],
            "task.q_start is not on the path: it puts the tip at (0.9, 0) m",
        ),
        ("task.goal", [0.3, 0.5], "task.goal belongs to task.type = 'point_to_point'"),
        ("task.path", DELETE, "task.path is required"),
    ],
)
def test_bad_path_scenarios_name_the_key(dotted, value, message):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(toml_dumps(with_(PATH, dotted, value)))
    assert message in str(info.value)


def test_path_kinds_parse():
    poly = with_(
        PATH, "task.path", {"type": "polyline", "points": [[0.5, 0.2], [0.4, 0.4], [0.3, 0.5]]}
    )
    assert isinstance(parse_scenario(toml_dumps(poly)).task.path, PolylinePath)
    arc = with_(
        PATH,
        "task.path",
        {"type": "arc", "center": [0.4, 0.2], "radius": 0.15, "start_angle": 0.0, "end_angle": 2.0},
    )
    assert isinstance(parse_scenario(toml_dumps(arc)).task.path, ArcPath)


def test_invalid_toml_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="invalid TOML"):
        parse_scenario("duration = = 2")
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(toml_dumps(with_(GOOD, "arm.masses", [1.0, -1.0, 1.0])))
    with pytest.raises(ScenarioError, match=r"bad.toml: arm.masses\[1\] must be > 0"):
        load_scenario(bad)


def test_committed_scenarios_load():
    files = sorted((ROOT / "scenarios").glob("*.toml"))
    assert {"paper_point_to_point", "paper_continuous_path"} <= {f.stem for f in files}
    for f in files:
        # Files whose arm is an MJCF file need validate's reader (the planner reads none).
        s = (validate.load_scenario if "mjcf =" in f.read_text() else load_scenario)(f)
        assert s.name == f.stem
        assert tomllib.loads(s.source)


# -- hypothesis: random breakage is refused cleanly ------------------------------------------

LEAVES = [
    "duration",
    "arm.lengths",
    "arm.masses",
    "arm.com_fractions",
    "arm.inertias",
    "arm.link_radius",
    "arm.gravity",
    "arm.base",
    "arm.limits.qdd_max",
    "arm.limits.q_min",
    "task.type",
    "task.q_start",
    "task.goal",
    "task.goal_angle",
    "task.q_goal",
    "planner.samples",
    "planner.objective",
    "planner.basis",
    "planner.control_points",
    "planner.margin",
    "planner.quadrature",
    "planner.starts",
    "planner.unknown",
    "arm.typo",
    "name",
]
VALUES = st.one_of(
    st.just(DELETE),
    st.none().map(lambda _: "text"),
    st.booleans(),
    st.integers(-5, 300),
    st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.floats(-10, 10), max_size=5),
    st.lists(
        st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=2)), max_size=4
    ),
    st.sampled_from(["power", "bspline", "path", "simpson", "line"]),
)


@given(st.lists(st.tuples(st.sampled_from(LEAVES), VALUES), min_size=1, max_size=4))
def test_random_breakage_is_refused_cleanly(edits):
    d = copy.deepcopy(GOOD)
    for dotted, value in edits:
        d = with_(d, dotted, value)
    try:
        text = toml_dumps(d)
    except TypeError:
        return
    try:
        parse_scenario(text)
    except ScenarioError as exc:
        assert str(exc) and "\n" not in str(exc)
