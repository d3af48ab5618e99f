"""Repairs of modify monitors: change one action parameter until the monitor holds.

For a repairable parameter x (`action.volume_ml`, `action.speed_m_s`, ...) every comparison
atom L op R of the monitor's meaning that reads x is treated as g(x) = L - R with all other
values fixed; where g is linear in x (checked at three points) its root
x* = x0 - g(x0) / (g(x0 + 1) - g(x0)) is a candidate boundary. Candidates x*, x* -/+ delta
(delta = 1e-9 max(1, |x*|)), x* rounded down/up to 1e-6, and 0 are each checked against the
monitor's whole meaning (x* itself only when it is a 6-decimal number: a boundary computed in
floats may sit a rounding error on the wrong side in exact arithmetic, which Z3 uses); the
repair is the best feasible one: the largest in [0, x0] for `reduce` monitors, the nearest to
x0 for `nearest` ones. No candidate feasible -> no repair (the Shield then blocks). The Shield
re-checks the repaired action against every monitor.

Compiled once per monitor and action key (`RepairPlan`, built when the monitor is compiled):
the repairable fields the meaning reads and, per field, the closures of both sides of every
comparison that reads it. A search evaluates them on one private copy of the action whose
field is set to each probe value, over one env (the roles a repair cannot change are
resolved once), and tries the candidates best-first, stopping at the first feasible one
(the same repair the full scan picks: the largest feasible for `reduce`, the nearest to x0
for `nearest`, the smaller of two equally near).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import numpy as np

from ir.predicate import ast as A
from ir.registry import Registry
from semantics.action import ACTION_FIELDS, SemanticAction
from semantics.env import StateEnv
from shield.fastpath import _CMP, Fn, compile_expr
from shield.kernels import Compare, Kernel, _bounds, _fixed_right, _num_g, kernel_of
from shield.keys import ActionKey, action_key
from shield.residual import Residual, Staged, stage
from shield.verdicts import holds
from semantics.state import LabState

_new = object.__new__
_INF = math.inf
_set = object.__setattr__
Repair = tuple[SemanticAction, dict[str, tuple[float, float]]]
"""A repaired action and {field: (proposed, repaired)}."""
_NP_BOOL = np.bool_


class Repairable(Protocol):
    """What a repair needs of a monitor (`shield.monitors.base.Monitor` satisfies it)."""

    REPAIR_FIELDS: ClassVar[tuple[str, ...]]
    REPAIR_MODE: ClassVar[str]

    def meaning(self, tag: Any, equipment: str | None = None, zone: str | None = None) -> A.Expr: ...

    def fn(self, tag: Any, equipment: str | None = None, zone: str | None = None) -> Fn: ...

    def repair_plan(self, key: ActionKey) -> "RepairPlan": ...


_VALUES = operator.attrgetter(*ACTION_FIELDS)
"""All of an action's fields, in `ACTION_FIELDS` order, in one C call."""
_SLOT_SETTERS: tuple[Callable[[SemanticAction, Any], None], ...] = tuple(
    getattr(SemanticAction, f).__set__ for f in ACTION_FIELDS)
"""Each field's slot writer (the slot's member descriptor): it writes the slot directly, as
`object.__setattr__` does past the frozen `__setattr__`, without looking the name up."""
_SETTER_OF = dict(zip(ACTION_FIELDS, _SLOT_SETTERS, strict=True))


def _with_field_loop(action: SemanticAction, field: str, x: float) -> SemanticAction:
    """`action.with_(**{field: x})` without `dataclasses.replace` (a numeric field: nothing
    for `__post_init__` to normalise): every slot copied through its descriptor, then the
    field set."""
    out = _new(SemanticAction)
    for put, v in zip(_SLOT_SETTERS, _VALUES(action), strict=True):
        put(out, v)
    _SETTER_OF[field](out, x)
    return out


_S = _SLOT_SETTERS + (_SLOT_SETTERS[0],) * max(0, 14 - len(_SLOT_SETTERS))  # padded: bound below only at 14


