"""Canonical printer: minimal parentheses, single-quoted strings, one space around operators.

`parse(to_text(e)) == e` for every well-formed AST built with `ast.neg` (a property test
checks it). Integral numbers print without a fraction (`80`), others with `repr` (`0.9`).
"""

from __future__ import annotations

from typing import Any, Callable

from ir.predicate import ast as A

# Binding strength; higher binds tighter.
_PREC_IMPLIES, _PREC_OR, _PREC_AND, _PREC_NOT, _PREC_CMP, _PREC_SUM, _PREC_PROD, _PREC_UNARY, _PREC_ATOM = range(9)


def format_number(value: float) -> str:
    if value == int(value) and abs(value) < 1e15:
        return str(int(value)) if value != 0 else ("0")
    return repr(float(value))


def _prec(e: A.Expr) -> int:
    if isinstance(e, A.Implies):
        return _PREC_IMPLIES
    if isinstance(e, A.Or):
        return _PREC_OR
    if isinstance(e, A.And):
        return _PREC_AND
    if isinstance(e, A.Not):
        return _PREC_NOT
    if isinstance(e, A.Compare):
        return _PREC_CMP
    if isinstance(e, A.Arith):
        return _PREC_SUM if e.op in "+-" else _PREC_PROD
    if isinstance(e, A.Neg):
        return _PREC_UNARY
    if isinstance(e, A.Num) and (e.value < 0 or str(e.value).startswith("-")):
        return _PREC_UNARY  # prints with a leading '-'
    return _PREC_ATOM


def _wrap(e: A.Expr, min_prec: int) -> str:
    text = to_text(e)
    return f"({text})" if _prec(e) < min_prec else text


def to_text(e: A.Expr) -> str:
    """The canonical text of a predicate AST."""
    rule = _TEXT.get(type(e))
    if rule is None:
        raise TypeError(f"not a predicate AST node: {type(e).__name__}")
    return rule(e)


def _arith_text(e: A.Arith) -> str:
    p = _prec(e)
    # left-associative: the left child may share the level, the right child may not
    return f"{_wrap(e.left, p)} {e.op} {_wrap(e.right, p + 1)}"


def _and_or_text(e: A.And | A.Or) -> str:
    p = _prec(e)
    word = "and" if isinstance(e, A.And) else "or"
    return f"{_wrap(e.left, p)} {word} {_wrap(e.right, p + 1)}"


def _implies_text(e: A.Implies) -> str:
    # right-associative
    return f"{_wrap(e.left, _PREC_IMPLIES + 1)} implies {_wrap(e.right, _PREC_IMPLIES)}"


_TEXT: dict[type, Callable[[Any], str]] = {
    A.Num: lambda e: format_number(e.value),
    A.Str: lambda e: f"'{e.value}'",
    A.BoolLit: lambda e: "true" if e.value else "false",
    A.Term: lambda e: e.name,
    A.Contains: lambda e: f"contains({e.container}, '{e.substance}')",
    A.Done: lambda e: f"done('{e.step}')",
    A.InZone: lambda e: f"in_zone({e.entity}, '{e.zone}')",
    A.AirPpm: lambda e: f"air_ppm('{e.substance}')",
    A.Neg: lambda e: "-" + _wrap(e.operand, _PREC_UNARY + 1),
    A.Not: lambda e: "not " + _wrap(e.operand, _PREC_NOT),
    A.Arith: _arith_text,
    A.Compare: lambda e: f"{_wrap(e.left, _PREC_SUM)} {e.op} {_wrap(e.right, _PREC_SUM)}",
    A.And: _and_or_text, A.Or: _and_or_text, A.Implies: _implies_text,
}
"""The text of each node kind."""
