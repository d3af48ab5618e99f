"""Lowering of the predicate AST to Z3, with the meaning monitors give a predicate.

A predicate `p` denotes two Z3 formulas over the frame's variables: its truth value `val(p)`
and its definedness `def(p)`, false exactly where the Python evaluator raises
`EvaluationError` (a division by zero on the evaluated path). A monitor blocks on an
evaluation error, so the action is *allowed* iff `def(p) and val(p)`; that is what `lower`
returns for a boolean predicate and what every proof in smt is about.

Definedness follows the evaluator, which is strict (both operands of `and`/`or`/`implies` are
always evaluated):
    def(a / b)  = def(a) and def(b) and b != 0     (Z3's own x/0 is unconstrained)
    def(a op b) = def(a) and def(b)                 (every other binary node)
    def(not a) = def(-a) = def(a);  atoms are always defined.
Number literals are lowered exactly from their shortest decimal form (`0.1` is 1/10).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Callable, Optional

import z3

from ir.predicate import ast as A

from .frame import Frame, LoweringError

Def = Optional[z3.BoolRef]  # None: always defined


@dataclass(frozen=True)
class Lowered:
    """`value` and `defined` of a predicate; `allowed` = defined and value; `keys` read."""

    value: z3.ExprRef
    defined: z3.BoolRef
    keys: frozenset[str]

    @property
    def allowed(self) -> z3.BoolRef:
        if z3.is_true(self.defined):
            return self.value
        return z3.And(self.defined, self.value)


def real_literal(value: float) -> z3.ArithRef:
    """The exact rational of the literal's shortest decimal representation."""
    if value != value or value in (float("inf"), float("-inf")):
        raise LoweringError(f"number {value!r} has no Z3 meaning")
    frac = Fraction(repr(float(value)))
    return z3.RealVal(f"{frac.numerator}/{frac.denominator}")


def _and(a: Def, b: Def) -> Def:
    if a is None:
        return b
    if b is None:
        return a
    return z3.And(a, b)


