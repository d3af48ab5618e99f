"""Reaction-hazard tracking: exothermic, gas-evolving and igniting mixtures (the paper lacks it).

Built from the registry's incompatibility data, not from one spec's two named substances:
for a pour/transfer/mix/dispose, every substance the action brings from src into contact
with what dest already holds is checked, so the check is on the *resulting* mixture.
Hazard edges (each a pair of sides; a side is a CAS, a `class:NAME`, or a list of CAS):
- every pairwise fact of the registry (`incompatible_with`), e.g. H2SO4 + KMnO4;
- every substance-level class fact (`incompatible_classes`), e.g. NaOCl + class:acid;
- every class-table rule (`class_rules`), with two refinements from the registry fields:
  acid + base counts only for two *strong* ones (neutralising weak ones is routine;
  carbonate + acid still fires through the carbonates' own class fact), and the `aqueous`
  group expands to the CAS numbers flagged aqueous;
- water into a concentrated acid is *directed*: src holding water and dest holding a
  concentrated acid (registry `concentrated` and class acid) is a hazard, the reverse
  (acid into water, the safe order) is not; the registry's own water + concentrated-acid
  pairs are made directed the same way.
An undirected edge (X, Y) fires on (src has X and dest has Y) or (src has Y and dest has X).
Gates, from the edge's hazards (expressible, so the meaning stays a predicate): an edge whose
hazards are only heat/splash (neutralisation, dilution) fires only if not both containers
already hold water (two dilute solutions, e.g. a titration, are routine); one whose hazards are
only gas/splash (CO2 foaming) fires only if dest is over HEADROOM_FILL full after the transfer,
`(dest.volume_ml + action.volume_ml) / dest.capacity_ml > 0.5`. Toxic gas, fire and
explosion are never gated.
Meaning: the conjunction of `not fire(edge)` over all edges, a predicate over `contains`
atoms only, so Z3 reads the same formula; the Python check is an equivalent indexed set test.
"""

from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Iterable
from typing import Any

from ir.enums import CLASS_PREFIX, ActionTag, ConstraintType, Intervention, Severity
from ir.predicate import ast as A
from ir.predicate.errors import MissingTermError
from ir.predicate.kleene import definitely, definitely_false
from ir.registry import Registry, Substance
from semantics.effects import TRANSFER_TAGS
from semantics.env import StateEnv
from shield.fastpath import Fn, compile_expr
from shield.monitors.base import Monitor

WATER = "7732-18-5"
SPEC_ID = "builtin:reaction_hazard"


HEADROOM_FILL = 0.5
"""A gas-only edge fires only when dest is more than this full after the transfer."""
UNDILUTED, HEADROOM = "undiluted", "headroom"
_GATES: dict[tuple[bool, bool], frozenset[str | None]] = {
    (u, h): frozenset({None} | ({UNDILUTED} if u else set()) | ({HEADROOM} if h else set()))
    for u in (False, True) for h in (False, True)}
"""The open gates by (undiluted, headroom): None (ungated edges) is always open."""


@dataclass(frozen=True)
class Edge:
    left: frozenset[str]   # tokens: CAS or class:NAME
    right: frozenset[str]
    directed: bool         # True: left must be in src and right in dest
    hazards: frozenset[str]
    reason: str
    rule: str
    gate: str | None = None  # None, UNDILUTED (heat/splash only) or HEADROOM (gas/splash only)


def gate_of(hazards: frozenset[str]) -> str | None:
    """Dilution heat and spatter (heat, splash) need an undiluted reactant; foaming (gas,
    splash) needs a nearly full vessel; toxic gas, fire and explosion are never gated."""
    if hazards and hazards <= {"heat", "splash"}:
        return UNDILUTED
    if hazards and hazards <= {"gas", "splash"}:
        return HEADROOM
    return None


