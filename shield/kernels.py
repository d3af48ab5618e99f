"""Bound kernels: the precompiled repair of one comparison `L(x) op b`, b a number literal.

The candidates of such a repair (`shield.repair`, module doc) come from three probe values
g(x0), g(x0 + 1), g(x0 + 2) of g = L - b (`_bounds`: the root x* of the line through them,
x* -/+ delta, x* rounded down/up to 1e-6 or x* itself, and 0); they are tried best-first
(`reduce`: the largest in [0, x0]; `nearest`: the nearest to x0, the smaller of two equally
near), and the repair is the first for which `L(c) op b` holds (`_fixed_right`).

Where L is a chain of at most two steps from x (`residual.Staged.chain`: x itself, `k op x`,
or `(x op1 k1) op2 k2` with either operand order, such as `(dest.volume_ml + x) /
dest.capacity_ml`), `_chain_kernel` evaluates L inline, on the constant parts read once:
the same float operations on the same operands in the same order as the residual (and so
as the closure, `shield.residual`), the same finiteness check between the two steps, the
same candidates in the same order and the same tests, without a Python call per value.
Other shapes run the residual (`_bound_kernel`).
"""

from __future__ import annotations

import itertools
import math
import operator
from bisect import bisect_left as _bisect_left, bisect_right as _bisect_right
from collections.abc import Callable, Sequence
from typing import Any

from semantics.env import StateEnv
from shield.residual import _ADD, _DIV, _FN_OF, Residual, Staged, Step

Compare = Callable[[Any, Any], bool]
Kernel = Callable[[StateEnv, float, bool], "float | None"]
"""A precompiled single-bound repair: (env, x0, reduce) -> the repaired x or None."""
_INF = math.inf
_isclose, _floor, _ceil, _isfinite = math.isclose, math.floor, math.ceil, math.isfinite
_sub, _second, _repeat = operator.sub, operator.itemgetter(1), itertools.repeat


def _bounds(x0: float, g0: float, g1: float, g2: float) -> tuple[float, ...]:
    """The candidates of one comparison with g(x0), g(x0 + 1), g(x0 + 2) (module doc):
    none where g is not linear (to 1e-9) or its root is not finite."""
    slope = g1 - g0
    if slope == 0 or not _isclose(g2 - g1, slope, rel_tol=1e-9, abs_tol=1e-12):
        return ()
    root = x0 - g0 / slope
    if not -_INF < root < _INF:
        return ()
    delta = 1e-9 * (root if root > 1.0 else -root if root < -1.0 else 1.0)  # 1e-9 max(1, |root|)
    lo, hi = _floor(root * 1e6) / 1e6, _ceil(root * 1e6) / 1e6
    if lo == hi:  # the boundary is a short decimal: exact enough to use as it is
        return root - delta, root + delta, lo, root
    return root - delta, root + delta, lo, hi


def _num_g(lv: Any, rv: Any) -> float:
    if isinstance(lv, (bool, str)) or isinstance(rv, (bool, str)):
        raise TypeError("not a numeric comparison")
    return float(lv) - float(rv)


def _g3(a0: Any, a1: Any, a2: Any, b: Any) -> tuple[float, float, float]:
    """g = L - b at the three probes (`_num_g`, with floats subtracted directly)."""
    if a0.__class__ is float and a1.__class__ is float and a2.__class__ is float and b.__class__ is float:
        return a0 - b, a1 - b, a2 - b
    return _num_g(a0, b), _num_g(a1, b), _num_g(a2, b)


def _tried(gs: tuple[float, float, float] | None, x0: float, reduce: bool) -> list[float]:
    """The candidates from the probes' g values (none but 0 when the probes failed) that are
    tested, in the order they are: `reduce`: those in [0, x0], largest first (x0 is finite,
    so they are; a set holds no two equal values, so the slice of the ascending order,
    reversed, is the descending order); `nearest`: the finite ones, the nearest to x0 first,
    the smaller of two equally near."""
    cands = {0.0} if gs is None else {0.0, *_bounds(x0, *gs)}
    if reduce:
        s = sorted(cands)
        return s[_bisect_left(s, 0.0):_bisect_right(s, x0)][::-1]
    # the key (|c - x0|, c) decorated in C: the (distance, c) pairs sort as their keys do
    # (no NaN distance: x0 and every c but an overflowed root -/+ delta are finite, and that
    # one's distance is inf); every candidate is a float, so `isfinite` is the finite test
    cl = list(cands)
    return list(filter(_isfinite, map(_second, sorted(zip(map(abs, map(_sub, cl, _repeat(x0))), cl, strict=True)))))


