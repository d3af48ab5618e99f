"""Predicates precompiled into Python closure trees over `StateEnv` (the monitors' hot path).

`compile_expr(e)` returns `f(env) -> value` with exactly `ir.predicate.evaluate`'s meaning:
Kleene's three-valued `and`/`or`/`implies` over missing terms (both sides always evaluated;
an unknown result raises `MissingTermError`), `EvaluationError` on division by zero and on
non-finite numbers, raised wherever it occurs (never masked by a missing term). Term getters are bound once at compile time; common
shapes (`term OP number`, `term OP term`, `contains` of a CAS) get fused closures. No code is
generated or exec'd: spec files are untrusted.
"""

from __future__ import annotations

import operator
from typing import Any, Callable

from ir.enums import CLASS_PREFIX
from ir.predicate import ast as A
from ir.predicate.errors import EvaluationError, MissingTermError
from ir.predicate.evaluate import check_same_kind, kleene_connective
from semantics.env import TERM_GETTERS, StateEnv, getter_for

Fn = Callable[[StateEnv], Any]

_CMP: dict[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
    "==": operator.eq, "!=": operator.ne,
}
_INF = float("inf")


def _finite(v: float, what: str) -> float:
    if not (-_INF < v < _INF):
        raise EvaluationError(f"{what} is {v}, not a finite number")
    return v


def compile_expr(e: A.Expr) -> Fn:
    """Closure tree for `e` (recursive; predicate depth is bounded by the parser)."""
    if isinstance(e, (A.Num, A.Str, A.BoolLit)):
        value = e.value
        return lambda env: value
    if isinstance(e, A.Term):  # reached in a condition's place only (values: `_value_fn`)
        return typed_getter(e.name, True)
    if isinstance(e, A.Contains):
        return _contains(e.container, e.substance)
    if isinstance(e, A.Done):
        step = e.step
        return lambda env: step in env.state.done
    if isinstance(e, A.InZone):
        entity, zone = e.entity, e.zone
        return lambda env: env.in_zone(entity, zone)
    if isinstance(e, A.AirPpm):
        cas = e.substance
        return lambda env: env.air_ppm(cas)
    if isinstance(e, A.Neg):
        f = _value_fn(e.operand)
        return lambda env: -_finite(f(env), "operand of -")
    if isinstance(e, A.Arith):
        return _arith(e)
    if isinstance(e, A.Compare):
        return _compare(e)
    if isinstance(e, A.Not):
        f = compile_expr(e.operand)
        return lambda env: not f(env)
    if isinstance(e, (A.And, A.Or)) and _is_cas(e.left) and _is_cas(e.right):
        return _cas_pair(e)
    if isinstance(e, (A.And, A.Or, A.Implies)):
        return _connective(e, compile_expr(e.left), compile_expr(e.right), _KNOWN[type(e)])
    raise TypeError(f"not a predicate AST node: {type(e).__name__}")


def typed_getter(name: str, like: Any) -> Fn:
    """The getter of a term whose value must have the type of `like` (a bool for a
    condition, a float for a number, a str for an enum value). Core getters check their
    kind themselves; a lab-declared term's value is checked here, so that the string
    "false" is never read as a true condition, nor a string compared equal to a number."""
    g = getter_for(name)
    if name in TERM_GETTERS:
        return g
    if isinstance(like, bool):
        def cond(env: StateEnv) -> bool:
            v = g(env)
            if v is True or v is False:
                return v
            raise EvaluationError(f"term {name} has the value {v!r}, not a boolean")

        return cond
    want = (int, float) if isinstance(like, float) else str

    def value(env: StateEnv) -> Any:
        v = g(env)
        if isinstance(v, want) and not isinstance(v, bool):
            return v
        raise EvaluationError(f"term {name} has the value {v!r}, not a {'number' if want is not str else 'string'}")

    return value


def _value_fn(e: A.Expr) -> Fn:
    """A closure for a value (operand of arithmetic or a comparison)."""
    if isinstance(e, A.Term):
        return getter_for(e.name)
    return compile_expr(e)


def _or_missing(f: Fn, env: StateEnv) -> Any:
    """f(env), or the MissingTermError it raised."""
    try:
        return f(env)
    except MissingTermError as m:
        return m


_KNOWN: dict[type, Callable[[Any, Any], Any]] = {
    A.And: lambda a, b: a and b,
    A.Or: lambda a, b: a or b,
    A.Implies: lambda a, b: (not a) or b,
}