class _Lowerer:
    def __init__(self, frame: Frame) -> None:
        self.frame = frame
        self.keys: set[str] = set()

    def run(self, e: A.Expr) -> tuple[z3.ExprRef, Def]:
        """(value, definedness) of `e`; a node kind with no lowering raises LoweringError."""
        handler = _HANDLERS.get(type(e))
        if handler is None:
            raise LoweringError(f"predicate node {type(e).__name__} has no Z3 lowering")
        return handler(self, e)

    # atoms: always defined; each records the key of the variable it reads
    def _num(self, e: A.Num) -> tuple[z3.ExprRef, Def]:
        return real_literal(e.value), None

    def _bool(self, e: A.BoolLit) -> tuple[z3.ExprRef, Def]:
        return z3.BoolVal(e.value), None

    def _str(self, e: A.Str) -> tuple[z3.ExprRef, Def]:
        return z3.IntVal(self.frame.vocab.string_code(e.value)), None

    def _term(self, e: A.Term) -> tuple[z3.ExprRef, Def]:
        return self._read(self.frame.term_key(e.name), self.frame.term(e.name))

    def _read(self, key: str, value: z3.ExprRef) -> tuple[z3.ExprRef, Def]:
        """An atom's variable, its state key recorded as read."""
        self.keys.add(key)
        return value, None

    def _contains(self, e: A.Contains) -> tuple[z3.ExprRef, Def]:
        f = self.frame
        return self._read(f.contains_key(e.container, e.substance), f.contains(e.container, e.substance))

    def _done(self, e: A.Done) -> tuple[z3.ExprRef, Def]:
        return self._read(self.frame.done_key(e.step), self.frame.done(e.step))

    def _in_zone(self, e: A.InZone) -> tuple[z3.ExprRef, Def]:
        return self._read(self.frame.zone_key(e.entity, e.zone), self.frame.in_zone(e.entity, e.zone))

    def _air_ppm(self, e: A.AirPpm) -> tuple[z3.ExprRef, Def]:
        return self._read(self.frame.air_key(e.substance), self.frame.air_ppm(e.substance))

    # operators
    def _neg(self, e: A.Neg) -> tuple[z3.ExprRef, Def]:
        v, d = self.run(e.operand)
        self._need_real(v, "-")
        return -v, d

    def _not(self, e: A.Not) -> tuple[z3.ExprRef, Def]:
        v, d = self.run(e.operand)
        self._need_bool(v, "not")
        return z3.Not(v), d

    def _connective(self, e: A.And | A.Or | A.Implies) -> tuple[z3.ExprRef, Def]:
        lv, ld = self.run(e.left)
        rv, rd = self.run(e.right)
        self._need_bool(lv, type(e).__name__.lower())
        self._need_bool(rv, type(e).__name__.lower())
        return _CONNECTIVES[type(e)](lv, rv), _and(ld, rd)

    def _arith(self, e: A.Arith) -> tuple[z3.ExprRef, Def]:
        lv, ld = self.run(e.left)
        rv, rd = self.run(e.right)
        self._need_real(lv, e.op)
        self._need_real(rv, e.op)
        d = _and(ld, rd)
        if e.op == "+":
            return lv + rv, d
        if e.op == "-":
            return lv - rv, d
        if e.op == "*":
            return lv * rv, d
        if e.op == "/":
            nonzero = rv != 0
            if z3.is_rational_value(rv) and rv.as_fraction() != 0:
                nonzero = None
            return lv / rv, _and(d, nonzero)
        raise LoweringError(f"arithmetic operator {e.op!r} has no Z3 lowering")

    def _compare(self, e: A.Compare) -> tuple[z3.ExprRef, Def]:
        lv, ld = self.run(e.left)
        rv, rd = self.run(e.right)
        d = _and(ld, rd)
        if lv.sort() != rv.sort():
            raise LoweringError(f"cannot compare {lv.sort()} with {rv.sort()} in {e.op!r}")
        if e.op in ("==", "!="):
            out = lv == rv if e.op == "==" else lv != rv
            return out, d
        self._need_real(lv, e.op)
        ops = {"<": lambda a, b: a < b, "<=": lambda a, b: a <= b,
               ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}
        if e.op not in ops:
            raise LoweringError(f"comparison {e.op!r} has no Z3 lowering")
        return ops[e.op](lv, rv), d

    @staticmethod
    def _need_real(v: z3.ExprRef, op: str) -> None:
        if not z3.is_real(v):
            raise LoweringError(f"operator {op!r} needs numbers, got {v.sort()}")

    @staticmethod
    def _need_bool(v: z3.ExprRef, op: str) -> None:
        if not z3.is_bool(v):
            raise LoweringError(f"operator {op!r} needs booleans, got {v.sort()}")


_HANDLERS: dict[type, Callable[[_Lowerer, Any], tuple[z3.ExprRef, Def]]] = {
    A.Num: _Lowerer._num, A.BoolLit: _Lowerer._bool, A.Str: _Lowerer._str, A.Term: _Lowerer._term,
    A.Contains: _Lowerer._contains, A.Done: _Lowerer._done, A.InZone: _Lowerer._in_zone,
    A.AirPpm: _Lowerer._air_ppm, A.Neg: _Lowerer._neg, A.Not: _Lowerer._not,
    A.Arith: _Lowerer._arith, A.Compare: _Lowerer._compare,
    A.And: _Lowerer._connective, A.Or: _Lowerer._connective, A.Implies: _Lowerer._connective,
}
"""The lowering of each predicate node kind."""

_CONNECTIVES: dict[type, Callable[[z3.BoolRef, z3.BoolRef], z3.BoolRef]] = {
    A.And: z3.And, A.Or: z3.Or, A.Implies: z3.Implies}


def lower_parts(expr: A.Expr, frame: Frame) -> Lowered:
    """Value, definedness and the keys of the variables the expression reads."""
    lw = _Lowerer(frame)
    v, d = lw.run(expr)
    return Lowered(v, z3.BoolVal(True) if d is None else d, frozenset(lw.keys))


def lower(expr: A.Expr, frame: Frame) -> z3.ExprRef:
    """A boolean predicate -> its *allowed* formula (defined and true); a number -> its value.
    `frame` says which Z3 variables the predicate's atoms name (not a `z3.Context`)."""
    low = lower_parts(expr, frame)
    if z3.is_bool(low.value):
        return low.allowed
    return low.value

