"""Derived expressions: arithmetic on scenario keys and nothing else, never eval."""

from __future__ import annotations

import math

import pytest

from sweep import SweepError
from sweep.expr import evaluation_order, parse_expression


def values(mapping):
    return lambda key: mapping[key.text]


def test_arithmetic_on_keys():
    e = parse_expression("1.0 - arm.lengths[0] - arm.lengths[2]", "d")
    assert [k.text for k in e.keys] == ["arm.lengths[0]", "arm.lengths[2]"]
    assert e.evaluate(values({"arm.lengths[0]": 0.25, "arm.lengths[2]": 0.5})) == 0.25
    e = parse_expression("-(duration ** 2) / 4 + +2 * obstacles[1].vertices[0][1]", "d")
    assert e.evaluate(values({"duration": 3, "obstacles[1].vertices[0][1]": 0.5})) == -1.25
    assert parse_expression("3", "d").evaluate(values({})) == 3.0


@pytest.mark.parametrize(
    ("text", "found"),
    [
        ("__import__('os').system('true')", "a function call"),
        ("abs(duration)", "a function call"),
        ("(1).real", "an attribute of something that is not a key"),
        ("duration > 1", "a comparison"),
        ("duration and 1", "a boolean operator"),
        ("1 if duration else 2", "a conditional"),
        ("lambda: 1", "a lambda"),
        ("'abc'", "the constant 'abc'"),
        ("True + 1", "the constant True"),
        ("duration % 2", "the operator Mod"),
        ("duration // 2", "the operator FloorDiv"),
        ("duration << 2", "the operator LShift"),
        ("~duration", "the operator Invert"),
        ("arm.lengths[-1]", "an index that is not a non-negative integer"),
        ("arm.lengths['x']", "an index that is not a non-negative integer"),
        ("arm.lengths[0:2]", "an index that is not a non-negative integer"),
        ("[duration]", "a List expression"),
        ("{'a': 1}", "a Dict expression"),
        ("(duration, 1)", "a Tuple expression"),
        ("(x := 3)", "a NamedExpr expression"),
        ("x := 3", "is not an expression"),
        ("duration; 1", "is not an expression"),
    ],
)
def test_anything_else_is_refused(text, found):
    with pytest.raises(SweepError) as info:
        parse_expression(text, 'derived."arm.masses[0]"')
    assert str(info.value).startswith('derived."arm.masses[0]": ')
    assert found in str(info.value)


def test_attribute_chains_are_keys_never_python_attributes():
    # duration.__class__ spells a (non-existent) scenario key: it is looked up in the
    # scenario data, never as a Python attribute, and the sweep file is refused.
    e = parse_expression("duration.__class__", "d")
    assert [k.text for k in e.keys] == ["duration.__class__"]
    from test_sweep_spec import spec

    with pytest.raises(SweepError, match="duration is not a table"):
        spec('[axes]\nduration = [1.0]\n[derived]\n"arm.masses[0]" = "duration.__class__"')


def test_not_strings_and_not_too_long():
    with pytest.raises(SweepError, match="must be a string expression"):
        parse_expression(1.5, "d")
    with pytest.raises(SweepError, match="longer than"):
        parse_expression("1+" * 600 + "1", "d")


def test_evaluation_failures_are_arithmetic_errors():
    lookup = values({"a": 0.0, "b": -1.0, "c": 1e300, "s": "text"})
    with pytest.raises(ZeroDivisionError):
        parse_expression("1 / a", "d").evaluate(lookup)
    with pytest.raises(ArithmeticError, match="not a finite real number"):
        parse_expression("b ** 0.5", "d").evaluate(lookup)
    with pytest.raises(ArithmeticError):
        parse_expression("c * c", "d").evaluate(lookup)  # inf
    with pytest.raises(OverflowError):
        parse_expression("c ** 2", "d").evaluate(lookup)
    with pytest.raises(TypeError, match="not a number"):
        parse_expression("s * 2", "d").evaluate(lookup)
    assert math.isclose(parse_expression("2 ** 0.5", "d").evaluate(lookup), math.sqrt(2))


def test_order_and_cycles():
    d = {k: parse_expression(v, k) for k, v in {"x": "y + 1", "y": "z * 2", "w": "1"}.items()}
    assert evaluation_order(d, "derived") == ["y", "x", "w"]
    d["z"] = parse_expression("x", "z")
    with pytest.raises(SweepError, match="cycle: x -> y -> z -> x"):
        evaluation_order(d, "derived")