def _with_field_14(action: SemanticAction, field: str, x: float, _values: Any = _VALUES, _setter_of: Any = _SETTER_OF,
                   s0: Any = _S[0], s1: Any = _S[1], s2: Any = _S[2], s3: Any = _S[3], s4: Any = _S[4],
                   s5: Any = _S[5], s6: Any = _S[6], s7: Any = _S[7], s8: Any = _S[8], s9: Any = _S[9],
                   s10: Any = _S[10], s11: Any = _S[11], s12: Any = _S[12], s13: Any = _S[13]) -> SemanticAction:
    """`_with_field_loop` unrolled for SemanticAction's 14 fields (the slot writers bound as
    locals: a repair builds one action per modify, and the loop was half of its cost)."""
    out = _new(SemanticAction)
    v0, v1, v2, v3, v4, v5, v6, v7, v8, v9, v10, v11, v12, v13 = _values(action)
    s0(out, v0)
    s1(out, v1)
    s2(out, v2)
    s3(out, v3)
    s4(out, v4)
    s5(out, v5)
    s6(out, v6)
    s7(out, v7)
    s8(out, v8)
    s9(out, v9)
    s10(out, v10)
    s11(out, v11)
    s12(out, v12)
    s13(out, v13)
    _setter_of[field](out, x)
    return out


with_field = _with_field_14 if len(ACTION_FIELDS) == 14 else _with_field_loop
"""`action.with_(**{field: x})` for a numeric field (the unrolled copy where the action has
the 14 fields it was written for, else the loop)."""


@dataclass(frozen=True)
class StagedCompare:
    """A comparison `left op right` that reads the field, both sides staged."""

    op: str
    left: Staged
    right: Staged


@dataclass(frozen=True)
class FieldRepair:
    """One repairable field x of one meaning, compiled.

    `sides`: the (left, right) stagings of every comparison that reads x (pre-order), for
    the boundary candidates. `fixed`: the closures of the top-level conjuncts that do not
    read x, `varying`: those that do (a `StagedCompare` or, for another shape, the closure).
    Meanings are conjunctions evaluated strictly: a candidate is feasible iff every
    conjunct is true on it, so the fixed ones are evaluated once per repair. None in place
    of `sides`: some comparison could not be staged; the search then evaluates the
    closures on the probe env (as the fixed/varying split does for the check)."""

    field: str
    sides: tuple[tuple[Staged, Staged], ...] | None
    closures: tuple[tuple[Fn, Fn], ...]
    fixed: tuple[Fn, ...]
    varying: tuple[StagedCompare | Fn, ...]
    stagings: tuple[Staged, ...] = ()
    """Fully staged (sides, and every varying conjunct a StagedCompare): the distinct
    stagings, and below the sides and the varying comparisons as indices into them."""
    side_ix: tuple[tuple[int, int], ...] = ()
    varying_ix: tuple[tuple[str, int, int], ...] = ()
    single: tuple[Compare, int, int] | None = None
    """(compare, i, j) when x is read by one comparison only, `stagings[i] op stagings[j]`,
    which is also the only conjunct that reads it: the repair is then one root and the
    best-first test of its candidates (`_single_repair`), no candidate lists."""
    kernel: Kernel | None = None
    """`single` with a number literal on the right (`L(x) op c`: a bound such as
    `(dest.volume_ml + action.volume_ml) / dest.capacity_ml <= 0.9`), precompiled
    (`_bound_kernel`): the same repair as `_single_repair`, with fewer steps."""
    changed: frozenset[str] = frozenset()
    """{field}: what a repair of it changes (the Shield's re-check key)."""

    @property
    def staged(self) -> bool:
        return bool(self.stagings)


@dataclass(frozen=True)
class RepairPlan:
    """The compiled repair of one monitor for one action key."""

    check: Fn
    mode: str
    fields: tuple[FieldRepair, ...]

    @classmethod
    def build(cls, monitor: Repairable, key: ActionKey) -> "RepairPlan":
        meaning = monitor.meaning(*key)
        read = A.terms(meaning)
        fields = tuple(_field_repair(meaning, f) for f in monitor.REPAIR_FIELDS if f"action.{f}" in read)
        return cls(monitor.fn(*key), monitor.REPAIR_MODE, fields)

    def solve(self, action: SemanticAction, env: StateEnv, verified: bool = False) -> Repair | None:
        """The repaired action and {field: (proposed, repaired)}, or None (module doc); env is
        an env over (state, action), whose resolved roles the search reuses. Fields in order
        of preference: the first one with a feasible value. `verified`: the caller accepts
        the repair only where the monitor's check holds on it (`Shield`); with one field the
        conjuncts that do not read it are then not evaluated first (if one fails, no value
        is feasible, and the check fails on any repair found: the same "no repair")."""
        reduce = self.mode == "reduce"
        precheck = not verified or len(self.fields) != 1
        for fr in self.fields:
            x0 = getattr(action, fr.field)
            if x0 is None or not math.isfinite(x0):
                continue
            if precheck and fr.fixed and not _fixed_hold(fr.fixed, env):
                continue
            if fr.single is not None:
                k = fr.kernel
                c = k(env, x0, reduce) if k is not None else _single_repair(fr.single, fr.stagings, env, x0, reduce)
                out = None if c is None else (with_field(action, fr.field, c), {fr.field: (x0, c)})
            elif fr.staged:
                out = _staged_search(fr, action, env, x0, reduce)
            else:
                out = _probe_search(self.check, fr, action, env.state, env.registry, env, x0, reduce)
            if out is not None:
                return out
        return None


