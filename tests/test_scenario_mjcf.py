"""``[arm] mjcf`` in scenario files, with a stand-in reader: the planner asks the reader for
the file's keys (path relative to the scenario file), explicit keys override them, and
without a reader the key is refused with a message saying what reads it."""

from __future__ import annotations

import re

import pytest

from planner import ScenarioError, load_scenario, parse_scenario

KEYS = {
    "lengths": [0.4, 0.3, 0.2],
    "masses": [2.0, 1.5, 1.0],
    "link_radius": 0.02,
    "gravity": 9.81,
    "limits": {"q_min": [-3.0, -2.0, -2.0], "q_max": [3.0, 2.0, 2.0], "tau_max": [40.0, 20.0, 8.0]},
}

TEXT = """
duration = 2.0
[arm]
mjcf = "../models/arm.xml"
{extra}
[task]
type = "point_to_point"
q_start = [0.1, 0.2, 0.3]
goal = [0.5, 0.3]
"""


def reader(calls):
    def read(path, body):
        calls.append((path, body))
        return KEYS

    return read


def test_the_reader_gets_the_path_relative_to_the_scenario(tmp_path):
    f = tmp_path / "scenarios" / "s.toml"
    f.parent.mkdir()
    f.write_text(TEXT.format(extra='body = "upper_arm"'))
    calls = []
    s = load_scenario(f, arm_reader=reader(calls))
    assert calls == [(str(f.parent / ".." / "models" / "arm.xml"), "upper_arm")]
    assert s.arm.lengths.tolist() == KEYS["lengths"] and s.arm.link_radius == 0.02
    assert s.arm.limits.tau_max.tolist() == [40.0, 20.0, 8.0]


def test_explicit_keys_override_the_file():
    extra = "masses = [3.0, 2.0, 1.0]\n[arm.limits]\ntau_max = [50.0, 25.0, 10.0]"
    s = parse_scenario(TEXT.format(extra=extra), arm_reader=reader([]))
    assert s.arm.masses.tolist() == [3.0, 2.0, 1.0]
    assert s.arm.limits.tau_max.tolist() == [50.0, 25.0, 10.0]
    assert s.arm.limits.q_max.tolist() == [3.0, 2.0, 2.0]  # the file's, not overridden
    assert s.arm.lengths.tolist() == KEYS["lengths"]


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("", "arm.mjcf needs an MJCF reader: load the scenario with validate.load_scenario"),
        ("body = 3", "arm.body must be a non-empty string, got 3"),
    ],
)
def test_refusals_without_a_reader(extra, message):
    with pytest.raises(ScenarioError, match=re.escape(message)):
        parse_scenario(TEXT.format(extra=extra))


def test_body_without_mjcf_is_refused():
    text = TEXT.replace('mjcf = "../models/arm.xml"', "lengths = [0.4]\nmasses = [1.0]")
    with pytest.raises(
        ScenarioError, match=re.escape("arm.body names the chain's root body in arm.mjcf")
    ):
        parse_scenario(text.format(extra='body = "upper_arm"'))


def test_a_wrong_override_names_the_key():
    with pytest.raises(ScenarioError, match=re.escape("arm.masses must have 3 entries")):
        parse_scenario(TEXT.format(extra="masses = [1.0, 2.0]"), arm_reader=reader([]))
