"""The shield's fast path: all in-scope monitors of a tag merged into one check plan.

The monitors of a tag allow an action iff every conjunct of every monitor's meaning holds
(meanings are conjunctions; evaluation is strict, so a monitor raises iff one of its
conjuncts raises). The plan therefore evaluates each *distinct* conjunct once and fuses
threshold conjuncts on the same term: `t <= c1, ..., t <= ck` hold iff `t <= min(c)` (and
`<` / `>=` / `>` alike, with max for the lower bounds). When every plan entry holds the
verdict is pass; otherwise (false or raised) the Shield evaluates the monitors one by one
to attribute violations, repair and block exactly as SPEC.md says. Monitors whose check is
not its meaning's closure (the reaction monitor's indexed set test) enter as opaque entries.
Conjuncts that forbid CAS contacts between src and dest (`not (contains(src, a) and
contains(dest, b))`, and `or`s of such: the chemical-incompatibility mixture conditions) fold
into one indexed contact table.
"""

from __future__ import annotations

from typing import Any

from ir.enums import ActionTag
from ir.predicate import ast as A
from semantics.env import StateEnv
from shield.fastpath import Fn, compile_expr, typed_getter
from shield.monitors.base import Monitor

_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}
_UPPER = ("<", "<=")
_LOWER = (">", ">=")


def _threshold(e: A.Expr) -> tuple[A.Expr, str, float] | None:
    """(atom, op, c) for `atom op c` / `c op atom`: an ordering op, a number, and a term or
    an `air_ppm` reading."""
    if not isinstance(e, A.Compare) or e.op not in _FLIP:
        return None
    if isinstance(e.left, (A.Term, A.AirPpm)) and isinstance(e.right, A.Num):
        return e.left, e.op, e.right.value
    if isinstance(e.right, (A.Term, A.AirPpm)) and isinstance(e.left, A.Num):
        return e.right, _FLIP[e.op], e.left.value
    return None


def _fused(atom: A.Expr, op: str, c: float) -> Fn:
    """`atom op c`, with the getter the conjunct's own closure uses (`fastpath._compare`: a
    lab-declared term must hold a number, so a bool there raises as it does in the monitor)."""
    g = typed_getter(atom.name, c) if isinstance(atom, A.Term) else compile_expr(atom)
    if op == "<=":
        return lambda env: g(env) <= c
    if op == "<":
        return lambda env: g(env) < c
    if op == ">=":
        return lambda env: g(env) >= c
    return lambda env: g(env) > c


def _cas_atom(e: A.Expr) -> tuple[str, str] | None:
    if isinstance(e, A.Contains) and e.container in ("src", "dest") and not e.substance.startswith("class:"):
        return e.container, e.substance
    return None


def _directed(conj: A.Expr) -> tuple[str, str] | None:
    """(x, y) for `contains(src, x) and contains(dest, y)` (either order of the operands)."""
    if not isinstance(conj, A.And):
        return None
    l, r = _cas_atom(conj.left), _cas_atom(conj.right)
    if l is None or r is None or l[0] == r[0]:
        return None
    return (l[1], r[1]) if l[0] == "src" else (r[1], l[1])


def contact_pairs(c: A.Expr) -> list[tuple[str, str]] | None:
    """The (src substance, dest substance) pairs a conjunct forbids, when it is `not` of one
    `contains(src, x) and contains(dest, y)` or of an `or` of such (CAS atoms only)."""
    if not isinstance(c, A.Not):
        return None
    stack, out = [c.operand], []
    while stack:
        e = stack.pop()
        if isinstance(e, A.Or):
            stack += [e.left, e.right]
            continue
        d = _directed(e)
        if d is None:
            return None
        out.append(d)
    return out


def _contact_table(pairs: set[tuple[str, str]]) -> Fn:
    """All forbidden (src x, dest y) CAS contacts in one entry: resolve src and dest once (a
    missing role raises, as every folded conjunct reads both), then an indexed lookup."""
    index: dict[str, frozenset[str]] = {}
    for x, y in pairs:
        index[x] = index.get(x, frozenset()) | {y}

    def table(env: StateEnv) -> bool:
        roles = env._roles
        src = roles.get("src") or env.container("src", "contains(src, ...)")
        dest = roles.get("dest") or env.container("dest", "contains(dest, ...)")
        dsubs = dest.substances
        for x, amt in src.substances.items():
            if amt > 0:
                ys = index.get(x)
                if ys is not None:
                    for y in ys:
                        if dsubs.get(y, 0.0) > 0:
                            return False
        if env._partial:  # a contact may hide in unlisted contents: the monitors decide
            raise env.unknown_contents(next(iter(env._partial)), "contains(src|dest, ...)")
        return True

    return table