_UNSET: Any = object()
"""The left side's value before it was evaluated (tells which side raised)."""


def _connective(e: A.And | A.Or | A.Implies, l: Fn, r: Fn, known: Callable[[Any, Any], Any]) -> Fn:
    """`l op r` in Kleene's logic: both sides evaluated once; `known` when neither is missing
    (`and` inlined), `_kleene_missing` when one is."""
    inline_and = isinstance(e, A.And)

    def connective(env: StateEnv) -> Any:
        a = _UNSET
        try:
            a = l(env)
            b = r(env)
        except MissingTermError as m:
            return _kleene_missing(e, a, m, r, env)
        return (a and b) if inline_and else known(a, b)

    return connective


def _kleene_missing(e: A.And | A.Or | A.Implies, a: Any, m: MissingTermError, r: Fn, env: StateEnv) -> Any:
    """The connective once a side raised `m`: the left side's value `a` (or `_UNSET` when the
    left side raised), the right side evaluated only when it was not yet, each side a value or
    its MissingTermError, combined in Kleene's logic."""
    if a is _UNSET:
        return kleene_connective(e, m, _or_missing(r, env))
    return kleene_connective(e, a, m)


def _contains(role: str, sub: str) -> Fn:
    term = f"contains({role}, '{sub}')"
    if sub.startswith(CLASS_PREFIX):
        return lambda env: env.contains(role, sub)

    def cas(env: StateEnv) -> bool:
        c = env._roles.get(role)
        if c is None:
            c = env.container(role, term)
        if c.substances.get(sub, 0.0) > 0:
            return True
        if role in env._partial:  # not listed, but the contents are not fully known
            raise env.unknown_contents(role, term)
        return False

    return cas


def _is_cas(e: A.Expr) -> bool:
    return isinstance(e, A.Contains) and not e.substance.startswith(CLASS_PREFIX)


def _cas_pair(e: A.And | A.Or) -> Fn:
    """`contains(r1, a) and/or contains(r2, b)` for CAS a, b in one closure (Kleene: an unbound
    role is unknown, and decides the value only when the other side does not)."""
    assert isinstance(e.left, A.Contains) and isinstance(e.right, A.Contains)
    r1, a, r2, b = e.left.container, e.left.substance, e.right.container, e.right.substance
    t1, t2 = f"contains({r1}, '{a}')", f"contains({r2}, '{b}')"
    conj = isinstance(e, A.And)

    def pair(env: StateEnv) -> bool:
        roles = env._roles
        partial = env._partial
        try:
            c1 = roles.get(r1) or env.container(r1, t1)
            x: Any = c1.substances.get(a, 0.0) > 0 or (env.unknown_contents(r1, t1) if r1 in partial else False)
        except MissingTermError as m:
            x = m
        try:
            c2 = roles.get(r2) or env.container(r2, t2)
            y: Any = c2.substances.get(b, 0.0) > 0 or (env.unknown_contents(r2, t2) if r2 in partial else False)
        except MissingTermError as m:
            y = m
        if isinstance(x, bool) and isinstance(y, bool):
            return (x and y) if conj else (x or y)
        return kleene_connective(e, x, y)

    return pair


def _operand(e: A.Expr, what: str) -> Fn:
    """An arithmetic operand checked finite as `evaluate` does. Terms and `air_ppm` readings
    are checked by their getters and literals are finite, so only nested arithmetic (which
    can overflow) and non-finite literals get a wrapper."""
    f = typed_getter(e.name, 0.0) if isinstance(e, A.Term) else compile_expr(e)
    if isinstance(e, (A.Term, A.AirPpm)) or (isinstance(e, A.Num) and -_INF < e.value < _INF):
        return f
    return lambda env: _finite(f(env), what)


def _arith(e: A.Arith) -> Fn:
    generic = _arith_generic(e)
    return _fast_arith(e, generic) or generic


_OPS: dict[str, Callable[[Any, Any], Any]] = {"+": operator.add, "-": operator.sub, "*": operator.mul,
                                             "/": operator.truediv}


def _leaf(e: A.Expr) -> Fn | None:
    """The getter of a core term (it checks its own kind and finiteness) or a finite literal."""
    if isinstance(e, A.Term) and e.name in TERM_GETTERS:
        return TERM_GETTERS[e.name]
    if isinstance(e, A.Num) and -_INF < e.value < _INF:
        v = e.value
        return lambda env: v
    return None


