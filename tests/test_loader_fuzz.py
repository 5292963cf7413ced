"""The scenario loader under fuzzing: documents built from the schema (the right keys, with
right and wrong types, extreme and boundary values, unicode, huge arrays, unknown keys) give
either a Scenario or a ScenarioError, never another exception, and each within 5 s."""

from __future__ import annotations

import copy
import time

from hypothesis import given, settings
from hypothesis import strategies as st
from support import toml_dumps
from test_scenario import GOOD, with_
from test_scenario import PATH as PATH_BASE

from planner import Scenario, ScenarioError, parse_scenario

FLOATS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.sampled_from([0.0, -0.0, 1e-300, 1e-9, 1e308, -1e308, 5e-324, 1.0, 0.5, 2.0]),
)
SCALARS = st.one_of(
    FLOATS,
    st.integers(-(2**63), 2**63 - 1),
    st.booleans(),
    st.text(max_size=30),
    st.sampled_from(["power", "bspline", "line", "arc", "path", "point_to_point"]),
)


def mostly(valid, other):
    """The valid value three times in four, else anything from ``other``: documents get
    deep into the loader before they go wrong, one key at a time."""
    return st.one_of(st.just(valid), st.just(valid), st.just(valid), other)


def numbers(min_size: int = 0, max_size: int = 8):
    return st.lists(st.one_of(FLOATS, st.integers(-10, 10)), min_size=min_size, max_size=max_size)


def near(values, k: int = 3):
    """Lists of k plausible numbers from ``values``, or anything."""
    return st.one_of(st.lists(st.sampled_from(values), min_size=k, max_size=k), numbers(), SCALARS)


POINTS = st.lists(st.lists(FLOATS, min_size=2, max_size=2), min_size=0, max_size=12)
HUGE = st.integers(1000, 3000).map(lambda k: [0.1] * k)

ARM = st.fixed_dictionaries(
    {
        "lengths": mostly([0.4, 0.3, 0.2], st.one_of(near([0.3, 0.4, 1e-5, 1e3]), HUGE)),
        "masses": mostly([1.0, 2.0, 1.0], near([1.0, 2.0, 0.0, -1.0])),
    },
    optional={
        "com_fractions": near([0.5, 0.0, 1.0, 1.5]),
        "inertias": near([0.01, 0.0, -1.0]),
        "link_radius": st.one_of(FLOATS, SCALARS),
        "gravity": st.one_of(FLOATS, SCALARS),
        "base": near([0.0, 1.0], 2),
        "limits": st.fixed_dictionaries(
            {},
            optional={
                k: near([3.0, -3.0, float("inf"), 0.0])
                for k in ("q_min", "q_max", "qd_max", "qdd_max", "tau_max")
            },
        ),
    },
)
PATH = st.one_of(
    st.fixed_dictionaries(
        {"type": st.just("line"), "start": near([0.5, 0.2], 2), "end": near([0.6, 0.3], 2)}
    ),
    st.fixed_dictionaries({"type": st.just("polyline"), "points": POINTS}),
    st.fixed_dictionaries(
        {
            "type": st.just("arc"),
            "center": near([0.4, 0.2], 2),
            "radius": FLOATS,
            "start_angle": FLOATS,
            "end_angle": FLOATS,
        }
    ),
    SCALARS,
)
TASK = st.fixed_dictionaries(
    {
        "type": mostly("point_to_point", st.one_of(st.just("path"), SCALARS)),
        "q_start": mostly([-0.5, 1.0, 0.8], near([0.0, 0.5, -0.5, 1e6])),
    },
    optional={
        "goal": mostly([0.5, 0.4], near([0.5, 0.6, 100.0], 2)),
        "q_goal": near([0.1, 0.2]),
        "goal_angle": st.one_of(FLOATS, SCALARS),
        "path": PATH,
    },
)
PLANNER = st.fixed_dictionaries(
    {},
    optional={
        "samples": st.one_of(st.integers(-5, 30000), SCALARS),
        "dense_factor": st.one_of(st.integers(0, 2000), SCALARS),
        "control_points": st.one_of(st.integers(0, 300), SCALARS),
        "basis": st.one_of(st.sampled_from(["quintic", "bspline"]), SCALARS),
        "objective": st.one_of(st.sampled_from(["power", "energy", "torque"]), SCALARS),
        "path_tolerance": FLOATS,
        "margin": FLOATS,
        "starts": st.one_of(st.integers(-1, 100), SCALARS),
    },
)
OBSTACLES = st.lists(
    st.fixed_dictionaries({"vertices": st.one_of(POINTS, SCALARS)}, optional={"name": SCALARS}),
    max_size=3,
)
DOCUMENT = st.fixed_dictionaries(
    {"duration": mostly(2.0, st.one_of(FLOATS, SCALARS)), "arm": ARM, "task": TASK},
    optional={
        "name": mostly("fuzz", st.one_of(st.text(max_size=300), SCALARS)),
        "planner": PLANNER,
        "obstacles": OBSTACLES,
    },
)