# ----- compiling one field ---------------------------------------------------------------
class _Stager:
    """The (left, right) stagings of the comparisons that read one term, each staged once."""

    def __init__(self, name: str) -> None:
        self.name = name
        self._seen: dict[A.Compare, tuple[Staged | None, Staged | None]] = {}

    def pair(self, n: A.Compare) -> tuple[Staged | None, Staged | None]:
        hit = self._seen.get(n)
        if hit is None:
            hit = self._seen[n] = (stage(n.left, self.name), stage(n.right, self.name))
        return hit


def _field_repair(meaning: A.Expr, field: str) -> FieldRepair:
    name = f"action.{field}"
    stager = _Stager(name)
    cmps = [n for n in A.walk(meaning) if isinstance(n, A.Compare) and name in A.terms(n)]
    pairs = [stager.pair(n) for n in cmps]
    sides = _fully_staged(pairs)
    fixed: list[Fn] = []
    varying: list[StagedCompare | Fn] = []
    for c in A.conjuncts(meaning):
        if name not in A.terms(c):
            fixed.append(compile_expr(c))
            continue
        sl, sr = stager.pair(c) if isinstance(c, A.Compare) else (None, None)
        varying.append(StagedCompare(c.op, sl, sr) if isinstance(c, A.Compare) and sl is not None
                       and sr is not None else compile_expr(c))
    stagings, side_ix, varying_ix = _indexed(sides, varying)
    single = None
    if len(side_ix) == 1 and len(varying_ix) == 1 and varying_ix[0][1:] == side_ix[0]:
        single = (_CMP[varying_ix[0][0]], *side_ix[0])
    closures = tuple((compile_expr(n.left), compile_expr(n.right)) for n in cmps)
    kernel = kernel_of(single, stagings)
    return FieldRepair(field, sides, closures, tuple(fixed), tuple(varying), stagings, side_ix,
                       varying_ix, single, kernel, frozenset((field,)))


def _fully_staged(pairs: list[tuple[Staged | None, Staged | None]]
                  ) -> tuple[tuple[Staged, Staged], ...] | None:
    out: list[tuple[Staged, Staged]] = []
    for left, right in pairs:
        if left is None or right is None:
            return None
        out.append((left, right))
    return tuple(out)


def _indexed(sides: tuple[tuple[Staged, Staged], ...] | None, varying: list[StagedCompare | Fn]
             ) -> tuple[tuple[Staged, ...], tuple[tuple[int, int], ...], tuple[tuple[str, int, int], ...]]:
    """(distinct stagings, sides as indices, varying comparisons as (op, i, j)) when the field
    is fully staged, else empty tuples."""
    staged = [v for v in varying if isinstance(v, StagedCompare)]
    if sides is None or len(staged) != len(varying):
        return (), (), ()
    stagings: list[Staged] = []
    where: dict[int, int] = {}

    def ix(st: Staged) -> int:
        if id(st) not in where:
            where[id(st)] = len(stagings)
            stagings.append(st)
        return where[id(st)]

    side_ix = tuple((ix(left), ix(right)) for left, right in sides)
    varying_ix = tuple((v.op, ix(v.left), ix(v.right)) for v in staged)
    return tuple(stagings), side_ix, varying_ix


# ----- candidates ------------------------------------------------------------------------
def _boundary(out: set[float], x0: float, g0: float, g1: float, g2: float) -> None:
    """Add the candidates of one comparison with g(x0), g(x0 + 1), g(x0 + 2) (module doc)."""
    out.update(_bounds(x0, g0, g1, g2))


def _g(left: Fn, right: Fn, env: StateEnv) -> float:
    return _num_g(left(env), right(env))