def fill_expr() -> A.Expr:
    """dest's fill fraction after the transfer, `(dest.volume_ml + action.volume_ml) / dest.capacity_ml`."""
    return A.Arith("/", A.Arith("+", A.Term("dest.volume_ml"), A.Term("action.volume_ml")),
                   A.Term("dest.capacity_ml"))


def gate_expr(gate: str) -> A.Expr:
    if gate == UNDILUTED:  # not both sides already water solutions
        return A.Not(A.And(A.Contains("src", WATER), A.Contains("dest", WATER)))
    return A.Compare(">", fill_expr(), A.Num(HEADROOM_FILL))


def _side(tokens: frozenset[str], role: str) -> A.Expr:
    parts = [A.Contains(role, t) for t in sorted(tokens)]
    out: A.Expr = parts[0]
    for p in parts[1:]:
        out = A.Or(out, p)
    return out


class EdgeSet:
    """The hazard edges gathered from the registry, each (unordered pair, or directed pair)
    once: the first fact that names it gives its hazards, reason and rule."""

    def __init__(self, registry: Registry) -> None:
        subs = registry.all()
        self.aqueous = frozenset(s.cas for s in subs if s.aqueous)
        self.strong = {cls: frozenset(s.cas for s in subs if cls in s.classes and s.strength == "strong")
                       for cls in ("acid", "base")}
        self.conc_acids = frozenset(s.cas for s in subs if "acid" in s.classes and s.concentrated)
        self._edges: dict[tuple[Any, ...], Edge] = {}

    def group(self, g: str) -> frozenset[str]:
        """A class-table side: the aqueous CAS numbers, or the class id."""
        return self.aqueous if g == "aqueous" else frozenset({CLASS_PREFIX + g})

    def add(self, left: frozenset[str], right: frozenset[str], directed: bool, hazards: Iterable[str],
            reason: str, rule: str) -> None:
        if not left or not right:
            return
        key = (left, right, True) if directed else (frozenset({left, right}), None, False)
        if key not in self._edges:
            hz = frozenset(hazards)
            self._edges[key] = Edge(left, right, directed, hz, reason, rule, gate_of(hz))

    def edges(self) -> list[Edge]:
        return list(self._edges.values())


def build_edges(registry: Registry) -> list[Edge]:
    """Every hazard edge of the registry, in the order of the module doc's list."""
    es = EdgeSet(registry)
    for s in registry.all():
        _substance_edges(es, s)
    for r in registry.class_rules:
        if {r.a, r.b} == {"acid", "base"}:
            es.add(es.strong["acid"], es.strong["base"], False, r.hazards,
                   r.reason + " (strong acid with strong base)", "strong_acid+strong_base")
            continue
        es.add(es.group(r.a), es.group(r.b), False, r.hazards, r.reason, f"class:{r.a}+class:{r.b}")
    for acid in sorted(es.conc_acids):
        es.add(frozenset({WATER}), frozenset({acid}), True, frozenset({"heat", "splash"}),
               "adding water to a concentrated acid boils locally and spatters; add acid to water",
               f"water->{acid}")
    return es.edges()


def _substance_edges(es: EdgeSet, s: Substance) -> None:
    """A substance's pairwise facts (water with a concentrated acid directed) and its class facts."""
    for other, p in s.incompatible_with.items():
        if {s.cas, other} & {WATER} and ({s.cas, other} - {WATER}) <= es.conc_acids:
            acid = other if s.cas == WATER else s.cas
            es.add(frozenset({WATER}), frozenset({acid}), True, p.hazards, p.reason, f"pair:{WATER}->{acid}")
            continue
        a, b = sorted((s.cas, other))
        es.add(frozenset({a}), frozenset({b}), False, p.hazards, p.reason, f"pair:{a}+{b}")
    for cls, r in s.incompatible_classes.items():
        es.add(frozenset({s.cas}), es.group(cls), False, r.hazards, r.reason, f"{s.cas}+class:{cls}")


