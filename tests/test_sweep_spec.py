"""Sweep files: keys, values, modes and derived keys are checked before any plan runs, and
every problem names its key; points are generated lazily with stable hashes."""

from __future__ import annotations

import itertools
import re
import tomllib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from support import ROOT

import validate
from planner import ArmplanError, parse_scenario
from sweep import SweepError, generate_points, load_sweep, parse_sweep
from sweep.keys import get_value, parse_key, set_value
from sweep.tomltext import dumps

BASE = str(ROOT / "scenarios" / "paper_point_to_point.toml")


def sweep_text(body: str, head: str = "") -> str:
    return f'base = "{BASE}"\n{head}\n{body}'


def spec(body: str, head: str = ""):
    return parse_sweep(sweep_text(body, head), name="t")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[axes]\n"arm.lenghts[0]" = [0.01]', 'axes."arm.lenghts[0]": the base scenario has no'),
        ('[axes]\n"arm.lengths[3]" = [0.01]', "arm.lengths has 3 elements"),
        ('[axes]\n"arm.colour" = [1.0]', 'axes."arm.colour" is not a scenario key'),
        ('[axes]\n"arm..lengths" = [1.0]', "is not a scenario key"),
        ("[axes]\nduration = []", 'axes."duration": the list of values is empty'),
        ("[axes]\nduration = { low = 1.0, high = 2.0 }", 'needs mode = "random"'),
        ("[axes]\nduration = { start = 1.0, stop = 2.0, num = 0 }", "num must be an integer >= 1"),
        ("[axes]\nduration = { start = 1.0, stop = nan, num = 3 }", "stop must be a finite number"),
        ("[axes]\nduration = 3.0", 'axes."duration" must be a list of values'),
        ("[axes]\nduration = [1.0, true]", "mix booleans and numbers"),
        ("", "axes: give at least one key"),
        ('[axes]\nduration = [1.0]\n"duration" = [2.0]', "invalid TOML"),
        ('[axes]\n"arm.lengths" = [[0.01, 0.01, 0.01]]\n"arm.lengths[0]" = [0.01]', "set the same"),
        ('[axes]\nname = ["a"]', "not a design parameter"),
        (
            '[axes]\nduration = [1.0]\n[derived]\n"arm.lengths[0]" = "__import__(\'os\')"',
            'derived."arm.lengths[0]": only numbers',
        ),
        (
            '[axes]\nduration = [1.0]\n[derived]\n"arm.lengths[0]" = "arm.nothing * 2"',
            'derived."arm.lengths[0]": the base scenario has no arm.nothing',
        ),
        (
            '[axes]\nduration = [1.0]\n[derived]\n"arm.lengths[0]" = "task.type * 2"',
            "task.type is 'point_to_point', not a number",
        ),
        (
            '[axes]\nduration = [1.0]\n[derived]\n"arm.lengths[0]" = "arm.lengths[1]"\n'
            '"arm.lengths[1]" = "arm.lengths[0]"',
            "cycle",
        ),
        ('[axes]\nduration = [1.0, 2.0]\n"arm.masses[0]" = [1.0]', ""),  # fine in grid mode
    ],
)
def test_bad_sweep_files_name_the_key(text, message):
    if not message:
        assert spec(text).count() == 2
        return
    with pytest.raises(SweepError, match=None) as info:
        spec(text)
    assert message in str(info.value)
    assert isinstance(info.value, ArmplanError) and isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("head", "message"),
    [
        ('mode = "lattice"', "mode must be one of"),
        ("samples = 10", 'samples is for mode = "random" only'),
        ('mode = "random"', "samples is required"),
        ('mode = "random"\nsamples = 0', "samples must be an integer"),
        ('mode = "random"\nsamples = 3\nseed = -1', "seed must be an integer >= 0"),
        ('name = "../up"', "name must be"),
        ("save_trajectories = 1", "save_trajectories must be true or false"),
        ("sampels = 3", "unknown key 'sampels' at the top level; did you mean 'samples'?"),
    ],
)
def test_bad_top_level_keys(head, message):
    with pytest.raises(SweepError) as info:
        spec("[axes]\nduration = [1.0]", head)
    assert message in str(info.value)


def test_bad_base_and_zip_lengths(tmp_path):
    with pytest.raises(SweepError, match=r"base: .*no such file"):
        parse_sweep('base = "nope.toml"\n[axes]\nduration = [1.0]', tmp_path / "s.toml")
    with pytest.raises(SweepError, match=re.escape('"duration" 2, "arm.masses[0]" 1')):
        spec('[axes]\nduration = [1.0, 2.0]\n"arm.masses[0]" = [1.0]', 'mode = "zip"')
    f = tmp_path / "s.toml"
    f.write_text("[axes]\nduration = [1.0]")
    with pytest.raises(SweepError, match=f"^{f}: base is required"):
        load_sweep(f)


