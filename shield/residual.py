"""Numeric expressions of one action parameter x, evaluated in two stages (for repairs).

`stage(e, name)` splits a numeric expression e (numbers, terms, `air_ppm`, `-`, + - * /)
that reads the term `name` (`action.volume_ml`, ...) into
- the maximal subexpressions that do not read it, evaluated once per repair on the env
  (`Staged.consts(env)`, with the closures of `shield.fastpath`), and
- a residual `value(consts, x)` that redoes only the operations that involve x.
The residual performs the same floating-point operations in the same order as the closure
of e does on an env whose action has x, so it returns the same number, and it raises
wherever that closure raises: a constant part that raised (`consts` returns None: every x
raises), division by zero (Python's ZeroDivisionError), a non-finite nested result. The
caller checks x finite once (the action getter's check). Only *whether* it raises matters
to a repair (a candidate whose check raises is not feasible), not which error. Other shapes
are not staged (`stage` returns None); the repair then evaluates the full closures.

A residual in which x is read once, through a chain of `-` and of + - * / with a constant
part on the other side (`(dest.volume_ml + x) / dest.capacity_ml`, `x * 2 - c`, ...), is
precompiled into that chain of steps (`Step`) and run by one loop (`_chain_of`; two
arithmetic steps unrolled, `_chain2`): the same operations on the same operands in the same
order, the same finiteness checks, one Python call per value instead of one per node.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass
from typing import Any, Callable

from ir.predicate import ast as A
from ir.predicate.errors import EvaluationError
from semantics.env import StateEnv
from shield.fastpath import Fn, compile_expr

Residual = Callable[[list[Any], float], Any]
_INF = float("inf")
_OPS: dict[str, Callable[[Any, Any], Any]] = {"+": operator.add, "-": operator.sub,
                                             "*": operator.mul, "/": operator.truediv}


def _finite(v: Any) -> Any:
    if not (-_INF < v < _INF):
        raise EvaluationError(f"{v} is not a finite number")
    return v


@dataclass(frozen=True, eq=False)
class Staged:
    """e = value(consts(env), x)."""

    parts: tuple[Fn, ...]
    value: Residual
    fixed: bool = False
    """e does not read x: value(c, x) is c[0], its only constant part."""
    literals: tuple[Any, ...] | None = None
    """The constant parts when every one is a finite number literal (consts needs no env)."""
    chain: tuple[Step, ...] | None = None
    """The steps from x out to e when e reads x once through at most two arithmetic steps
    (no `-x`), each with one constant part (part i of step i's index): value runs them
    (`shield.kernels` evaluates them inline). None for any other shape."""

    def consts(self, env: StateEnv) -> list[Any] | None:
        """The constant parts on env; None when one raises (then e raises for every x)."""
        if self.literals is not None:
            return list(self.literals)
        parts = self.parts
        try:
            if len(parts) == 1:
                return [parts[0](env)]
            if len(parts) == 2:
                return [parts[0](env), parts[1](env)]
            return [f(env) for f in parts]
        except Exception:
            return None


_ADD, _SUB, _MUL, _DIV, _NEG = range(5)
_STEP_OF = {"+": _ADD, "-": _SUB, "*": _MUL, "/": _DIV}
Step = tuple[int, int, bool, bool]
"""(operation, constant part index, x's side is the left operand, check x's side finite
first): one node of a chain, applied to the value v computed so far from x."""


def _chain_of(steps: tuple[Step, ...]) -> Residual:
    """The residual of a chain: each step's operation on v (the value so far from x) and its
    constant part, with the residual's finiteness check on v where it has one."""
    def run(c: list[Any], x: float) -> Any:
        v: Any = x
        for op, i, x_left, check in steps:
            if check and not (-_INF < v < _INF):
                raise EvaluationError(f"{v} is not a finite number")
            if op == _NEG:
                v = -v
                continue
            k = c[i]
            if op == _ADD:
                v = v + k if x_left else k + v
            elif op == _SUB:
                v = v - k if x_left else k - v
            elif op == _MUL:
                v = v * k if x_left else k * v
            else:
                v = v / k if x_left else k / v
        return v

    return run


_FN_OF: dict[int, Callable[[Any, Any], Any]] = {_ADD: operator.add, _SUB: operator.sub,
                                                _MUL: operator.mul, _DIV: operator.truediv}


def _chain2(first: Step, second: Step) -> Residual:
    """`_chain_of` for two arithmetic steps (no `-x`), unrolled: the same operations on the
    same operands in the same order, the same finiteness checks (a repair's kernel runs
    it several times per call: `(dest.volume_ml + x) / dest.capacity_ml`)."""
    op0, i0, left0, check0 = first
    op1, i1, left1, check1 = second
    f0, f1 = _FN_OF[op0], _FN_OF[op1]

    def run(c: list[Any], x: float) -> Any:
        if check0 and not (-_INF < x < _INF):
            raise EvaluationError(f"{x} is not a finite number")
        v = f0(x, c[i0]) if left0 else f0(c[i0], x)
        if check1 and not (-_INF < v < _INF):
            raise EvaluationError(f"{v} is not a finite number")
        return f1(v, c[i1]) if left1 else f1(c[i1], v)

    return run


def _reads(e: A.Expr, name: str) -> bool:
    return any(isinstance(n, A.Term) and n.name == name for n in A.walk(e))


# A compiled operand: ("c", i) the constant part i, ("x",) x itself, ("f", residual).
Operand = tuple[Any, ...]


def _binary(op: Callable[[Any, Any], Any], l: Operand, r: Operand) -> Residual:
    """op(l, r) specialised on the operand kinds (fewer calls per evaluation)."""
    if l[0] == "c" and r[0] == "x":
        i = l[1]
        return lambda c, x: op(c[i], x)
    if l[0] == "x" and r[0] == "c":
        j = r[1]
        return lambda c, x: op(x, c[j])
    if l[0] == "f" and r[0] == "c":
        f, j = l[1], r[1]
        return lambda c, x: op(f(c, x), c[j])
    if l[0] == "c" and r[0] == "f":
        i, g = l[1], r[1]
        return lambda c, x: op(c[i], g(c, x))
    lf, rf = _as_fn(l), _as_fn(r)
    return lambda c, x: op(lf(c, x), rf(c, x))


def _as_fn(o: Operand) -> Residual:
    if o[0] == "c":
        i = o[1]
        return lambda c, x: c[i]
    if o[0] == "x":
        return lambda c, x: x
    return o[1]


def stage(e: A.Expr, name: str) -> Staged | None:
    """e staged for the term `name`, or None for a shape that is not (module doc)."""
    parts: list[Fn] = []
    literals: list[Any] = []

    def const(sub: A.Expr, checked: bool) -> Operand:
        """A part without x; `checked`: an arithmetic operand, which fastpath checks finite."""
        if isinstance(sub, A.Num) and -_INF < sub.value < _INF:
            literals.append(sub.value)
        f = compile_expr(sub)
        if checked and not isinstance(sub, (A.Term, A.AirPpm)) and not (
                isinstance(sub, A.Num) and -_INF < sub.value < _INF):
            g = f
            f = lambda env: _finite(g(env))  # noqa: E731
        parts.append(f)
        return ("c", len(parts) - 1)

    def go(n: A.Expr, checked: bool) -> Operand | None:
        if not _reads(n, name):
            return const(n, checked)
        if isinstance(n, A.Term):
            return ("x",)
        if isinstance(n, A.Neg):
            o = go(n.operand, False)
            if o is None:
                return None
            f = _as_fn(o)
            return ("f", lambda c, x: -_finite(f(c, x)))
        if isinstance(n, A.Arith):
            l, r = go(n.left, True), go(n.right, True)
            if l is None or r is None:
                return None
            if l[0] == "f" and isinstance(n.left, (A.Arith, A.Neg)):  # nested: checked finite
                lf = l[1]
                l = ("f", lambda c, x: _finite(lf(c, x)))
            if r[0] == "f" and isinstance(n.right, (A.Arith, A.Neg)):
                rf = r[1]
                r = ("f", lambda c, x: _finite(rf(c, x)))
            return ("f", _binary(_OPS[n.op], l, r))
        return None  # x under a node of another kind: not staged

    top = go(e, False)
    if top is None:
        return None
    lits = tuple(literals) if len(literals) == len(parts) else None
    if top[0] == "c":
        return Staged(tuple(parts), _as_fn(top), fixed=True, literals=lits)
    steps = _chain(e, name, parts_before=[])
    short = tuple(steps) if steps is not None and len(steps) <= 2 and all(s[0] != _NEG for s in steps) else None
    if steps is not None and len(steps) == 2 and _NEG not in (steps[0][0], steps[1][0]):
        return Staged(tuple(parts), _chain2(steps[0], steps[1]), literals=lits, chain=short)
    if steps is not None and len(steps) > 1:
        return Staged(tuple(parts), _chain_of(tuple(steps)), literals=lits)
    return Staged(tuple(parts), _as_fn(top), literals=lits, chain=short)


def _chain(e: A.Expr, name: str, parts_before: list[int]) -> list[Step] | None:
    """The steps from x out to e when x is read once along a path of `-` and arithmetic with
    a constant operand (the constant parts numbered in `stage`'s order), else None.
    `parts_before`: a one-element counter of the constant parts `stage` made before e."""
    if not parts_before:
        parts_before.append(0)
    if isinstance(e, A.Term) and e.name == name:
        return []
    if isinstance(e, A.Neg):
        inner = _chain(e.operand, name, parts_before)
        return None if inner is None else inner + [(_NEG, -1, True, True)]
    if not isinstance(e, A.Arith):
        return None
    left_x, right_x = _reads(e.left, name), _reads(e.right, name)
    if left_x == right_x:
        return None
    if left_x:
        inner = _chain(e.left, name, parts_before)
        k = parts_before[0]  # the right operand is the next constant part
        parts_before[0] += 1
        nested = isinstance(e.left, (A.Arith, A.Neg))
    else:
        k = parts_before[0]
        parts_before[0] += 1
        inner = _chain(e.right, name, parts_before)
        nested = isinstance(e.right, (A.Arith, A.Neg))
    if inner is None:
        return None
    return inner + [(_STEP_OF[e.op], k, left_x, nested)]
