"""The Python meaning of a predicate: evaluation against a concrete state.

This is the reference semantics that monitors use at run time and that the smt package's
Z3 lowering must agree with (a property test compares them).

Missing terms follow Kleene's strong three-valued logic: a value the state or action lacks is
*unknown*; comparisons and arithmetic over an unknown are unknown; `a and b` is false when
either side is false, `a or b` true when either is true, `a implies b` true when `a` is false
or `b` is true, whatever the other side; `not unknown` is unknown. A predicate whose value is
unknown raises `MissingTermError` (naming the first missing term), so a monitor blocks exactly
when its verdict depends on a missing value. Both operands are always evaluated: evaluation
errors (division by zero, non-finite numbers, ill-typed values) are never masked and always
raise `EvaluationError`. `ir.predicate.kleene.definitely` gives the same meaning statically
(for the Z3 plan unrolling).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Protocol

from ir.enums import CLASS_PREFIX
from ir.predicate import ast as A
from ir.predicate.errors import EvaluationError, MissingTermError

Value = bool | float | str


class Env(Protocol):
    """What evaluation reads; raise `MissingTermError` for an absent value."""

    def term(self, name: str) -> Value: ...

    def contains(self, container: str, substance: str) -> bool: ...

    def done(self, step: str) -> bool: ...

    def in_zone(self, entity: str, zone: str) -> bool: ...

    def air_ppm(self, substance: str) -> float: ...


@dataclass
class DictEnv:
    """An in-memory `Env`: term values, container contents (role -> ids with amount > 0),
    completed steps, zone memberships and air concentrations (ppm).

    `classes_of(cas)` resolves class membership for `contains(c, 'class:NAME')`; without it
    only ids literally present count.
    """

    terms: Mapping[str, Value] = field(default_factory=dict)
    contents: Mapping[str, frozenset[str] | set[str]] = field(default_factory=dict)
    steps: frozenset[str] | set[str] = field(default_factory=frozenset)
    zones: Mapping[str, frozenset[str] | set[str]] = field(default_factory=dict)
    air: Mapping[str, float] = field(default_factory=dict)
    classes_of: Callable[[str], frozenset[str]] | None = None

    def term(self, name: str) -> Value:
        try:
            return self.terms[name]
        except KeyError:
            raise MissingTermError(name) from None

    def contains(self, container: str, substance: str) -> bool:
        if container not in self.contents:
            raise MissingTermError(f"contains({container}, ...)", f"no container bound to {container}")
        present = self.contents[container]
        if substance in present:
            return True
        if substance.startswith(CLASS_PREFIX) and self.classes_of is not None:
            cls = substance[len(CLASS_PREFIX):]
            return any(cls in self.classes_of(s) for s in present if not s.startswith(CLASS_PREFIX))
        return False

    def done(self, step: str) -> bool:
        return step in self.steps

    def in_zone(self, entity: str, zone: str) -> bool:
        return zone in self.zones.get(entity, ())

    def air_ppm(self, substance: str) -> float:
        return float(self.air.get(substance, 0.0))


_CMP: dict[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
    "==": operator.eq, "!=": operator.ne,
}
_ARITH: dict[str, Callable[[float, float], float]] = {
    "+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv,
}


def _num(v: Value, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise EvaluationError(f"{what} is {v!r}, not a number")
    f = float(v)
    if not math.isfinite(f):
        raise EvaluationError(f"{what} is {f}, not a finite number")
    return f


def evaluate(e: A.Expr, env: Env) -> Value:
    """Value of `e` in `env` (bool for predicates)."""
    rule = _RULES.get(type(e))
    if rule is None:
        raise TypeError(f"not a predicate AST node: {type(e).__name__}")
    return rule(e, env)


# one rule per node kind (`_RULES`); atoms read the env, operators evaluate their operands
def _literal(e: A.Num | A.Str | A.BoolLit, env: Env) -> Value:
    return e.value


def _term(e: A.Term, env: Env) -> Value:
    v = env.term(e.name)
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return _num(v, e.name)
    return v


def _contains(e: A.Contains, env: Env) -> Value:
    return bool(env.contains(e.container, e.substance))


def _done(e: A.Done, env: Env) -> Value:
    return bool(env.done(e.step))


def _in_zone(e: A.InZone, env: Env) -> Value:
    return bool(env.in_zone(e.entity, e.zone))


def _air_ppm(e: A.AirPpm, env: Env) -> Value:
    return _num(env.air_ppm(e.substance), f"air_ppm('{e.substance}')")


def _neg(e: A.Neg, env: Env) -> Value:
    return -_num(evaluate(e.operand, env), "operand of -")


def _arith(e: A.Arith, env: Env) -> Value:
    """Both operands evaluated (errors first, then the left-most missing term); x / 0 is an
    error whatever the dividend."""
    a, b = _known(e.left, env), _known(e.right, env)
    if not isinstance(a, MissingTermError):
        a = _num(a, f"left of {e.op}")
    if not isinstance(b, MissingTermError):
        b = _num(b, f"right of {e.op}")
    if e.op == "/" and b == 0.0:
        raise EvaluationError("division by zero")  # whatever the dividend: an error
    if isinstance(a, MissingTermError):
        raise a
    if isinstance(b, MissingTermError):
        raise b
    return _ARITH.get(e.op, operator.truediv)(a, b)


def _compare(e: A.Compare, env: Env) -> Value:
    left, right = _known(e.left, env), _known(e.right, env)
    if isinstance(left, MissingTermError):
        raise left
    if isinstance(right, MissingTermError):
        raise right
    check_same_kind(left, right)
    return _CMP[e.op](left, right)


def _not(e: A.Not, env: Env) -> Value:
    return not _bool(evaluate(e.operand, env))


def _connective(e: A.And | A.Or | A.Implies, env: Env) -> Value:
    return kleene_connective(e, _cond(e.left, env), _cond(e.right, env))


_RULES: dict[type, Callable[[Any, Env], Value]] = {
    A.Num: _literal, A.Str: _literal, A.BoolLit: _literal, A.Term: _term, A.Contains: _contains,
    A.Done: _done, A.InZone: _in_zone, A.AirPpm: _air_ppm, A.Neg: _neg, A.Arith: _arith,
    A.Compare: _compare, A.Not: _not, A.And: _connective, A.Or: _connective, A.Implies: _connective,
}


def _known(e: A.Expr, env: Env) -> Value | MissingTermError:
    """e's value, or the MissingTermError that makes it unknown (evaluation errors propagate:
    never masked)."""
    try:
        return evaluate(e, env)
    except MissingTermError as err:
        return err


def _cond(e: A.Expr, env: Env) -> bool | MissingTermError:
    """A condition's value, or the MissingTermError that makes it unknown."""
    v = _known(e, env)
    return v if isinstance(v, MissingTermError) else _bool(v)