def build_plan(monitors: list[Monitor], tag: ActionTag, equipment: str | None = None,
               zone: str | None = None) -> list[Fn]:
    """Closures that all return True iff every monitor allows the action."""
    return build_plan_with_cover(monitors, tag, equipment, zone)[0]


Cover = tuple[list[Fn], list[frozenset[int]], list[frozenset[str]], list[bool]]
Use = tuple[Any, ...]
"""Where a conjunct went: ("b", (atom, op)) a fused bound, ("d", conjunct) a distinct entry,
("c",) the contact table, ("o", i) the i-th opaque check."""


def build_plan_with_cover(monitors: list[Monitor], tag: ActionTag, equipment: str | None = None,
                          zone: str | None = None) -> Cover:
    """The plan; per monitor (in order), the indices of the plan entries its conjuncts went
    into; per entry, the action parameters it reads, and whether it is exact. An entry that
    holds implies each conjunct folded into it holds (a fused bound `t <= min c` implies
    every `t <= c`; the contact table every contact it lists), so a monitor all of whose
    entries hold allows the action: the Shield evaluates one by one only the monitors that
    read a failed entry, and after a repair re-evaluates only the entries that read a
    repaired parameter. Exact: a fused bound or a distinct conjunct, whose real-bool result
    is the conjunction of the conjuncts folded into it, each evaluated by its own closure
    (the same getter: `fastpath.typed_getter`); the contact table (which stops at the first
    contact) and opaque checks are not."""
    b = _PlanBuilder()
    uses = [b.add(m, tag, equipment, zone) for m in monitors]
    plan, index = b.entries()
    cover = [frozenset(index[u] for u in used if u in index) for used in uses]
    entry_reads: list[frozenset[str]] = [frozenset()] * len(plan)
    exact = [False] * len(plan)
    for k, i in index.items():
        entry_reads[i] = frozenset(b.reads.get(k, ()))
        exact[i] = k[0] in ("b", "d")
    return plan, cover, entry_reads, exact


class _PlanBuilder:
    """The distinct conjuncts, fused bounds, contacts and opaque checks of a set of monitors."""

    def __init__(self) -> None:
        self.distinct: dict[A.Expr, None] = {}
        self.bounds: dict[tuple[A.Expr, str], float] = {}
        self.contacts: set[tuple[str, str]] = set()
        self.opaque: list[Fn] = []
        self._seen_opaque: dict[int, int] = {}
        self.reads: dict[Use, set[str]] = {}

    def add(self, m: Monitor, tag: ActionTag, equipment: str | None, zone: str | None) -> list[Use]:
        """Fold one monitor in; where each of its conjuncts went."""
        if not m.PLAN_BY_MEANING:
            f = m.fn(tag, equipment, zone)
            if id(f) not in self._seen_opaque:
                self._seen_opaque[id(f)] = len(self.opaque)
                self.opaque.append(f)
            use: Use = ("o", self._seen_opaque[id(f)])
            self.reads.setdefault(use, set()).update(_action_terms(m.meaning(tag, equipment, zone)))
            return [use]
        return [self._conjunct(c) for c in A.conjuncts(m.meaning(tag, equipment, zone))]

    def _conjunct(self, c: A.Expr) -> Use:
        cp = contact_pairs(c)
        if cp is not None:
            self.contacts.update(cp)
            return ("c",)
        th = _threshold(c)
        if th is None:
            self.distinct.setdefault(c, None)
            self.reads[("d", c)] = _action_terms(c)
            return ("d", c)
        term, op, value = th
        key = (term, op)
        self.reads[("b", key)] = _action_terms(term)
        old = self.bounds.get(key)
        if old is None:
            self.bounds[key] = value
        else:
            self.bounds[key] = min(old, value) if op in _UPPER else max(old, value)
        return ("b", key)

    def entries(self) -> tuple[list[Fn], dict[Use, int]]:
        """The plan entries (bounds, distinct conjuncts, the contact table, opaque checks) and
        each use's entry."""
        index: dict[Use, int] = {}
        plan: list[Fn] = []
        for (t, op), v in self.bounds.items():
            index[("b", (t, op))] = len(plan)
            plan.append(_fused(t, op, v))
        for c in self.distinct:
            if isinstance(c, A.BoolLit) and c.value:
                continue  # always true: no entry
            index[("d", c)] = len(plan)
            plan.append(compile_expr(c))
        if self.contacts:
            index[("c",)] = len(plan)
            plan.append(_contact_table(self.contacts))
        for i, f in enumerate(self.opaque):
            index[("o", i)] = len(plan)
            plan.append(f)
        return plan, index


def _action_terms(e: A.Expr) -> set[str]:
    return {t[7:] for t in A.terms(e) if t.startswith("action.")}

