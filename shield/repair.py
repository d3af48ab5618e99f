"""Repairs of modify monitors: change one action parameter until the monitor holds.

For a repairable parameter x (`action.volume_ml`, `action.speed_m_s`, ...) every comparison
atom L op R of the monitor's meaning that reads x is treated as g(x) = L - R with all other
values fixed; where g is linear in x (checked at three points) its root
x* = x0 - g(x0) / (g(x0 + 1) - g(x0)) is a candidate boundary. Candidates x*, x* -/+ delta
(delta = 1e-9 max(1, |x*|)), x* rounded down/up to 1e-6, and 0 are each checked against the
monitor's whole meaning (x* itself only when it is a 6-decimal number: a boundary computed in
floats may sit a rounding error on the wrong side in exact arithmetic, which Z3 uses); the repair is the best feasible one: the largest in [0, x0] for
`reduce` monitors, the nearest to x0 for `nearest` ones. No candidate feasible -> no repair
(the Shield then blocks). The Shield re-checks the repaired action against every monitor.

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
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ir.predicate import ast as A
from shield.action import ACTION_FIELDS, SemanticAction
from shield.env import StateEnv
from shield.fastpath import Fn, compile_expr
from shield.state import LabState
from shield.monitors.base import action_key

if TYPE_CHECKING:
    from shield.monitors.base import Monitor

_new = object.__new__
_set = object.__setattr__


def with_field(action: SemanticAction, field: str, x: float) -> SemanticAction:
    """`action.with_(**{field: x})` without `dataclasses.replace` (a numeric field: nothing
    for `__post_init__` to normalise)."""
    out = _new(SemanticAction)
    for f in ACTION_FIELDS:
        _set(out, f, getattr(action, f))
    _set(out, field, x)
    return out


@dataclass(frozen=True)
class FieldRepair:
    """One repairable field: the (left, right) closures of each comparison that reads it."""

    field: str
    sides: tuple[tuple[Fn, Fn], ...]


@dataclass(frozen=True)
class RepairPlan:
    """The compiled repair of one monitor for one action key."""

    check: Fn
    mode: str
    fields: tuple[FieldRepair, ...]

    @classmethod
    def build(cls, monitor: "Monitor", key: tuple[Any, str | None, str | None]) -> "RepairPlan":
        meaning = monitor.meaning(*key)
        read = A.terms(meaning)
        fields = []
        for field in monitor.REPAIR_FIELDS:
            name = f"action.{field}"
            if name not in read:
                continue
            sides = tuple((compile_expr(n.left), compile_expr(n.right)) for n in A.walk(meaning)
                          if isinstance(n, A.Compare) and name in A.terms(n))
            fields.append(FieldRepair(field, sides))
        return cls(monitor.fn(*key), monitor.REPAIR_MODE, tuple(fields))


def _g(left: Fn, right: Fn, env: StateEnv) -> float:
    a, b = left(env), right(env)
    if isinstance(a, (bool, str)) or isinstance(b, (bool, str)):
        raise TypeError("not a numeric comparison")
    return float(a) - float(b)


def _roots(fr: FieldRepair, probe: SemanticAction, env: StateEnv, x0: float) -> list[float]:
    """Boundary candidates of fr.field (see module doc); probe is env's action, mutated."""
    out: set[float] = {0.0}
    f = fr.field
    for left, right in fr.sides:
        try:
            _set(probe, f, x0)
            g0 = _g(left, right, env)
            _set(probe, f, x0 + 1.0)
            g1 = _g(left, right, env)
            _set(probe, f, x0 + 2.0)
            g2 = _g(left, right, env)
        except Exception:
            continue
        slope = g1 - g0
        if slope == 0 or not math.isclose(g2 - g1, slope, rel_tol=1e-9, abs_tol=1e-12):
            continue
        root = x0 - g0 / slope
        if not math.isfinite(root):
            continue
        delta = 1e-9 * max(1.0, abs(root))
        lo, hi = math.floor(root * 1e6) / 1e6, math.ceil(root * 1e6) / 1e6
        out.update({root - delta, root + delta, lo, hi})
        if lo == hi:  # the boundary is a short decimal: exact enough to use as it is
            out.add(root)
    return sorted(out)


def candidates(meaning: A.Expr, field: str, action: SemanticAction, state: LabState,
               registry: Any, x0: float) -> list[float]:
    """Boundary values of x = action.<field> of the linear comparisons that read it."""
    name = f"action.{field}"
    sides = tuple((compile_expr(n.left), compile_expr(n.right)) for n in A.walk(meaning)
                  if isinstance(n, A.Compare) and name in A.terms(n))
    probe = with_field(action, field, x0)
    return _roots(FieldRepair(field, sides), probe, StateEnv(state, probe, registry), x0)


def env_like(env: StateEnv | None, state: LabState, action: SemanticAction,
             registry: Any) -> StateEnv:
    """An env over (state, action) that keeps the roles env resolved when action binds the
    same containers (a repair changes a numeric parameter, never src, dest or what the
    robot holds)."""
    out = StateEnv(state, action, registry)
    if env is not None and env.state is state and env.registry is registry \
            and env.action.src == action.src and env.action.dest == action.dest:
        out._roles = dict(env._roles)
        out._tokens = dict(env._tokens)
        out._class_cache = env._class_cache
    return out


def repair_action(monitor: "Monitor", action: SemanticAction, state: LabState, registry: Any = None,
                  env: StateEnv | None = None
                  ) -> tuple[SemanticAction, dict[str, tuple[float, float]]] | None:
    """The repaired action and {field: (proposed, repaired)}, or None when none is found."""
    plan: RepairPlan = monitor.repair_plan(action_key(action))
    check, reduce = plan.check, plan.mode == "reduce"
    for fr in plan.fields:
        f = fr.field
        x0 = getattr(action, f)
        if x0 is None or not math.isfinite(x0):
            continue
        probe = with_field(action, f, x0)  # private: mutated in place below, never returned
        penv = env_like(env, state, probe, registry)
        cs = _roots(fr, probe, penv, x0)
        if reduce:
            order = [c for c in reversed(cs) if 0.0 <= c <= x0]
        else:
            order = sorted(cs, key=lambda c: (abs(c - x0), c))
        for c in order:
            _set(probe, f, c)
            try:
                ok = check(penv)
            except Exception:
                continue
            if ok:
                return with_field(action, f, c), {f: (x0, c)}
    return None