def _fast_arith(e: A.Arith, generic: Fn) -> Fn | None:
    """`a op b` and `(a op1 b) op2 c` over core terms and finite literals in one closure: the
    same operations in the same order; whenever a value raises, is non-finite where the
    generic closure checks it, or a divisor is 0, the generic closure (`_arith_generic`)
    evaluates it instead and decides how it fails (Kleene's missing terms included)."""
    outer = _OPS[e.op]
    div = e.op == "/"
    b = _leaf(e.right)
    if b is None:
        return None
    a = _leaf(e.left)
    if a is not None:
        def binary(env: StateEnv) -> Any:
            try:
                x, y = a(env), b(env)
                if not div or y != 0.0:
                    return outer(x, y)
            except Exception:
                pass
            return generic(env)

        return binary
    if not isinstance(e.left, A.Arith):
        return None
    la, lb = _leaf(e.left.left), _leaf(e.left.right)
    if la is None or lb is None:
        return None
    inner, inner_div = _OPS[e.left.op], e.left.op == "/"

    def nested(env: StateEnv) -> Any:
        try:
            x, y = la(env), lb(env)
            if not inner_div or y != 0.0:
                v = inner(x, y)
                if -_INF < v < _INF:  # the generic closure checks a nested operand finite
                    w = b(env)
                    if not div or w != 0.0:
                        return outer(v, w)
        except Exception:
            pass
        return generic(env)

    return nested


def _arith_generic(e: A.Arith) -> Fn:
    op = e.op
    l, r = _operand(e.left, f"left of {op}"), _operand(e.right, f"right of {op}")
    fn = {"+": operator.add, "-": operator.sub, "*": operator.mul}.get(op)
    if fn is not None:
        def arith(env: StateEnv) -> float:
            try:
                a = l(env)
            except MissingTermError as m:
                _or_missing(r, env)  # its evaluation errors win over the missing term
                raise m
            return fn(a, r(env))

        return arith

    def div(env: StateEnv) -> float:
        try:
            a = l(env)
        except MissingTermError as m:
            if _or_missing(r, env) == 0.0:
                raise EvaluationError("division by zero") from None
            raise m
        b = r(env)
        if b == 0.0:
            raise EvaluationError("division by zero")
        return a / b

    return div


def _pair_of(l: Fn, r: Fn, cmp: Callable[[Any, Any], bool], kinds: bool = False) -> Fn:
    """cmp(l, r) with both sides evaluated: an evaluation error on the right wins over a
    missing term on the left. `kinds`: check that both values have one kind (numbers,
    strings or bools), as `ir.predicate.evaluate` does."""
    def compare(env: StateEnv) -> bool:
        try:
            a = l(env)
        except MissingTermError as m:
            _or_missing(r, env)
            raise m
        b = r(env)
        if kinds:
            check_same_kind(a, b)
        return cmp(a, b)

    return compare


def _compare(e: A.Compare) -> Fn:
    cmp = _CMP[e.op]
    if isinstance(e.left, A.Term) and isinstance(e.right, (A.Num, A.Str, A.BoolLit)):
        g, c = typed_getter(e.left.name, e.right.value), e.right.value
        return lambda env: cmp(g(env), c)
    if isinstance(e.right, A.Term) and isinstance(e.left, (A.Num, A.Str, A.BoolLit)):
        g, c = typed_getter(e.right.name, e.left.value), e.left.value
        return lambda env: cmp(c, g(env))
    if isinstance(e.left, A.Arith) and isinstance(e.right, A.Num):  # a literal never raises
        g, c = compile_expr(e.left), e.right.value
        return lambda env: cmp(g(env), c)
    if isinstance(e.right, A.Arith) and isinstance(e.left, A.Num):
        g, c = compile_expr(e.right), e.left.value
        return lambda env: cmp(c, g(env))
    extra = any(isinstance(x, A.Term) and x.name not in TERM_GETTERS for x in (e.left, e.right))
    if isinstance(e.left, A.Term) and isinstance(e.right, A.Term):
        return _pair_of(getter_for(e.left.name), getter_for(e.right.name), cmp, extra)
    return _pair_of(_value_fn(e.left), _value_fn(e.right), cmp, extra)