@settings(max_examples=150)
@given(DOCUMENT)
def test_every_document_is_a_scenario_or_a_scenario_error(doc):
    text = toml_dumps(doc)
    t0 = time.perf_counter()
    try:
        scenario = parse_scenario(text)
    except ScenarioError as exc:
        assert str(exc)  # a message, naming what is wrong
    else:
        assert isinstance(scenario, Scenario)
    assert time.perf_counter() - t0 < 5.0


@settings(max_examples=60)
@given(st.text(max_size=400))
def test_any_text_is_a_scenario_or_a_scenario_error(text):
    try:
        scenario = parse_scenario(text)
    except ScenarioError as exc:
        assert str(exc)
    else:
        assert isinstance(scenario, Scenario)


#: Every key of the schema, dotted, with list entries by index.
KEYS = [
    "name",
    "duration",
    "arm.lengths",
    "arm.lengths[1]",
    "arm.masses",
    "arm.masses[0]",
    "arm.com_fractions",
    "arm.inertias",
    "arm.link_radius",
    "arm.gravity",
    "arm.base",
    "arm.limits",
    "arm.limits.q_min",
    "arm.limits.q_max",
    "arm.limits.qd_max",
    "arm.limits.qdd_max",
    "arm.limits.tau_max",
    "task",
    "task.type",
    "task.q_start",
    "task.q_start[2]",
    "task.goal",
    "task.goal[0]",
    "task.goal_angle",
    "task.q_goal",
    "task.path",
    "planner",
    "planner.samples",
    "planner.basis",
    "planner.control_points",
    "planner.objective",
    "planner.margin",
    "planner.dense_factor",
    "obstacles",
]
VALUES = st.one_of(
    SCALARS, numbers(), POINTS, HUGE, PATH, st.dictionaries(st.text(max_size=8), SCALARS)
)


@settings(max_examples=200)
@given(st.sampled_from(KEYS), VALUES, st.booleans())
def test_one_key_changed_in_a_good_scenario(key, value, path_task):
    base = PATH_BASE if path_task and not key.startswith("task.goal") else GOOD
    data = with_(base, key.split("[")[0], value) if "[" not in key else _entry(base, key, value)
    t0 = time.perf_counter()
    try:
        scenario = parse_scenario(toml_dumps(data))
    except ScenarioError as exc:
        assert str(exc)
    else:
        assert isinstance(scenario, Scenario)
    assert time.perf_counter() - t0 < 5.0


def _entry(base, key, value):
    """``base`` with list entry ``key`` (``arm.lengths[1]``) set to ``value``."""
    name, index = key[:-1].split("[")
    d = copy.deepcopy(base)
    t = d
    for part in name.split(".")[:-1]:
        t = t.setdefault(part, {})
    old = t.get(name.split(".")[-1])
    if not isinstance(old, list):
        return with_(base, name, value)
    old = list(old)
    old[int(index)] = value
    return with_(base, name, old)