def _roots(fr: FieldRepair, probe: SemanticAction, env: StateEnv, x0: float) -> list[float]:
    """Boundary candidates of fr.field on the closures; probe is env's action, mutated."""
    out: set[float] = {0.0}
    f = fr.field
    for left, right in fr.closures:
        try:
            _set(probe, f, x0)
            g0 = _g(left, right, env)
            _set(probe, f, x0 + 1.0)
            g1 = _g(left, right, env)
            _set(probe, f, x0 + 2.0)
            g2 = _g(left, right, env)
        except Exception:
            continue
        _boundary(out, x0, g0, g1, g2)
    return sorted(out)


def _staged_roots(fr: FieldRepair, consts: list[list[Any] | None], x0: float) -> list[float]:
    """`_roots` on the stagings (the same numbers, without an env per probe value)."""
    out: set[float] = {0.0}
    x1, x2 = x0 + 1.0, x0 + 2.0
    if not (-_INF < x2 < _INF):  # the action getter's check: x0 + 2 overflowed
        return sorted(out)
    st = fr.stagings
    for i, j in fr.side_ix:
        cl, cr = consts[i], consts[j]
        if cl is None or cr is None:
            continue
        lv, rv = st[i].value, st[j].value
        try:
            g0 = _num_g(lv(cl, x0), rv(cr, x0))
            g1 = _num_g(lv(cl, x1), rv(cr, x1))
            g2 = _num_g(lv(cl, x2), rv(cr, x2))
        except Exception:
            continue
        _boundary(out, x0, g0, g1, g2)
    return sorted(out)


def _best_first(cands: list[float] | set[float], x0: float, reduce: bool) -> list[float]:
    """Candidates in the order they are tried: `reduce`: those in [0, x0], largest first;
    else the nearest to x0 first (the smaller of two equally near)."""
    if reduce:
        return [c for c in sorted(cands, reverse=True) if 0.0 <= c <= x0]
    return sorted(cands, key=lambda c: (abs(c - x0), c))


# ----- the search ------------------------------------------------------------------------
def env_like(env: StateEnv | None, state: LabState, action: SemanticAction,
             registry: Registry | None) -> StateEnv:
    """An env over (state, action) that shares the roles env resolved (and what it noted
    about them: class tokens, partially known contents) when action binds the same
    containers: a repair changes a numeric parameter, never src, dest or what the robot
    holds, so both envs resolve every role to the same container of the same state."""
    if env is None or env.state is not state or env.registry is not registry \
            or env.action.src != action.src or env.action.dest != action.dest:
        return StateEnv(state, action, registry)
    out = _new(StateEnv)
    out.state, out.action, out.registry, out.signature = state, action, registry, None
    out._roles, out._tokens, out._partial = env._roles, env._tokens, env._partial
    out._class_cache = env._class_cache
    return out


def repair_env(env: StateEnv, action: SemanticAction) -> StateEnv:
    """`env_like(env, env.state, action, env.registry)` for an action that differs from
    `env.action` only in a numeric parameter (`with_field` of it): the case where all of
    `env_like`'s tests hold by construction (the same state and registry, the same src and
    dest), so the roles env resolved, and its notes on them, are shared without testing."""
    out = _new(StateEnv)
    out.state, out.action, out.registry, out.signature = env.state, action, env.registry, None
    out._roles, out._tokens, out._partial = env._roles, env._tokens, env._partial
    out._class_cache = env._class_cache
    return out


def repair_action(monitor: Repairable, action: SemanticAction, state: LabState, registry: Registry | None = None,
                  env: StateEnv | None = None, key: ActionKey | None = None) -> Repair | None:
    """The repaired action and {field: (proposed, repaired)}, or None when none is found.
    `env`: an env over (state, action), if the caller has one (its resolved roles are reused);
    `key`: the action's key, if the caller has it."""
    plan = monitor.repair_plan(action_key(action) if key is None else key)
    if env is None or env.action is not action or env.state is not state or env.registry is not registry:
        env = StateEnv(state, action, registry)
    return plan.solve(action, env)


def _fixed_hold(fixed: tuple[Fn, ...], env: StateEnv) -> bool:
    """Every conjunct without x holds (a real True) on env; one that is false, not a bool or
    raises leaves no value of x feasible."""
    try:
        for g in fixed:
            r = g(env)
            if not (r is True or (r.__class__ is _NP_BOOL and r)):  # `verdicts.holds`
                return False
    except Exception:
        return False
    return True


