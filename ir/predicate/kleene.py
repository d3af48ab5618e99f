"""Kleene's strong three-valued logic, statically: the condition under which a predicate is
*definitely* true when some of its atoms are unknown.

For a predicate e and a set U of unknown atoms (the atoms that read a missing value), the
evaluator (`ir.predicate.evaluate`) returns true, false, or raises `MissingTermError`
(unknown). `definitely(e, unknown)` builds T(e), a predicate over the known atoms only, with

    T(atom) = atom, F(atom) = not atom          (atom known)
    T(atom) = F(atom) = false                   (atom unknown)
    T(not a) = F(a),            F(not a) = T(a)
    T(a and b) = T(a) and T(b), F(a and b) = F(a) or F(b)
    T(a or b) = T(a) or T(b),   F(a or b) = F(a) and F(b)
    T(a implies b) = F(a) or T(b), F(a implies b) = T(a) and F(b)

so that, on every state, `evaluate(e)` is true iff T(e) holds and false iff F(e) holds, given
that e raises no evaluation error; `definitely` conjoins the condition for that (every division
with a known divisor has a non-zero one). A property test checks this against Z3. An atom is a leaf condition (term, `contains`, `done`,
`in_zone`, literal) or a comparison; a comparison is unknown when any term under it is.
"""

from __future__ import annotations

from typing import Callable

from ir.predicate import ast as A

Unknown = Callable[[A.Expr], bool]
_TRUE, _FALSE = A.BoolLit(True), A.BoolLit(False)


def _junction(a: A.Expr, b: A.Expr, absorbing: A.BoolLit, node: type) -> A.Expr:
    """`a and b` (absorbing false) or `a or b` (absorbing true), folding literals."""
    if a == absorbing or b == absorbing:
        return absorbing
    neutral = A.BoolLit(not absorbing.value)
    if a == neutral:
        return b
    return a if b == neutral else node(a, b)


def _and(a: A.Expr, b: A.Expr) -> A.Expr:
    return _junction(a, b, _FALSE, A.And)


def _or(a: A.Expr, b: A.Expr) -> A.Expr:
    return _junction(a, b, _TRUE, A.Or)


def _not(a: A.Expr) -> A.Expr:
    if isinstance(a, A.BoolLit):
        return A.BoolLit(not a.value)
    return a.operand if isinstance(a, A.Not) else A.Not(a)


def reads_unknown(e: A.Expr, unknown: Unknown) -> bool:
    """True when any node under e (e included) is an unknown atom."""
    return any(unknown(n) for n in A.walk(e))


def _pair(e: A.Expr, unknown: Unknown) -> tuple[A.Expr, A.Expr]:
    """(T(e), F(e))."""
    if isinstance(e, A.Not):
        t, f = _pair(e.operand, unknown)
        return f, t
    if isinstance(e, (A.And, A.Or, A.Implies)):
        lt, lf = _pair(e.left, unknown)
        rt, rf = _pair(e.right, unknown)
        if isinstance(e, A.And):
            return _and(lt, rt), _or(lf, rf)
        if isinstance(e, A.Or):
            return _or(lt, rt), _and(lf, rf)
        return _or(lf, rt), _and(lt, rf)
    if isinstance(e, A.BoolLit):
        return e, _not(e)
    if reads_unknown(e, unknown):
        return _FALSE, _FALSE
    return e, _not(e)


def _divisors_defined(e: A.Expr, unknown: Unknown) -> A.Expr:
    """`d != 0` for every division in e whose divisor d reads no unknown atom: evaluation
    raises on a zero divisor wherever the division sits, even inside an unknown atom or a
    side that Kleene's logic would not need (errors are never masked)."""
    out: A.Expr = _TRUE
    for n in A.walk(e):
        if isinstance(n, A.Arith) and n.op == "/" and not reads_unknown(n.right, unknown):
            out = _and(out, A.Compare("!=", n.right, A.Num(0.0)))
    return out


def definitely(e: A.Expr, unknown: Unknown) -> A.Expr:
    """T(e) and the definedness of every known division: holds iff e evaluates to true
    (Kleene), whatever the unknown atoms' values."""
    return _and(_divisors_defined(e, unknown), _pair(e, unknown)[0])


def definitely_false(e: A.Expr, unknown: Unknown) -> A.Expr:
    """F(e) and the definedness of every known division: holds iff e evaluates to false."""
    return _and(_divisors_defined(e, unknown), _pair(e, unknown)[1])