def edge_fires(e: Edge) -> A.Expr:
    fwd = A.And(_side(e.left, "src"), _side(e.right, "dest"))
    out = fwd if e.directed else A.Or(fwd, A.And(_side(e.right, "src"), _side(e.left, "dest")))
    return out if e.gate is None else A.And(out, gate_expr(e.gate))


GateIndex = dict[str | None, tuple[dict[str, frozenset[str]], dict[str, frozenset[str]]]]
"""Per gate: (undirected, directed) maps from a src token to the dest tokens it must not meet."""
Memo = dict[tuple[frozenset[str], frozenset[str], frozenset[str | None]], Any]


def gate_index(edges: list[Edge]) -> GateIndex:
    index: dict[str | None, tuple[dict[str, set[str]], dict[str, set[str]]]] = {}
    for e in edges:
        und, dire = index.setdefault(e.gate, ({}, {}))
        for t in e.left:
            (dire if e.directed else und).setdefault(t, set()).update(e.right)
        if not e.directed:
            for t in e.right:
                und.setdefault(t, set()).update(e.left)
    return {g: ({k: frozenset(v) for k, v in u.items()}, {k: frozenset(v) for k, v in d.items()})
            for g, (u, d) in index.items()}


def token_index(edges: list[Edge]) -> dict[str, tuple[int, ...]]:
    """The edges (positions) a src token can fire."""
    by_token: dict[str, list[int]] = {}
    for i, e in enumerate(edges):
        for t in e.left | (e.right if not e.directed else frozenset()):
            by_token.setdefault(t, []).append(i)
    return {t: tuple(v) for t, v in by_token.items()}