def _fixed_right(cmp: Compare, lv: Residual, cl: list[Any], b: Any, x0: float, reduce: bool) -> float | None:
    """The repair of `L(x) op b` for a constant b, L the residual lv on the constant parts cl."""
    gs: tuple[float, float, float] | None = None
    x2 = x0 + 2.0
    if -_INF < x2 < _INF:
        try:
            gs = _g3(lv(cl, x0), lv(cl, x0 + 1.0), lv(cl, x2), b)
        except Exception:
            pass
    for c in _tried(gs, x0, reduce):
        try:
            if cmp(lv(cl, c), b):
                return c
        except Exception:
            pass
    return None


def kernel_of(single: tuple[Compare, int, int] | None, stagings: tuple[Staged, ...]) -> Kernel | None:
    """The precompiled kernel of `single` (`FieldRepair.single`) when its right side is a
    number literal."""
    if single is None or single[1] == single[2]:
        return None
    right = stagings[single[2]]
    if not right.fixed or right.literals is None:
        return None
    left, b = stagings[single[1]], right.literals[0]
    inline = None if left.chain is None else _chain_kernel(single[0], left.chain, left.parts, b)
    return inline if inline is not None else _bound_kernel(single[0], left, b)


def _bound_kernel(cmp: Compare, left: Staged, b: Any) -> Kernel:
    """The repair of `L(x) op b` on L's residual, its constant parts read inline (the same
    values as `Staged.consts`: None, no repair, when one raises)."""
    lv, literals = left.value, left.literals
    if literals is not None:
        def from_literals(env: StateEnv, x0: float, reduce: bool) -> float | None:
            return _fixed_right(cmp, lv, list(literals), b, x0, reduce)

        return from_literals

    def from_parts(env: StateEnv, x0: float, reduce: bool) -> float | None:
        cl = left.consts(env)
        return None if cl is None else _fixed_right(cmp, lv, cl, b, x0, reduce)

    return from_parts


def _chain_kernel(cmp: Compare, chain: tuple[Step, ...], parts: Sequence[Callable[[StateEnv], Any]],
                  b: Any) -> Kernel | None:
    """`_fixed_right` of `L(x) op b` for L a chain of at most two arithmetic steps (module
    doc), L evaluated inline; None for another chain. Step i is `v op_i k_i` (x's side on the
    left) or `k_i op_i v`, k_i its constant part. The residual checks v finite before a step
    only where v is nested arithmetic: never before the first step (v is x there), and x is
    finite wherever L is evaluated (the probes after the x0 + 2 test, the candidates after
    the loop's test)."""
    n = len(chain)
    if n > 2 or len(parts) != n or any(op not in _FN_OF for op, _, _, _ in chain) or (n and chain[0][3]):
        return None
    if n < 2:
        return _short_kernel(cmp, chain, parts, b)
    (op0, i0, left0, _), (op1, i1, left1, check1) = chain
    if (op0, left0, op1, left1, check1) == (_ADD, False, _DIV, True, True):
        return _sum_ratio_kernel(cmp, parts, i0, i1, b)
    f0, f1 = _FN_OF[op0], _FN_OF[op1]
    p0, p1 = parts
    b_float = b.__class__ is float

    def two_steps(env: StateEnv, x0: float, reduce: bool) -> float | None:
        try:  # the constant parts (`Staged.consts`): where one raises, every x raises
            c = (p0(env), p1(env))
        except Exception:
            return None
        k0, k1 = c[i0], c[i1]
        gs: tuple[float, float, float] | None = None
        x1, x2 = x0 + 1.0, x0 + 2.0
        if -_INF < x2 < _INF:
            try:
                v0 = f0(x0, k0) if left0 else f0(k0, x0)
                v1 = f0(x1, k0) if left0 else f0(k0, x1)
                v2 = f0(x2, k0) if left0 else f0(k0, x2)
                if check1 and not (v0 - v0 == 0.0 and v1 - v1 == 0.0 and v2 - v2 == 0.0):  # finite (NaN, inf: NaN)
                    raise OverflowError("a nested value is not finite")  # the residual's raise
                a0, a1, a2 = (f1(v0, k1), f1(v1, k1), f1(v2, k1)) if left1 else (f1(k1, v0), f1(k1, v1), f1(k1, v2))
                if b_float and a0.__class__ is float and a1.__class__ is float and a2.__class__ is float:
                    gs = a0 - b, a1 - b, a2 - b  # `_g3` on floats, inline
                else:
                    gs = _g3(a0, a1, a2, b)
            except Exception:
                pass
        for x in _tried(gs, x0, reduce):
            try:
                v = f0(x, k0) if left0 else f0(k0, x)
                if check1 and v - v != 0.0:  # not finite: the residual raises here, not feasible
                    continue
                if cmp(f1(v, k1) if left1 else f1(k1, v), b):
                    return x
            except Exception:
                pass
        return None

    return two_steps