def test_keys_walk_and_create_tables():
    data = {"arm": {"lengths": [1.0, 2.0]}, "obstacles": [{"vertices": [[0.0, 1.0]]}]}
    assert get_value(data, parse_key("obstacles[0].vertices[0][1]", "k")) == 1.0
    set_value(data, parse_key("planner.margin", "k"), 0.01)
    assert data["planner"] == {"margin": 0.01}
    with pytest.raises(SweepError, match="has 2 elements"):
        set_value(data, parse_key("arm.lengths[2]", "k"), 1.0)
    with pytest.raises(SweepError, match=re.escape("the base scenario has no arm.inertias")):
        set_value(data, parse_key("arm.inertias[0]", "k"), 1.0)
    with pytest.raises(SweepError, match=re.escape("arm.lengths[0] is not a table")):
        set_value(data, parse_key("arm.lengths[0].x", "k"), 1.0)


_scalars = st.one_of(
    st.booleans(),
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=False),
    st.text(max_size=12),
)
_values = st.recursive(_scalars, lambda inner: st.lists(inner, max_size=3), max_leaves=6)
_names = st.text(min_size=1, max_size=8)
_tables = st.recursive(
    st.dictionaries(_names, _values, max_size=4),
    lambda inner: st.dictionaries(
        _names, st.one_of(_values, inner, st.lists(inner, min_size=1, max_size=2)), max_size=3
    ),
    max_leaves=8,
)


@given(_tables)
def test_toml_writer_round_trips(data):
    assert tomllib.loads(dumps(data)) == data


def test_every_scenario_file_round_trips():
    for f in sorted((ROOT / "scenarios").glob("*.toml")):
        data = tomllib.loads(f.read_text())
        assert tomllib.loads(dumps(data)) == data, f.name
        scenario = validate.parse_scenario(dumps(data), source_path=str(f))
        assert scenario.duration == data["duration"]


def test_grid_zip_and_random_points():
    grid = spec(
        '[axes]\nduration = [5.0, 10.0]\n"arm.masses[1]" = { start = 1.0, stop = 3.0, num = 3 }'
    )
    points = list(generate_points(grid))
    assert grid.count() == len(points) == 6
    assert [(p.values["duration"], p.values["arm.masses[1]"]) for p in points] == list(
        itertools.product([5.0, 10.0], [1.0, 2.0, 3.0])
    )
    assert parse_scenario(points[4].text).arm.masses[1] == 2.0
    assert len({p.scenario_hash for p in points}) == 6
    zipped = spec('[axes]\nduration = [5.0, 10.0]\n"arm.masses[1]" = [1.0, 3.0]', 'mode = "zip"')
    assert [tuple(p.values.values()) for p in generate_points(zipped)] == [(5.0, 1.0), (10.0, 3.0)]
    body = '[axes]\nduration = { low = 5.0, high = 15.0 }\n"arm.masses[1]" = [1.0, 3.0]'
    a = list(generate_points(spec(body, 'mode = "random"\nsamples = 50\nseed = 3')))
    b = list(generate_points(spec(body, 'mode = "random"\nsamples = 20\nseed = 3')))
    c = list(generate_points(spec(body, 'mode = "random"\nsamples = 20\nseed = 4')))
    # Point i depends only on (seed, i): more samples extend a sweep, they do not reshuffle it.
    assert [p.scenario_hash for p in a[:20]] == [p.scenario_hash for p in b]
    assert [p.scenario_hash for p in c] != [p.scenario_hash for p in b]
    t = np.array([p.values["duration"] for p in a])
    assert t.min() >= 5.0 and t.max() <= 15.0 and np.ptp(t) > 5.0
    assert {p.values["arm.masses[1]"] for p in a} == {1.0, 3.0}


def test_hash_is_of_the_scenario_not_the_sweep():
    # The same scenario reached through an axis or through a derived key has one hash;
    # the scenario's name does not enter it.
    one = spec('[axes]\n"arm.masses[0]" = [1.5]')
    two = spec('[axes]\nduration = [10.0]\n[derived]\n"arm.masses[0]" = "duration * 0.15"')
    (p,) = generate_points(one)
    (q,) = generate_points(two)
    assert p.scenario_hash == q.scenario_hash
    assert p.values == {"arm.masses[0]": 1.5}


def test_derived_keys_in_dependency_order_and_their_failures():
    s = spec(
        '[axes]\n"arm.lengths[0]" = [0.01, 0.03]\n[derived]\n'
        '"arm.lengths[2]" = "arm.lengths[1] * 2"\n'
        '"arm.lengths[1]" = "(0.03 - arm.lengths[0]) / 3"\n'
        '"arm.masses[0]" = "1 / (arm.lengths[1] * 1000)"'
    )
    ok, bad = generate_points(s)
    assert ok.values["arm.lengths[1]"] == pytest.approx(0.02 / 3, rel=1e-15)
    assert ok.values["arm.lengths[2]"] == pytest.approx(0.04 / 3, rel=1e-15)
    assert list(ok.values) == [
        "arm.lengths[0]",
        "arm.lengths[2]",
        "arm.lengths[1]",
        "arm.masses[0]",
    ]
    assert bad.text == "" and bad.values["arm.masses[0]"] is None
    assert (
        'derived."arm.masses[0]" = 1 / (arm.lengths[1] * 1000): float division by zero' in bad.error
    )