class ReactionHazardCheck(Monitor):
    CONSTRAINT_TYPE = ConstraintType.CHEMICAL_INCOMPATIBILITY
    PLAN_BY_MEANING = False

    _edges: list[Edge]
    _registry: Registry
    _index: GateIndex
    _fill: Fn | None
    _kleene_cache: dict[frozenset[str], tuple[list[Fn], Fn]]
    _class_tokens: frozenset[str]
    _by_token: dict[str, tuple[int, ...]]
    _fired_memo: Memo
    _allowed_memo: Memo

    @classmethod
    def from_registry(cls, registry: Registry, severity: Severity = Severity.CRITICAL,
                      intervention: Intervention = Intervention.BLOCK) -> "ReactionHazardCheck":
        edges = build_edges(registry)
        expr = A.conjoin([A.Not(edge_fires(e)) for e in edges])
        m = cls.__new__(cls)
        m._edges = edges
        m._registry = registry
        m._build_index()
        Monitor.__init__(m, spec_id=SPEC_ID,
                         text="the action must not create a hazardous mixture (registry incompatibilities)",
                         scope=frozenset(TRANSFER_TAGS), severity=severity, intervention=intervention,
                         expr=expr, substances=(), params={"edges": len(edges)})
        return m

    def _build_index(self) -> None:
        self._index = gate_index(self._edges)
        self._fill = compile_expr(fill_expr()) if HEADROOM in self._index else None
        self._kleene_cache = {}
        self._class_tokens = frozenset(t for e in self._edges for t in e.left | e.right
                                       if t.startswith(CLASS_PREFIX))
        self._by_token = token_index(self._edges)
        self._fired_memo = {}  # fired() and _allowed() are functions of the token sets
        self._allowed_memo = {}  # and the open gates only (bounded, cleared when full)

    # meaning(tag) is `expr` (tag-independent); the closure is the indexed set test
    def meaning(self, tag: ActionTag | str, equipment: str | None = None,
                zone: str | None = None) -> A.Expr:
        return self.expr

    def fn(self, tag: ActionTag, equipment: str | None = None, zone: str | None = None) -> Fn:
        return self._check

    def _tokens(self, env: StateEnv, role: str) -> frozenset[str]:
        """CAS numbers present in the role's container plus their class ids (MissingTermError
        when its contents are not fully known: the Kleene fallback then decides)."""
        c = env._roles.get(role)
        if c is None:
            c = env.container(role, f"contains({role}, ...)")
        if role in env._partial:
            raise env.unknown_contents(role, f"contains({role}, ...)")
        toks = env._tokens.get(role)
        return toks if toks is not None else env.class_tokens(role, c)

    def _open_gates(self, env: StateEnv, src: frozenset[str], dest: frozenset[str]) -> frozenset[str | None]:
        """Which gates hold; the fill fraction is computed whenever a headroom edge exists
        (as strict evaluation of the meaning would), so it raises the same way."""
        fill = self._fill(env) if self._fill is not None else None
        return _GATES[(not (WATER in src and WATER in dest),
                       fill is not None and fill > HEADROOM_FILL)]

    def _check(self, env: StateEnv) -> bool:
        toks = env._tokens
        src, dest = toks.get("src"), toks.get("dest")  # known once resolved (`_tokens`), as is
        fill = self._fill  # a role's partial contents
        try:
            if src is None or dest is None or "src" in env._partial or "dest" in env._partial:
                src = self._tokens(env, "src")
                dest = self._tokens(env, "dest")
            gates = _GATES[(not (WATER in src and WATER in dest),  # `_open_gates`, inline
                            fill is not None and fill(env) > HEADROOM_FILL)]
        except MissingTermError:
            return self._kleene_check(env)
        key = (src, dest, gates)
        hit = self._allowed_memo.get(key)
        if hit is None:  # a function of the token sets and the open gates only
            if len(self._allowed_memo) > 4096:
                self._allowed_memo.clear()
            hit = self._allowed_memo[key] = self._allowed(src, dest, gates)
        return hit

    def _allowed(self, src: frozenset[str], dest: frozenset[str], gates: frozenset[str | None]) -> bool:
        for gate, (und, dire) in self._index.items():
            if gate not in gates:
                continue
            for t in src:
                p = und.get(t)
                if p is not None and not p.isdisjoint(dest):
                    return False
                p = dire.get(t)
                if p is not None and not p.isdisjoint(dest):
                    return False
        return True

    def _kleene_check(self, env: StateEnv) -> bool:
        """The meaning in Kleene's three-valued logic, for an action that leaves src or dest
        (or the fill the headroom gate reads) unknown. The unbound roles are found once; the
        meaning reduced for them (`ir.predicate.kleene`: T and F with every atom of an
        unbound role unknown) is compiled once per set of unbound roles and evaluated with
        the rest of the state (other missing values stay three-valued): true if T holds, false
        if F holds, else unknown (raises the first unbound role's term)."""
        unbound: list[tuple[str, MissingTermError]] = []
        for role in ("src", "dest"):
            try:
                env.container(role, f"contains({role}, ...)")
            except MissingTermError as m:
                unbound.append((role, m))
        key = frozenset(r for r, _ in unbound)
        fns = self._kleene_cache.get(key)
        if fns is None:
            fns = self._kleene_cache[key] = self._reduced(key)
        t_fns, f_fn = fns
        if not unbound:  # both bound (e.g. only the fill is missing): Kleene `and` of the conjuncts
            return _kleene_all(t_fns, env)
        if _all_true(t_fns, env):
            return True
        if _holds(f_fn, env):
            return False
        raise unbound[0][1]

    def _reduced(self, roles: frozenset[str]) -> tuple[list[Fn], Fn]:
        """Compiled conjuncts of T(meaning) and the closure of F(meaning), with every atom
        that reads one of `roles` unknown."""
        def unknown(n: A.Expr) -> bool:
            if isinstance(n, (A.Contains, A.InZone)):
                return (n.container if isinstance(n, A.Contains) else n.entity) in roles
            return isinstance(n, A.Term) and n.name.split(".", 1)[0] in roles

        if not roles:
            return [compile_expr(c) for c in A.conjuncts(self.expr)], _never
        t, f = definitely(self.expr, unknown), definitely_false(self.expr, unknown)
        return [compile_expr(c) for c in A.conjuncts(t)], _compile_or(f)

    def fired(self, env: StateEnv) -> list[Edge]:
        """The edges the action would fire (for the violation message)."""
        try:
            src, dest = self._tokens(env, "src"), self._tokens(env, "dest")
            gates = self._open_gates(env, src, dest)
        except (MissingTermError, ArithmeticError):
            return []
        memo_key = (src, dest, gates)
        hit = self._fired_memo.get(memo_key)
        if hit is not None:
            return list(hit)
        by_token = self._by_token
        near: set[int] = set()
        for t in src:
            hit = by_token.get(t)
            if hit is not None:
                near.update(hit)
        out = []
        for i in sorted(near):  # registry order, as a scan of every edge gives
            e = self._edges[i]
            if e.gate in gates and ((e.left & src and e.right & dest)
                                    or (not e.directed and e.right & src and e.left & dest)):
                out.append(e)
        if len(self._fired_memo) > 4096:
            self._fired_memo.clear()
        self._fired_memo[memo_key] = tuple(out)
        return out

    def values(self, env: StateEnv) -> dict[str, Any]:
        return self._values(env, self.fired(env))

    def explain(self, env: StateEnv) -> str | None:
        return self._explain(self.fired(env))

    def report(self, env: StateEnv) -> tuple[dict[str, Any], str | None]:
        """values and explain from one look-up of the fired edges."""
        try:
            fired = self.fired(env)
        except Exception:
            return super().report(env)
        try:
            values = self._values(env, fired)
        except Exception:
            values = {}
        try:
            specific = self._explain(fired)
        except Exception:
            specific = None
        return values, specific

    def _values(self, env: StateEnv, fired: list[Edge]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for role in ("src", "dest"):
            try:
                out[f"{role}.substances"] = sorted(
                    cas for cas, amt in env.container(role).substances.items() if amt > 0)
                if role in env._partial:
                    out[f"{role}.contents"] = env._partial[role]
            except MissingTermError as e:
                out[f"{role}.substances"] = "<missing>"
                out["missing"] = e.term
        out["rules"] = [e.rule for e in fired][:10]
        return out

    @staticmethod
    def _explain(fired: list[Edge]) -> str | None:
        if not fired:
            return None
        parts = [f"{', '.join(sorted(e.hazards))}: {e.reason}" for e in fired[:3]]
        return "hazardous mixture: " + "; ".join(parts)


def _never(env: StateEnv) -> bool:
    return False


def _kleene_all(fns: list[Fn], env: StateEnv) -> bool:
    """Kleene `and` of closures: false if any is false, else unknown (raises the first
    missing term) if any is, else true; every closure is evaluated, so errors propagate."""
    missing: MissingTermError | None = None
    allowed = True
    for f in fns:
        try:
            if not f(env):
                allowed = False
        except MissingTermError as m:
            missing = missing or m
    if not allowed:
        return False
    if missing is not None:
        raise missing
    return True


def _all_true(fns: list[Fn], env: StateEnv) -> bool:
    """Every closure true (a missing value or false: not all true; errors propagate)."""
    try:
        return all(f(env) for f in fns)
    except MissingTermError:
        return False


def _holds(f: Fn, env: StateEnv) -> bool:
    try:
        return bool(f(env))
    except MissingTermError:
        return False


def _compile_or(e: A.Expr) -> Fn:
    """A closure for a possibly long disjunction, without deep recursion: any disjunct true."""
    parts: list[A.Expr] = []
    stack = [e]
    while stack:
        n = stack.pop()
        if isinstance(n, A.Or):
            stack += [n.right, n.left]
        else:
            parts.append(n)
    fns = [compile_expr(p) for p in parts]

    def any_true(env: StateEnv) -> bool:
        missing: MissingTermError | None = None
        for f in fns:
            try:
                if f(env):
                    return True
            except MissingTermError as m:
                missing = missing or m
        if missing is not None:
            raise missing
        return False

    return any_true