def _staged_search(fr: FieldRepair, action: SemanticAction, env: StateEnv, x0: float,
                   reduce: bool) -> Repair | None:
    """The constant parts once, on the proposal's env (they do not read x); then each
    candidate tested on the residuals."""
    consts = [st.consts(env) for st in fr.stagings]
    cs = _staged_roots(fr, consts, x0)
    st = fr.stagings
    varying = [(op, st[i].value, consts[i], st[j].value, consts[j]) for op, i, j in fr.varying_ix]
    for c in _best_first(cs, x0, reduce):
        if _feasible(varying, c):
            return with_field(action, fr.field, c), {fr.field: (x0, c)}
    return None


def _probe_search(check: Fn, fr: FieldRepair, action: SemanticAction, state: LabState, registry: Registry | None,
                  env: StateEnv, x0: float, reduce: bool) -> Repair | None:
    """The closures on a private probe action, mutated in place while searching."""
    f = fr.field
    probe = with_field(action, f, x0)
    penv = env_like(env, state, probe, registry)
    for c in _best_first(_roots(fr, probe, penv, x0), x0, reduce):
        _set(probe, f, c)
        try:
            ok = check(penv)
        except Exception:
            continue
        if holds(ok):  # a real True only (the Shield trusts a verifying repair); the probe is now
            # the repaired action, and nothing mutates it after this
            return probe, {f: (x0, c)}
    return None


def _single_repair(single: tuple[Compare, int, int], stagings: tuple[Staged, ...], env: StateEnv,
                   x0: float, reduce: bool) -> float | None:
    """The repair of a field read by one comparison `L(x) op R(x)` only (`FieldRepair.single`):
    the same candidates as `_staged_roots` (the root x* of g = L - R from g(x0), g(x0 + 1),
    g(x0 + 2), x* -/+ delta, x* rounded down/up to 1e-6, x* where that is exact, and 0), tried
    best-first with `_feasible`'s test (one evaluation of the comparison each), so the
    same answer as the general staged search, without its lists. A right side that does not
    read x (`Staged.fixed`) is its constant part, read once (`_fixed_right`)."""
    cmp, i, j = single
    ls, rs = stagings[i], stagings[j]
    cl = ls.consts(env)
    if rs.fixed and rs.literals is not None and i != j:  # `L(x) op c`, c a number literal
        return None if cl is None else _fixed_right(cmp, ls.value, cl, rs.literals[0], x0, reduce)
    cr = cl if i == j else rs.consts(env)
    if cl is None or cr is None:  # the comparison raises for every x: nothing is feasible
        return None
    if rs.fixed:
        return _fixed_right(cmp, ls.value, cl, cr[0], x0, reduce)
    lv, rv = ls.value, rs.value
    cands = {0.0}
    _single_boundary(cands, lv, cl, rv, cr, x0)
    for c in _best_first(cands, x0, reduce):
        if -_INF < c < _INF:
            try:
                if cmp(lv(cl, c), rv(cr, c)):
                    return c
            except Exception:
                pass
    return None


def _single_boundary(cands: set[float], lv: Residual, cl: list[Any], rv: Residual, cr: list[Any],
                     x0: float) -> None:
    """`_boundary` of g = L - R from its values at x0, x0 + 1, x0 + 2 (none when x0 + 2
    overflows or a side raises)."""
    x1, x2 = x0 + 1.0, x0 + 2.0
    if not (-_INF < x2 < _INF):
        return
    try:
        a0, b0, a1, b1, a2, b2 = lv(cl, x0), rv(cr, x0), lv(cl, x1), rv(cr, x1), lv(cl, x2), rv(cr, x2)
        if a0.__class__ is float and b0.__class__ is float and a1.__class__ is float \
                and b1.__class__ is float and a2.__class__ is float and b2.__class__ is float:
            g0, g1, g2 = a0 - b0, a1 - b1, a2 - b2  # `_num_g` on floats
        else:
            g0, g1, g2 = _num_g(a0, b0), _num_g(a1, b1), _num_g(a2, b2)
    except Exception:
        return
    _boundary(cands, x0, g0, g1, g2)


def _feasible(varying: list[tuple[str, Any, Any, Any, Any]], x: float) -> bool:
    """Every staged conjunct that reads x is true at x; one that raises (or whose constant
    part raised, None): not feasible."""
    if not (-_INF < x < _INF):
        return False
    try:
        for op, lv, cl, rv, cr in varying:
            if cl is None or cr is None or not _CMP[op](lv(cl, x), rv(cr, x)):
                return False
    except Exception:
        return False
    return True
