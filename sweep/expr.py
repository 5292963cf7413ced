"""Derived keys: arithmetic on other scenario keys, parsed safely.

An expression such as ``1.0 - arm.lengths[0] - arm.lengths[2]`` is parsed with :mod:`ast`
and checked against a whitelist: numbers, scenario keys (names, ``.attribute`` and
``[index]`` as in :mod:`sweep.keys`), the binary operators ``+ - * / **``, unary ``+ -``
and parentheses. Anything else (calls, attribute tricks, comparisons, strings, names that
are not keys) is refused with a :class:`SweepError` naming the derived key. The text is
never passed to ``eval``: :meth:`Expression.evaluate` walks the checked tree itself, in
floating point.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .errors import SweepError
from .keys import Key, parse_key

__all__ = ["Expression", "parse_expression"]

#: Longest expression accepted [characters]; keeps the parser's recursion shallow.
MAX_LENGTH = 1000

_BINARY: dict[type[ast.operator], Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY: dict[type[ast.unaryop], Callable[[float], float]] = {
    ast.UAdd: operator.pos,
    ast.USub: operator.neg,
}
_ALLOWED = "numbers, scenario keys, + - * / ** and parentheses"


@dataclass(frozen=True)
class Expression:
    """A checked expression: ``text`` as written, ``keys`` it reads, in order of first use."""

    text: str
    keys: tuple[Key, ...]
    _tree: ast.expr

    def evaluate(self, lookup: Callable[[Key], Any]) -> float:
        """The value, with each key's value from ``lookup``; raises :class:`ArithmeticError`
        (division by zero, overflow, a complex or non-finite result) or
        :class:`TypeError` (a key whose value is not a number)."""
        value = _eval(self._tree, lookup)
        if isinstance(value, complex) or not math.isfinite(value):
            raise ArithmeticError(f"{self.text} = {value!r} is not a finite real number")
        return float(value)


def _key_text(node: ast.expr) -> str | None:
    """The dotted key a Name / Attribute / Subscript chain spells, or None."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        inner = _key_text(node.value)
        return None if inner is None else f"{inner}.{node.attr}"
    if isinstance(node, ast.Subscript):
        inner = _key_text(node.value)
        index = node.slice
        if (
            inner is None
            or not isinstance(index, ast.Constant)
            or type(index.value) is not int
            or index.value < 0
        ):
            return None
        return f"{inner}[{index.value}]"
    return None


def _what(node: ast.AST) -> str:
    names = {
        ast.Call: "a function call",
        ast.Compare: "a comparison",
        ast.BoolOp: "a boolean operator",
        ast.IfExp: "a conditional",
        ast.Lambda: "a lambda",
        ast.Subscript: "an index that is not a non-negative integer",
        ast.Attribute: "an attribute of something that is not a key",
    }
    for t, name in names.items():
        if isinstance(node, t):
            return name
    if isinstance(node, ast.Constant):
        return f"the constant {node.value!r}"
    if isinstance(node, ast.BinOp):
        return f"the operator {type(node.op).__name__}"
    if isinstance(node, ast.UnaryOp):
        return f"the operator {type(node.op).__name__}"
    return f"a {type(node).__name__} expression"


def parse_expression(text: Any, where: str) -> Expression:
    """Check ``text``; ``where`` names the derived key in messages."""
    if not isinstance(text, str):
        raise SweepError(f"{where} must be a string expression, got {text!r}")
    if len(text) > MAX_LENGTH:
        raise SweepError(f"{where}: expression longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval").body
    except SyntaxError as exc:
        raise SweepError(f"{where}: {text!r} is not an expression ({exc.msg})") from None
    keys: dict[str, Key] = {}

    def check(node: ast.expr) -> None:
        key = _key_text(node)
        if key is not None:
            keys.setdefault(key, parse_key(key, where))
            return
        if isinstance(node, ast.Constant):
            if type(node.value) not in (int, float):
                raise SweepError(f"{where}: only {_ALLOWED} are allowed; found {_what(node)}")
            return
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            check(node.left)
            check(node.right)
            return
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            check(node.operand)
            return
        raise SweepError(f"{where}: only {_ALLOWED} are allowed; found {_what(node)}")

    check(tree)
    return Expression(text, tuple(keys.values()), tree)


def _eval(node: ast.expr, lookup: Callable[[Key], Any]) -> float:
    key = _key_text(node)
    if key is not None:
        value = lookup(parse_key(key, key))
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"{key} is {value!r}, not a number")
        return float(value)
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.BinOp):
        return _BINARY[type(node.op)](_eval(node.left, lookup), _eval(node.right, lookup))
    if isinstance(node, ast.UnaryOp):
        return _UNARY[type(node.op)](_eval(node.operand, lookup))
    raise AssertionError("unchecked node")  # parse_expression admits no other node


def evaluation_order(derived: Mapping[str, Expression], where: str) -> list[str]:
    """The derived keys in an order where each comes after the derived keys it reads;
    :class:`SweepError` on a cycle."""
    order: list[str] = []
    state: dict[str, int] = {}

    def visit(name: str, chain: tuple[str, ...]) -> None:
        if state.get(name) == 2:
            return
        if state.get(name) == 1:
            loop = " -> ".join((*chain, name))
            raise SweepError(f"{where}: derived keys depend on each other in a cycle: {loop}")
        state[name] = 1
        for k in derived[name].keys:
            if k.text in derived:
                visit(k.text, (*chain, name))
        state[name] = 2
        order.append(name)

    for name in derived:
        visit(name, ())
    return order