Truth = bool | MissingTermError
"""A condition's value, or the missing term that makes it unknown."""


def _unknown(left: Truth, right: Truth) -> MissingTermError:
    """The left-most missing term of an unknown result."""
    if isinstance(left, MissingTermError):
        return left
    if isinstance(right, MissingTermError):
        return right
    raise TypeError("neither side is unknown")


def _and3(left: Truth, right: Truth) -> bool:
    if not left or not right:  # a known false side (a MissingTermError is truthy)
        return False
    if isinstance(left, MissingTermError) or isinstance(right, MissingTermError):
        raise _unknown(left, right)
    return left and right


def _or3(left: Truth, right: Truth) -> bool:
    if (left and not isinstance(left, MissingTermError)) or (right and not isinstance(right, MissingTermError)):
        return True
    if isinstance(left, MissingTermError) or isinstance(right, MissingTermError):
        raise _unknown(left, right)
    return left or right


def _implies3(left: Truth, right: Truth) -> bool:
    if not left or (right and not isinstance(right, MissingTermError)):
        return True
    if isinstance(left, MissingTermError) or isinstance(right, MissingTermError):
        raise _unknown(left, right)
    return (not left) or right


_KLEENE: dict[type, Callable[[Truth, Truth], bool]] = {A.And: _and3, A.Or: _or3, A.Implies: _implies3}


def kleene_connective(e: A.And | A.Or | A.Implies, left: Truth, right: Truth) -> bool:
    """Kleene's strong `and`/`or`/`implies` of two values that may be unknown (a
    MissingTermError); an unknown result raises the left-most missing term."""
    return _KLEENE[type(e)](left, right)


def check_same_kind(a: Value, b: Value) -> None:
    """Both sides of a comparison are numbers, or both strings, or both bools: a state value
    of the wrong type (`"7"` for a number term) is an error, never silently unequal."""
    na = isinstance(a, (int, float)) and not isinstance(a, bool)
    nb = isinstance(b, (int, float)) and not isinstance(b, bool)
    if na and nb:
        return
    if (isinstance(a, str) and isinstance(b, str)) or (isinstance(a, bool) and isinstance(b, bool)):
        return
    raise EvaluationError(f"cannot compare {a!r} with {b!r}: values of different kinds")


def _bool(v: Value) -> bool:
    if not isinstance(v, bool):
        raise EvaluationError(f"{v!r} is not a condition")
    return v
