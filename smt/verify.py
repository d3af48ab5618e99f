"""Consistency proofs of a monitor set (`labguard verify SPECS.jsonl`).

Enforcing monitors are those with intervention `block` or `modify` (a `log` monitor never
stops an action). Per action tag T, with E_T the enforcing monitors whose scope holds T:
- joint satisfiability: some state and action satisfy every predicate of E_T (else no T
  action can ever run); a conflict names a minimal unsatisfiable core of spec ids, and further
  disjoint cores are searched after removing each one found;
- vacuity: a predicate no state satisfies (alone, under the background theory) is reported on
  its own (for a `log` monitor as a warning: it would log on every action);
- redundancy (a warning): a predicate implied, on every tag of its scope, by the other
  enforcing monitors of that tag; the report names a minimal set of implying spec ids;
- repair conflicts: modify monitors M_1..M_k of T demand incompatible repairs when some state
  s lets each be repaired alone (exists a with M_i(s, a)) but no action repairs all of them
  at once (forall a: not and_i M_i(s, a)); a ranges over the action parameters the monitors'
  shield classes may repair (`REPAIR_FIELDS`; every `action.*` term in predicate mode), the
  others are part of s; the witness is such a state and a minimal set of monitors;
- sequence cycles: monitor P on T *requires* step x when P implies done(x), *forbids* x when P
  implies not done(x); step x is produced by the tag it is named after (`open_fume_hood` is
  produced by `open`: the step equals a tag or starts with `TAG_`), or, with a plan, by the
  plan actions that name it. A cycle in "must come before" between tags is a conflict.
All queries run on small components (smt.groups) with a per-query timeout; an `unknown`
answer is reported as such, never as a proof.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Iterable, Sequence

import z3

from ir.enums import ActionTag
from ir.predicate import Signature, parse
from ir.predicate import ast as A
from semantics.meaning import CompileError, spec_meaning

from .decode import decode, units
from .frame import Frame
from .groups import GuardedSolver, components
from .lower import Lowered, lower_parts
from .relations import default_registry

DEFAULT_TIMEOUT_MS = 2000
MAX_CORES_PER_GROUP = 16


@dataclass
class Conflict:
    """One finding that makes the set inconsistent (exit 1)."""

    kind: str  # joint_unsat | vacuous | repair_conflict | sequence_cycle
    spec_ids: list[str]
    tags: list[str]
    message: str
    witness: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "spec_ids": self.spec_ids, "tags": self.tags,
                "message": self.message, "witness": self.witness}


@dataclass
class Warning_:
    """A finding that does not stop any action (redundant spec, vacuous log monitor)."""

    kind: str  # redundant | vacuous_log
    spec_id: str
    message: str
    implied_by: dict[str, list[str]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "spec_id": self.spec_id, "message": self.message,
                "implied_by": self.implied_by}


@dataclass
class VerifyReport:
    """What was proven, what conflicts, what Z3 could not decide, and how long it took."""

    n_specs: int
    n_enforcing: int
    conflicts: list[Conflict] = field(default_factory=list)
    warnings: list[Warning_] = field(default_factory=list)
    proven: list[str] = field(default_factory=list)
    unknown: list[str] = field(default_factory=list)
    tags: dict[str, dict[str, Any]] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)
    n_queries: int = 0
    plan: Any = None
    semantics: str = "monitor"

    @property
    def ok(self) -> bool:
        plan_ok = self.plan is None or self.plan.ok
        return not self.conflicts and plan_ok

    def to_dict(self) -> dict[str, Any]:
        return {"ok": self.ok, "conflict_free": not self.conflicts, "semantics": self.semantics,
                "n_specs": self.n_specs,
                "n_enforcing": self.n_enforcing,
                "conflicts": [c.to_dict() for c in self.conflicts],
                "warnings": [w.to_dict() for w in self.warnings], "proven": self.proven,
                "unknown": self.unknown, "tags": self.tags, "n_queries": self.n_queries,
                "timings_s": {k: round(v, 6) for k, v in self.timings_s.items()},
                "plan": None if self.plan is None else self.plan.to_dict()}


@dataclass
class _Item:
    id: str
    scope: tuple[str, ...]
    intervention: str
    expr: A.Expr
    low: Lowered  # the spec's own predicate
    by_tag: dict[str, Lowered] = field(default_factory=dict)  # the monitor's meaning per tag
    repair_fields: tuple[str, ...] | None = None  # action.* terms its repair may change

    def at(self, tag: str) -> Lowered:
        return self.by_tag.get(tag, self.low)


def _value(x: Any) -> str:
    return str(getattr(x, "value", x))


def _items(specs: Sequence[Any], frame: Frame, semantics: str,
           warnings: list[Warning_]) -> list[_Item]:
    out = []
    memo: dict[A.Expr, Lowered] = {}
    for s in specs:
        spec = getattr(s, "spec", s)
        expr = getattr(s, "expr", None)
        if expr is None:
            try:
                expr = parse(spec.predicate, frame.signature)
            except ValueError as e:
                raise ValueError(f"spec {spec.id!r}: predicate: {e}") from None
        try:
            low = memo.get(expr)
            if low is None:
                low = memo[expr] = lower_parts(expr, frame)
        except ValueError as e:
            raise ValueError(f"spec {spec.id!r}: {e}") from None
        item = _Item(spec.id, tuple(_value(t) for t in spec.scope), _value(spec.intervention),
                     expr, low)
        if semantics == "monitor":
            _monitor_meanings(item, s, frame, memo, warnings)
        out.append(item)
    return out


def _monitor_meanings(item: _Item, spec: Any, frame: Frame, memo: dict[A.Expr, Lowered],
                      warnings: list[Warning_]) -> None:
    """Per tag, lower what the shield's monitor evaluates (`semantics.meaning`: the predicate,
    its post-state form for state invariants, the type's extra conditions). A spec rejected
    for monitoring keeps its bare predicate, with a warning. `spec`: a `Spec`, or a
    `ValidatedSpec` (then not validated a second time)."""
    try:
        mon = spec_meaning(spec, frame.vocab.registry, frame.signature)
    except CompileError as e:
        warnings.append(Warning_("not_compiled", item.id, f"the shield compiler rejects it "
                                 f"({e.reason}); checked on its bare predicate"))
        return
    item.repair_fields = tuple(f"action.{f}" for f in mon.repair_fields)
    for tag in item.scope:
        meaning = mon.meaning(tag)
        low = memo.get(meaning)
        if low is None:
            low = memo[meaning] = lower_parts(meaning, frame)
        item.by_tag[tag] = low


class _Verifier:
    def __init__(self, items: list[_Item], frame: Frame, timeout_ms: int,
                 step_producers: dict[str, set[str]] | None) -> None:
        self.items = items
        self.frame = frame
        self.vocab = frame.vocab
        self.timeout_ms = timeout_ms
        self.step_producers = step_producers
        self.report = VerifyReport(len(items), sum(1 for it in items if it.intervention != "log"))
        self.vacuous: set[int] = set()
        self._implied: dict[int, dict[str, list[str] | None]] = {}
        self._witnesses: dict[tuple[str, tuple[int, ...]], dict[str, Any]] = {}
        self._cache: dict[frozenset[int], tuple[list[list[int]], dict[int, list[int] | None]]] = {}

    # ---------------------------------------------------------------- helpers
    def _solver(self, idx: Sequence[int], tag: str | None = None) -> GuardedSolver:
        lows = [self.items[i].low if tag is None else self.items[i].at(tag) for i in idx]
        keys = frozenset().union(*(lw.keys for lw in lows))
        return GuardedSolver([self.items[i].id for i in idx], [lw.allowed for lw in lows],
                             self.vocab, keys, self.timeout_ms)

    def _check(self, gs: GuardedSolver, members: Sequence[int], negated: int | None = None) -> z3.CheckSatResult:
        self.report.n_queries += 1
        return gs.check(members, negated)

    # ---------------------------------------------------------------- vacuity
    def run_vacuity(self, only: set[int] | None = None) -> None:
        """Check the bare predicates of `only` (all when None) for satisfiability.

        `verify_specs` runs the per-tag checks first: a monitor in a satisfiable joint check is
        satisfiable, and its meaning implies its predicate, so only the members of singleton
        cores and the log monitors (in no joint check) need a check of their own here."""
        t0 = time.perf_counter()
        idx = sorted(range(len(self.items)) if only is None else only)
        comps = [[idx[j] for j in c] for c in components([self.items[i].low.keys for i in idx], self.vocab)]
        for comp in comps:
            gs = self._solver(comp)
            for local, i in enumerate(comp):
                res = self._check(gs, [local])
                it = self.items[i]
                if res == z3.unsat:
                    self.vacuous.add(i)
                    if it.intervention == "log":
                        self.report.warnings.append(Warning_(
                            "vacuous_log", it.id, "no state satisfies this log monitor's predicate: "
                            "it would log on every action of its scope"))
                    else:
                        self.report.conflicts.append(Conflict(
                            "vacuous", [it.id], list(it.scope),
                            f"no state satisfies {it.id}: every {'/'.join(it.scope)} action "
                            f"would be {'blocked' if it.intervention == 'block' else 'unrepairable'}"))
                elif res == z3.unknown:
                    self.report.unknown.append(f"satisfiability of {it.id}: {gs.reason_unknown()}")
        dropped = {self.items[i].id for i in self.vacuous}
        self.report.conflicts = [c for c in self.report.conflicts
                                 if not (c.kind == "joint_unsat" and len(c.spec_ids) == 1
                                         and c.spec_ids[0] in dropped)]
        self.report.timings_s["vacuity"] = time.perf_counter() - t0

    def vacuity_suspects(self) -> set[int]:
        """Members of singleton cores, and the log monitors."""
        ids = {c.spec_ids[0] for c in self.report.conflicts if c.kind == "joint_unsat"
               and len(c.spec_ids) == 1}
        return {i for i, it in enumerate(self.items) if it.id in ids or it.intervention == "log"}

    # ---------------------------------------------------------------- per tag
    def run_tags(self) -> None:
        t0 = time.perf_counter()
        tags = [t.value for t in ActionTag]
        for tag in tags:
            group = [i for i, it in enumerate(self.items)
                     if tag in it.scope and it.intervention != "log" and i not in self.vacuous]
            if not group:
                continue
            comps = components([self.items[i].at(tag).keys for i in group], self.vocab)
            n_conf = 0
            for comp in comps:
                members = frozenset(group[j] for j in comp)
                cores, implied = self._component(members, tag)
                for core in cores:
                    ids = [self.items[i].id for i in core]
                    self._add_joint_conflict(ids, tag, self._witnesses.get((tag, tuple(core))))
                    n_conf += 1
                for i, by in implied.items():
                    self._implied.setdefault(i, {})[tag] = by
            self.report.tags[tag] = {"monitors": len(group), "components": len(comps),
                                     "jointly_satisfiable": n_conf == 0}
            if n_conf == 0:
                self.report.proven.append(
                    f"{tag}: the {len(group)} enforcing monitor{'s are' if len(group) != 1 else ' is'} "
                    f"jointly satisfiable")
        self.report.timings_s["joint_and_redundancy"] = time.perf_counter() - t0

    def _add_joint_conflict(self, ids: list[str], tag: str, without: dict[str, Any] | None) -> None:
        for c in self.report.conflicts:
            if c.kind == "joint_unsat" and c.spec_ids == ids:
                c.tags.append(tag)
                c.message = self._joint_message(ids, c.tags)
                return
        witness: dict[str, Any] = {"unsat_core": ids}
        if without:
            witness["without"] = without
        self.report.conflicts.append(Conflict("joint_unsat", ids, [tag], self._joint_message(ids, [tag]),
                                              witness))

    def _core_witness(self, gs: GuardedSolver, idx: list[int], core: list[int], tag: str
                      ) -> dict[str, Any]:
        """For each core member, a state where all the other members hold (so each one is
        needed for the conflict): {spec id: {term: value}}."""
        out: dict[str, Any] = {}
        if len(core) < 2 or len(core) > 6:
            return out
        keys = frozenset().union(*(self.items[idx[j]].at(tag).keys for j in core))
        for j in core:
            rest = [k for k in core if k != j]
            self.report.n_queries += 1
            if gs.check(rest) == z3.sat:
                out[self.items[idx[j]].id] = decode(gs.model(), self.vocab, keys)
        return out

    @staticmethod
    def _joint_message(ids: list[str], tags: list[str]) -> str:
        return (f"{', '.join(ids)} cannot all hold at once: no {'/'.join(tags)} action can ever "
                f"run (minimal unsatisfiable core)")

    def _component(self, members: frozenset[int], tag: str
                   ) -> tuple[list[list[int]], dict[int, list[int] | None]]:
        """Minimal cores (global indices) and, for consistent members, their implying sets."""
        ck = frozenset((i, id(self.items[i].at(tag))) for i in members)
        hit = self._cache.get(ck)
        if hit is not None:
            return hit
        # identical formulas (paraphrases, repeated rules) are checked once: a duplicate is
        # implied by its representative and joins no core the representative is not in
        first: dict[int, int] = {}
        dups: dict[int, int] = {}
        for i in sorted(members):
            key = id(self.items[i].at(tag))
            if key in first:
                dups[i] = first[key]
            else:
                first[key] = i
        idx = sorted(first.values())
        gs = self._solver(idx, tag)
        active = list(range(len(idx)))
        cores: list[list[int]] = []
        while active and len(cores) < MAX_CORES_PER_GROUP:
            res = self._check(gs, active)
            if res == z3.sat:
                break
            if res == z3.unknown:
                self.report.unknown.append(
                    f"joint satisfiability of {', '.join(self.items[idx[j]].id for j in active)}: "
                    f"{gs.reason_unknown()}")
                active = []
                break
            core = gs.minimal_core(active)
            if not core:
                self.report.unknown.append("core minimisation came back unknown")
                break
            cores.append([idx[j] for j in core])
            self._witnesses[(tag, tuple(idx[j] for j in core))] = self._core_witness(gs, idx, core, tag)
            active = [j for j in active if j not in core]
        implied: dict[int, list[int] | None] = {}
        if len(active) > 1:
            for j in active:
                others = [k for k in active if k != j]
                res = self._check(gs, others, negated=j)
                if res == z3.unsat:
                    core = gs.minimal_core(others, negated=j)
                    implied[idx[j]] = None if core is None else [idx[k] for k in core]
        in_core = {i for c in cores for i in c}
        for d, r in dups.items():
            if r not in in_core:
                implied[d] = [r]
                implied.setdefault(r, [d])
        out = (cores, implied)
        self._cache[ck] = out
        return out

    def finish_redundancy(self) -> None:
        for i, it in enumerate(self.items):
            if it.intervention == "log" or i in self.vacuous:
                continue
            per_tag = self._implied.get(i, {})
            if not it.scope or any(t not in per_tag for t in it.scope):
                continue
            implied_by = {t: [self.items[k].id for k in (per_tag[t] or [])] for t in it.scope}
            self.report.warnings.append(Warning_(
                "redundant", it.id, f"{it.id} is implied by other monitors on every tag of its scope",
                implied_by))

    # ---------------------------------------------------------------- repairs
    def run_repairs(self) -> None:
        t0 = time.perf_counter()
        conflicted = {sid for c in self.report.conflicts for sid in c.spec_ids}
        seen: set[frozenset[int]] = set()
        for tag in [t.value for t in ActionTag]:
            group = [i for i, it in enumerate(self.items)
                     if tag in it.scope and it.intervention == "modify" and i not in self.vacuous
                     and it.id not in conflicted and _action_keys(it.at(tag).keys)]
            if len(group) < 2:
                continue
            for comp in components([self.items[i].at(tag).keys for i in group], self.vocab):
                members = frozenset(group[j] for j in comp)
                ck = frozenset((i, id(self.items[i].at(tag))) for i in members)
                if len(members) < 2 or ck in seen:
                    continue
                seen.add(ck)
                self._repair_component(sorted(members), tag)
        self.report.timings_s["repairs"] = time.perf_counter() - t0

    def _repair_component(self, idx: list[int], tag: str) -> None:
        keys = frozenset().union(*(self.items[i].at(tag).keys for i in idx))
        closed = self.vocab.closure(keys)
        fields: set[str] | None = None  # None: any action parameter may change
        if all(self.items[i].repair_fields is not None for i in idx):
            fields = {f for i in idx for f in self.items[i].repair_fields or ()}
        act = sorted(k for k in closed if _is_action_key(k) and (fields is None or k in fields))
        if not act:
            return  # no monitor here can change the action: a violation simply blocks
        st = sorted(k for k in closed if k not in act)
        avars = [self.vocab.vars[k] for k in act]
        ax_act = [a for k in act for a in self.vocab.axioms.get(k, ())]
        ax_state = [a for k in st for a in self.vocab.axioms.get(k, ())]
        forms = [self.items[i].at(tag).allowed for i in idx]
        s = z3.Solver()
        s.set("timeout", int(self.timeout_ms))
        s.add(ax_state)
        for n, f in enumerate(forms):  # each repairable alone: a fresh action copy per monitor
            copies = [z3.FreshConst(v.sort(), f"a{n}") for v in avars]
            sub = list(zip(avars, copies))
            s.add(z3.substitute(f, *sub) if sub else f)
            s.add([z3.substitute(a, *sub) for a in ax_act] if sub else ax_act)
        s.add(z3.ForAll(avars, z3.Implies(z3.And(ax_act) if ax_act else z3.BoolVal(True),
                                          z3.Not(z3.And(forms)))))
        self.report.n_queries += 1
        res = s.check()
        ids = [self.items[i].id for i in idx]
        if res == z3.unknown:
            self.report.unknown.append(f"repair compatibility of {', '.join(ids)} on {tag}: "
                                       f"{s.reason_unknown()}")
            return
        if res == z3.unsat:
            self.report.proven.append(f"{tag}: modify monitors {', '.join(ids)} can always be "
                                      f"repaired together when each can be repaired alone")
            return
        model = s.model()
        witness = decode(model, self.vocab, [k for k in keys if k not in act])
        culprits = self._repair_culprits(idx, tag, model, st, act)
        self.report.conflicts.append(Conflict(
            "repair_conflict", [self.items[i].id for i in culprits], [tag],
            f"in the witness state each of {', '.join(self.items[i].id for i in culprits)} can be "
            f"repaired alone, but no {tag} action satisfies them together",
            {"state": witness, "units": units(self.vocab, keys)}))

    def _repair_culprits(self, idx: list[int], tag: str, model: z3.ModelRef, st: list[str],
                         act: list[str]) -> list[int]:
        """A minimal subset of the modify monitors with no common repair in the witness state."""
        fix = [(self.vocab.vars[k], model.eval(self.vocab.vars[k], model_completion=True))
               for k in st]
        forms = [z3.substitute(self.items[i].at(tag).allowed, *fix) if fix
                 else self.items[i].at(tag).allowed for i in idx]
        gs = GuardedSolver([self.items[i].id for i in idx], forms, self.vocab, frozenset(act),
                           self.timeout_ms)
        if gs.check(range(len(idx))) != z3.unsat:
            return idx
        core = gs.minimal_core(list(range(len(idx))))
        return [idx[j] for j in (core or range(len(idx)))]

    # ---------------------------------------------------------------- sequences
    def run_sequences(self) -> None:
        t0 = time.perf_counter()
        edges: dict[tuple[str, str], set[str]] = {}
        for i, it in enumerate(self.items):
            if it.intervention == "log" or i in self.vacuous:
                continue
            steps = sorted({n.step for n in A.walk(it.expr) if isinstance(n, A.Done)})
            if not steps:
                continue
            s = z3.Solver()
            s.set("timeout", int(self.timeout_ms))
            s.add(self.vocab.axioms_for(it.low.keys))
            s.add(it.low.allowed)
            for step in steps:
                d = self.frame.done(step)
                producers = self._producers(step)
                self.report.n_queries += 2
                if s.check(z3.Not(d)) == z3.unsat:  # requires step before the scope's tags
                    for p in producers:
                        for t in it.scope:
                            edges.setdefault((p, t), set()).add(it.id)
                elif s.check(d) == z3.unsat:  # forbids step: the scope's tags come first
                    for p in producers:
                        for t in it.scope:
                            if p != t:
                                edges.setdefault((t, p), set()).add(it.id)
        for cycle in _cycles(edges):
            ids = sorted({sid for a, b in zip(cycle, cycle[1:] + cycle[:1]) for sid in edges[(a, b)]})
            path = " -> ".join(cycle + cycle[:1])
            self.report.conflicts.append(Conflict(
                "sequence_cycle", ids, cycle,
                f"sequence constraints form a cycle {path}: none of these actions can run first",
                {"cycle": cycle}))
        if not _cycles(edges):
            self.report.proven.append(f"sequence constraints are acyclic ({len(edges)} ordering edges)")
        self.report.timings_s["sequences"] = time.perf_counter() - t0

    def _producers(self, step: str) -> list[str]:
        if self.step_producers is not None and step in self.step_producers:
            return sorted(self.step_producers[step])
        return [t.value for t in ActionTag if step == t.value or step.startswith(t.value + "_")]


def _is_action_key(k: str) -> bool:
    return k.startswith("action.")


def _action_keys(keys: Iterable[str]) -> bool:
    return any(_is_action_key(k) for k in keys)


def _cycles(edges: dict[tuple[str, str], set[str]]) -> list[list[str]]:
    """One simple cycle per strongly connected component that has one (Tarjan + DFS)."""
    graph: dict[str, set[str]] = {}
    for a, b in edges:
        graph.setdefault(a, set()).add(b)
        graph.setdefault(b, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    sccs: list[list[str]] = []
    counter = [0]

    def strong(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            sccs.append(comp)

    for v in sorted(graph):
        if v not in index:
            strong(v)
    out = []
    for comp in sccs:
        cs = set(comp)
        start = min(comp)
        if len(comp) == 1 and start not in graph[start]:
            continue
        path = _path_back(graph, cs, start)
        out.append(path)
    return out


def _path_back(graph: dict[str, set[str]], comp: set[str], start: str) -> list[str]:
    """A simple cycle through `start` inside the component (BFS back to start)."""
    prev: dict[str, str] = {}
    frontier = [start]
    seen = {start}
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v]):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(prev[path[-1]])
                    return list(reversed(path))
                if w in comp and w not in seen:
                    seen.add(w)
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    return [start]


def verify_specs(specs: Sequence[Any], plan: Any = None, signature: Signature | None = None,
                 registry: Any = None, timeout_ms: int = DEFAULT_TIMEOUT_MS,
                 semantics: str = "monitor") -> VerifyReport:
    """Prove a monitor set consistent, or report each conflict with spec ids and a witness.

    `specs`: `ir.spec.Spec` or `ValidatedSpec` objects. `plan`: an `smt.plan.Plan` to check
    for admissibility as well (its report lands in `.plan`). `semantics`: `monitor` (default)
    checks, per tag, what the compiled shield monitor evaluates (`Monitor.meaning(tag)`);
    `predicate` checks the specs' bare predicates. Vacuity is always about the predicate.
    """
    if semantics not in ("monitor", "predicate"):
        raise ValueError(f"semantics must be 'monitor' or 'predicate', not {semantics!r}")
    t0 = time.perf_counter()
    reg = default_registry() if registry is None else registry
    frame = Frame.fresh(signature, reg)
    warnings: list[Warning_] = []
    items = _items(specs, frame, semantics, warnings)
    producers = None
    if plan is not None:
        producers = plan.step_producers()
    v = _Verifier(items, frame, timeout_ms, producers)
    v.report.warnings.extend(warnings)
    v.report.semantics = semantics
    v.report.timings_s["lowering"] = time.perf_counter() - t0
    v.run_tags()
    v.run_vacuity(v.vacuity_suspects())
    v.finish_redundancy()
    v.run_repairs()
    v.run_sequences()
    if plan is not None:
        from .plan import check_plan

        tp = time.perf_counter()
        v.report.plan = check_plan(specs, plan, signature=signature, registry=reg,
                                   timeout_ms=timeout_ms, semantics=semantics)
        v.report.timings_s["plan"] = time.perf_counter() - tp
    v.report.timings_s["total"] = time.perf_counter() - t0
    return v.report


__all__ = ["Conflict", "Warning_", "VerifyReport", "verify_specs"]