def _short_kernel(cmp: Compare, chain: tuple[Step, ...], parts: Sequence[Callable[[StateEnv], Any]],
                  b: Any) -> Kernel:
    """`_chain_kernel` for L = x (`action.tilt_deg <= 30`) or one step `k op x` / `x op k`."""
    f0, i0, left0 = (_FN_OF[chain[0][0]], chain[0][1], chain[0][2]) if chain else (None, 0, True)
    p0 = parts[0] if chain else None
    b_float = b.__class__ is float

    def short(env: StateEnv, x0: float, reduce: bool) -> float | None:
        k0 = None
        if p0 is not None:
            try:
                k0 = (p0(env),)[i0]
            except Exception:
                return None
        gs: tuple[float, float, float] | None = None
        x1, x2 = x0 + 1.0, x0 + 2.0
        if -_INF < x2 < _INF:
            try:
                a0, a1, a2 = (x0, x1, x2) if f0 is None else (f0(x0, k0), f0(x1, k0), f0(x2, k0)) if left0 \
                    else (f0(k0, x0), f0(k0, x1), f0(k0, x2))
                if b_float and a0.__class__ is float and a1.__class__ is float and a2.__class__ is float:
                    gs = a0 - b, a1 - b, a2 - b  # `_g3` on floats, inline
                else:
                    gs = _g3(a0, a1, a2, b)
            except Exception:
                pass
        for x in _tried(gs, x0, reduce):
            try:
                if cmp(x if f0 is None else f0(x, k0) if left0 else f0(k0, x), b):
                    return x
            except Exception:
                pass
        return None

    return short


def _sum_ratio_kernel(cmp: Compare, parts: Sequence[Callable[[StateEnv], Any]], i0: int, i1: int,
                      b: Any) -> Kernel:
    """`_chain_kernel` for `(k0 + x) / k1 op b`, a fill fraction after a transfer
    (`(dest.volume_ml + action.volume_ml) / dest.capacity_ml <= 0.9`): the residual's
    `operator.add(k0, x)` and `operator.truediv(v, k1)` written as `k0 + x` and `v / k1`
    (the same operations on the same operands in the same order: the same numbers, the same
    errors), the finiteness check of v between them."""
    p0, p1 = parts
    b_float = b.__class__ is float

    def sum_ratio(env: StateEnv, x0: float, reduce: bool) -> float | None:
        try:  # the constant parts (`Staged.consts`): where one raises, every x raises
            c = (p0(env), p1(env))
        except Exception:
            return None
        k0, k1 = c[i0], c[i1]
        gs: tuple[float, float, float] | None = None
        x2 = x0 + 2.0
        if -_INF < x2 < _INF:
            try:
                v0, v1, v2 = k0 + x0, k0 + (x0 + 1.0), k0 + x2
                if not (v0 - v0 == 0.0 and v1 - v1 == 0.0 and v2 - v2 == 0.0):  # finite (NaN, inf: NaN)
                    raise OverflowError("a nested value is not finite")  # the residual's raise
                a0, a1, a2 = v0 / k1, v1 / k1, v2 / k1
                if b_float and a0.__class__ is float and a1.__class__ is float and a2.__class__ is float:
                    gs = a0 - b, a1 - b, a2 - b  # `_g3` on floats, inline
                else:
                    gs = _g3(a0, a1, a2, b)
            except Exception:
                pass
        for x in _tried(gs, x0, reduce):
            try:
                v = k0 + x
                if v - v == 0.0 and cmp(v / k1, b):  # v not finite: the residual raises, not feasible
                    return x
            except Exception:
                pass
        return None

    return sum_ratio
