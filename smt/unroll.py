"""Unrolling a plan into Z3 for bounded model checking (used by smt.plan).

The state at step k is one Z3 variable per item (container attribute, equipment or robot term,
`contains(container, CAS)`, `done(step)`, `in_zone(entity, zone)`, air reading), named
`s{k}:...`; action k's parameters are constants `a{k}:action.*`. Step k's action rebinds the
roles (`src`, `dest` from the action, `held` from the robot), and `semantics.effects` — THE
effect model the shield and the simulator use — gives the transition: each
`Update(target, expr)` sets the target at k+1 to `expr` lowered at k; every other item keeps
its value (frame axiom); `fill_fraction` and class atoms are derived at every step by the
background axioms. Which terms are missing at each step is tracked statically (a container
whose contents are not fully known, `semantics.state.contents_unknown`, starts with every
`contains` atom it does not list as present unknown, and a transfer carries that into dest); a monitor whose
meaning reads a missing atom allows the step iff `ir.predicate.kleene.definitely` holds (true
whatever the missing atoms are), the shield's three-valued evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from collections.abc import Callable, Iterable, Iterator
from typing import Any

import z3

from ir.enums import CLASS_PREFIX
from ir.predicate import Signature, parse, to_text
from ir.predicate import ast as A
from ir.predicate.kleene import definitely
from ir.predicate.signature import CONTAINER_ROLES
from semantics.action import NUMERIC_FIELDS
from semantics.effects import effective_updates
from semantics.meaning import CompileError, spec_meaning
from semantics.state import contents_unknown

from .frame import StepFrame
from .lower import Lowered, lower_parts, real_literal
from .plan_model import PlanError, Range
from .vocab import Vocabulary, air_key, done_key, zone_key

CONTAINER_ATTRS = ("volume_ml", "capacity_ml", "temperature_c", "lidded", "labeled", "is_waste",
                   "kind", "material")
GLOBAL_TERMS = {
    "hotplate.on": ("hotplate", "on"), "hotplate.temperature_c": ("hotplate", "temperature_c"),
    "hotplate.setpoint_c": ("hotplate", "setpoint_c"), "fume_hood.on": ("fume_hood", "on"),
    "fume_hood.sash_height_m": ("fume_hood", "sash_height_m"),
    "fume_hood.face_velocity_m_s": ("fume_hood", "face_velocity_m_s"),
    "centrifuge.balanced": ("centrifuge", "balanced"),
    "centrifuge.lid_closed": ("centrifuge", "lid_closed"), "centrifuge.rpm": ("centrifuge", "rpm"),
    "ee.speed_m_s": ("robot", "ee_speed_m_s"), "ee.x_m": ("robot", "ee_x_m"),
    "ee.y_m": ("robot", "ee_y_m"), "ee.z_m": ("robot", "ee_z_m"),
    "gripper.force_n": ("robot", "gripper_force_n"),
    **{f"ppe.{p}": ("ppe", p) for p in ("gloves", "goggles", "lab_coat", "face_shield", "respirator")},
}


Item = tuple[str, ...]


@dataclass
class PlanMonitor:
    """A spec as the plan checker sees it: with the compiled shield monitor when the shield
    compiles it (then step k checks `Monitor.meaning(tag, equipment)`), else its predicate."""

    id: str
    scope: frozenset[str]
    intervention: str
    expr: A.Expr
    mon: Any = None

    def meaning(self, action: Any) -> A.Expr:
        if self.mon is None:
            return self.expr
        return self.mon.meaning(action.tag, action.equipment)

    def all_meanings(self, actions: Iterable[Any]) -> list[A.Expr]:
        out = [self.expr]
        out += [self.meaning(a) for a in actions if a.tag.value in self.scope]
        return out


class Unroller:
    """Builds the BMC formula of one action sequence.

    `symbolic_init=True`: the initial values and the action parameters are not asserted in
    `constraints` but listed in `bindings` (equalities `s0:item == value`, `a{k}:action.f ==
    value`), so the formula serves every initial state and plan of the same `shape()`;
    `bind(state, steps)` gives the equalities of another one (smt.plan.PlanChecker)."""

    def __init__(self, monitors: list[PlanMonitor], state: Any, steps: list[Any],
                 free: dict[str, Range], signature: Signature, registry: Any,
                 symbolic_init: bool = False) -> None:
        self.symbolic_init = symbolic_init
        self.bindings: list[z3.BoolRef] = []
        # most initial values recur from plan to plan: each equality is built once
        self._initial_eq = lru_cache(maxsize=50_000)(self._build_initial_eq)
        self.monitors = monitors
        self.state = state
        self.steps = steps
        self.free = free
        self.sig = signature
        self.vocab = Vocabulary(signature, registry)
        self.registry = registry
        self.constraints: list[z3.BoolRef] = []
        self.substances = self._substances()
        self.items = self._items()
        self.defined: list[set[Item]] = []
        self.roles: list[dict[str, str]] = []
        self.step_ok: list[z3.BoolRef] = []
        self.mon_ok: list[dict[str, z3.BoolRef]] = []
        self.missing: list[dict[str, list[str]]] = []
        self.free_vars: dict[str, z3.ExprRef] = {}

    # ---- universe
    def _substances(self) -> list[str]:
        subs: set[str] = set()
        for c in self.state.containers.values():
            subs.update(c.substances)
        members = self.vocab.members()
        for m in self.monitors:
            for s in {x for e in m.all_meanings(self.steps) for x in A.substances(e)}:
                if s.startswith(CLASS_PREFIX):
                    subs.update(members.get(s[len(CLASS_PREFIX):], ()))
                else:
                    subs.add(s)
        return sorted(subs)

    def _items(self) -> list[Item]:
        """The state variables: container attributes and contents, global terms, and the
        steps, zone memberships and air readings the state, the actions or a monitor name."""
        items: list[Item] = []
        for cid in sorted(self.state.containers):
            items += [("term", cid, a) for a in CONTAINER_ATTRS]
            items += [("term", cid, a) for a in sorted(self.state.containers[cid].extra)]
            items += [("contains", cid, s) for s in self.substances]
        items += [("global", n) for n in GLOBAL_TERMS]
        items += [("global", n) for n in sorted(self.state.extra) if n.split(".")[0] not in CONTAINER_ROLES]
        steps, zones, air = self._named_flags()
        items += [("done", s) for s in sorted(steps)]
        items += [("zone", e, z) for e, z in sorted(zones)]
        items += [("air", s) for s in sorted(air)]
        return items

    def _named_flags(self) -> tuple[set[str], set[tuple[str, str]], set[str]]:
        """Steps, (entity, zone) pairs and air substances: those of `_plan_flags`, and those a
        monitor's meaning reads (`in_zone` of a role: any container)."""
        steps, zones, air = self._plan_flags()
        for n in self._meaning_nodes():
            if isinstance(n, A.Done):
                steps.add(n.step)
            elif isinstance(n, A.AirPpm):
                air.add(n.substance)
            elif isinstance(n, A.InZone):
                ents = ["ee"] if n.entity == "ee" else list(self.state.containers)
                zones.update((e, n.zone) for e in ents)
        return steps, zones, air

    def _plan_flags(self) -> tuple[set[str], set[tuple[str, str]], set[str]]:
        """The state's steps, zones (and each container's location) and air readings, plus
        the steps the actions complete and the zones they move to (any entity may be moved)."""
        steps = set(self.state.done) | {a.step for a in self.steps if a.step}
        zones = {(ent, z) for ent, zs in self.state.zones.items() for z in zs}
        zones.update((c.id, c.location) for c in self.state.containers.values() if c.location)
        for a in self.steps:
            if a.zone:
                zones.update((e, a.zone) for e in ["ee", *self.state.containers])
        return steps, zones, set(self.state.air_ppm)

    def _meaning_nodes(self) -> Iterator[A.Expr]:
        """Every node of every monitor's meanings on this plan's actions."""
        for m in self.monitors:
            for e in m.all_meanings(self.steps):
                yield from A.walk(e)

    def var(self, k: int, item: Item) -> z3.ExprRef:
        p = f"s{k}:"
        kind = item[0]
        if kind == "term":
            decl = self.sig.get(f"dest.{item[2]}")
            if decl is None:
                raise PlanError(f"term {item[1]}.{item[2]} is not declared in the signature")
            return self.vocab.term(f"{p}{item[1]}.{item[2]}", decl)
        if kind == "global":
            decl = self.sig.get(item[1])
            if decl is None:
                raise PlanError(f"term {item[1]} is not declared in the signature")
            return self.vocab.term(p + item[1], decl)
        if kind == "contains":
            return self.vocab.contains(f"{p}{item[1]}", item[2])
        if kind == "done":
            return self.vocab.flag(p + done_key(item[1]))
        if kind == "zone":
            ent = "ee" if item[1] == "ee" else f"{p}{item[1]}"
            return self.vocab.flag(p + zone_key(ent, item[2]))
        return self.vocab.air(p + air_key(item[1]))

    # ---- initial state
    def _initial_value(self, item: Item, state: Any = None) -> Any:
        s = self.state if state is None else state
        kind = item[0]
        if kind == "term":
            c = s.containers[item[1]]
            if item[2] in CONTAINER_ATTRS:
                return getattr(c, item[2])
            return c.extra.get(item[2])
        if kind == "global":
            if item[1] in GLOBAL_TERMS:
                sec, attr = GLOBAL_TERMS[item[1]]
                obj = getattr(s, sec)
                return None if obj is None else getattr(obj, attr)
            return s.extra.get(item[1])
        if kind == "contains":
            c = s.containers[item[1]]
            if c.substances.get(item[2], 0.0) > 0:
                return True
            return None if contents_unknown(c) is not None else False  # unlisted: unknown
        if kind == "done":
            return item[1] in s.done
        if kind == "zone":
            ent, z = item[1], item[2]
            if ent in s.zones:
                return z in s.zones[ent]
            if ent != "ee" and s.containers[ent].location is not None:
                return s.containers[ent].location == z
            return None
        return s.air_ppm.get(item[1])

    @staticmethod
    def _free_name(item: Item) -> str | None:
        if item[0] == "term":
            return f"{item[1]}.{item[2]}"
        if item[0] == "global":
            return item[1]
        return None

    def _init(self) -> set[Item]:
        known = {self._free_name(i) for i in self.items} - {None}
        for free_name in self.free:
            if free_name not in known:
                raise PlanError(f"free: {free_name!r} is not a term of this plan's state "
                                f"(write CONTAINER.ATTR or e.g. hotplate.temperature_c)")
        defined: set[Item] = set()
        for item in self.items:
            v = self.var(0, item)
            name = self._free_name(item)
            if name is not None and name in self.free:
                r = self.free[name]
                if r.min is not None:
                    self.constraints.append(v >= real_literal(r.min))
                if r.max is not None:
                    self.constraints.append(v <= real_literal(r.max))
                self.free_vars[name] = v
                defined.add(item)
                continue
            val = self._initial_value(item)
            if val is None:
                continue
            defined.add(item)
            (self.bindings if self.symbolic_init else self.constraints).append(v == self._const(v, val))
        return defined

    # ---- reuse across initial states (symbolic_init)
    def shape(self) -> tuple[Any, ...]:
        """Everything the formula depends on besides the initial values and the action
        parameters' values: the items, which of them are known initially, the free ranges,
        the robot's grip, the devices and each step's tag, roles, device, zone, step and
        which parameters it sets. Two plans of one shape have the same formula up to
        `bindings` (built over the same monitors and signature)."""
        free = tuple(sorted((k, r.min, r.max) for k, r in self.free.items()))
        known = frozenset(i for i in self.items
                          if self._free_name(i) in self.free or self._initial_value(i) is not None)
        steps = tuple((a.tag.value, a.src, a.dest, a.equipment, a.zone, a.step,
                       tuple(getattr(a, f) is None for f in NUMERIC_FIELDS)) for a in self.steps)
        robot = self.state.robot
        return (tuple(self.items), known, free, steps, robot.holding if robot is not None else None,
                frozenset(getattr(self.state, "devices", frozenset())))

    def bind(self, state: Any, steps: list[Any]) -> list[z3.BoolRef]:
        """The initial-value and action-parameter equalities of (state, steps), a plan of
        this unroller's shape (checked by the caller), over this unroller's variables."""
        out: list[z3.BoolRef] = []
        for item in self.items:
            name = self._free_name(item)
            if name is not None and name in self.free:
                continue
            val = self._initial_value(item, state)
            if val is None:
                continue
            out.append(self._initial_eq(item, type(val).__name__, val))
        for k, a in enumerate(steps):
            out.extend(self._action_values(k, a))
        return out

    def _build_initial_eq(self, item: Item, kind: str, val: Any) -> z3.BoolRef:
        """`s0:item == val` (`kind`, the value's type name, keeps 1, 1.0 and True apart in the cache)."""
        v = self.var(0, item)
        if z3.is_bool(v):
            return v if val else z3.Not(v)
        return v == self._const(v, val)

    def _const(self, v: z3.ExprRef, val: Any) -> z3.ExprRef:
        if z3.is_bool(v):
            return z3.BoolVal(bool(val))
        if z3.is_int(v):
            info = self.vocab.info[str(v)]
            if info.values and str(val) not in info.values:
                raise PlanError(f"initial_state: {str(v).split(':', 1)[1]} = {val!r} is not one of "
                                f"the declared values")
            return z3.IntVal(self.vocab.string_code(str(val)))
        if isinstance(val, bool) or not isinstance(val, (int, float)):
            raise PlanError(f"value {val!r} for {v} is not a number")
        return real_literal(float(val))

    # ---- static definedness of atoms
    def _atom_item(self, node: A.Expr, roles: dict[str, str]) -> list[Item] | str | None:
        """Items an atom reads; a string names a missing role binding; None: always defined."""
        if isinstance(node, A.Term):
            return self._term_items(node.name, roles)
        if isinstance(node, A.Contains):
            return self._contains_items(node, roles)
        if isinstance(node, A.InZone):
            if node.entity == "ee":
                return [("zone", "ee", node.zone)]
            if node.entity not in roles:
                return f"in_zone({node.entity}, ...)"
            return [("zone", roles[node.entity], node.zone)]
        if isinstance(node, A.AirPpm):
            return [("air", node.substance)]
        return None

    @staticmethod
    def _term_items(name: str, roles: dict[str, str]) -> list[Item] | str | None:
        ent, attr = name.split(".", 1)
        if ent == "action":
            return None
        if ent not in CONTAINER_ROLES:
            return [("global", name)]
        if ent not in roles:
            return name
        if attr == "fill_fraction":
            return [("term", roles[ent], "volume_ml"), ("term", roles[ent], "capacity_ml")]
        return [("term", roles[ent], attr)]

    def _contains_items(self, node: A.Contains, roles: dict[str, str]) -> list[Item] | str:
        if node.container not in roles:
            return f"contains({node.container}, ...)"
        cid = roles[node.container]
        if not node.substance.startswith(CLASS_PREFIX):
            return [("contains", cid, node.substance)]
        # a class atom is the `or` of its members (vocab axioms): unknown when any is;
        # a class with no member here reads every substance of the container
        members = set(self.vocab.members().get(node.substance[len(CLASS_PREFIX):], ()))
        items: list[Item] = [("contains", cid, x) for x in self.substances if x in members]
        return items or [("contains", cid, x) for x in self.substances]

    def _unknown(self, k: int, action: Any) -> Callable[[A.Expr], bool]:
        """Whether a node is an atom that reads a value missing at step k."""
        roles, defined = self.roles[k], self.defined[k]

        def unknown(n: A.Expr) -> bool:
            if isinstance(n, A.Term) and n.name.startswith("action."):
                return getattr(action, n.name[7:], None) is None
            got = self._atom_item(n, roles)
            if isinstance(got, str):
                return True
            return got is not None and any(it not in defined for it in got)

        return unknown

    def _missing(self, expr: A.Expr, k: int, action: Any) -> list[str]:
        """Names of the atoms of expr that read a value missing at step k (`_unknown`)."""
        unknown = self._unknown(k, action)
        out = []
        for n in A.walk(expr):
            if not unknown(n):
                continue
            if isinstance(n, A.Term) and n.name.startswith("action."):
                out.append(n.name)
                continue
            got = self._atom_item(n, self.roles[k])
            out.append(got if isinstance(got, str) else _show(n))
        return sorted(set(out))

    # ---- unrolling
    def build(self) -> None:
        self.defined.append(self._init())
        holding = self.state.robot.holding if self.state.robot is not None else None
        for k, a in enumerate(self.steps):
            roles = {r: c for r, c in (("src", a.src), ("dest", a.dest), ("held", holding))
                     if c is not None and c in self.state.containers}
            self.roles.append(roles)
            frame = StepFrame(self.vocab, k, roles)
            self._action(k, a)
            self._monitors(k, a, frame)
            self.defined.append(self._transition(k, a, frame))
            if a.tag.value == "pick":
                holding = a.src or a.dest
            elif a.tag.value in ("place", "store"):
                holding = None

    def _action(self, k: int, a: Any) -> None:
        (self.bindings if self.symbolic_init else self.constraints).extend(self._action_values(k, a))

    def _action_values(self, k: int, a: Any) -> list[z3.BoolRef]:
        out = []
        for f in NUMERIC_FIELDS:
            val = getattr(a, f)
            decl = self.sig.get(f"action.{f}")
            if val is None or decl is None:
                continue
            v = self.vocab.term(f"a{k}:action.{f}", decl)
            out.append(v == real_literal(float(val)))
        return out

    def _monitors(self, k: int, a: Any, frame: StepFrame) -> None:
        oks: dict[str, z3.BoolRef] = {}
        missing: dict[str, list[str]] = {}
        for m in self.monitors:
            if a.tag.value not in m.scope or m.intervention == "log":
                continue
            meaning = m.meaning(a)
            miss = self._missing(meaning, k, a)
            if miss:
                # Kleene, as the shield evaluates: the monitor passes iff its meaning is
                # true whatever the missing atoms hold (ir.predicate.kleene)
                missing[m.id] = miss
                meaning = definitely(meaning, self._unknown(k, a))
            oks[m.id] = lower_parts(meaning, frame).allowed
        self.mon_ok.append(oks)
        self.missing.append(missing)
        self.step_ok.append(z3.And(list(oks.values())) if oks else z3.BoolVal(True))

    def _transition(self, k: int, a: Any, frame: StepFrame) -> set[Item]:
        """Constrain state k+1 by action k's effects (`semantics.effects`); every other item
        keeps its value. Returns the items defined at k+1."""
        new: dict[Item, tuple[z3.ExprRef, bool]] = {}
        for u in effective_updates(a, getattr(self.state, "devices", frozenset())):
            for item, expr in self._targets(k, a, u, new):
                if item not in self.items:
                    continue
                low: Lowered = lower_parts(expr, frame)
                new[item] = (low.value, not self._missing(expr, k, a))
                if not z3.is_true(low.defined):
                    self.step_ok[k] = z3.And(self.step_ok[k], low.defined)
        return self._next_state(k, new)

    def _targets(self, k: int, a: Any, u: Any, new: dict[Item, tuple[z3.ExprRef, bool]]
                 ) -> list[tuple[Item, A.Expr]]:
        """The items one update `u` writes at step k, with the expression each gets (an
        exclusive zone move also clears the entity's other zones in `new`)."""
        t = u.target
        roles = self.roles[k]
        if isinstance(t, str):
            return self._term_targets(k, a, u)
        if isinstance(t, A.Contains):
            if t.container not in roles:
                return []
            return [(("contains", roles[t.container], s), _instantiate(u.expr, s)) for s in self.substances]
        if isinstance(t, A.Done):
            return [(("done", t.step), u.expr)]
        if isinstance(t, A.InZone):
            ent = "ee" if t.entity == "ee" else roles.get(t.entity)
            if ent is None:
                return []
            if u.exclusive:
                for it in self.items:
                    if it[0] == "zone" and it[1] == ent and it[2] != t.zone:
                        new[it] = (z3.BoolVal(False), True)
            return [(("zone", ent, t.zone), u.expr)]
        return []

    def _term_targets(self, k: int, a: Any, u: Any) -> list[tuple[Item, A.Expr]]:
        """A term update: a role's container attribute or a global term (fill fractions are
        derived by the axioms at every step, never written)."""
        ent, attr = u.target.split(".", 1)
        if attr == "fill_fraction":
            return []
        if ent not in CONTAINER_ROLES:
            return [(("global", u.target), u.expr)]
        if ent in self.roles[k]:
            return [(("term", self.roles[k][ent], attr), u.expr)]
        if u.required:
            raise PlanError(f"step {k} ({a.tag.value}): the action binds no {ent} "
                            f"container, which its effect {u.target} needs")
        return []

    def _next_state(self, k: int, new: dict[Item, tuple[z3.ExprRef, bool]]) -> set[Item]:
        """Equalities of state k+1 (written items, frame axiom for the rest); defined items."""
        defined: set[Item] = set()
        for item in self.items:
            nxt = self.var(k + 1, item)
            if item in new:
                val, ok = new[item]
                self.constraints.append(nxt == val)
                if ok:
                    defined.add(item)
            else:
                self.constraints.append(nxt == self.var(k, item))
                if item in self.defined[k]:
                    defined.add(item)
        return defined


def _show(n: A.Expr) -> str:
    return to_text(n)


def _instantiate(e: A.Expr, substance: str) -> A.Expr:
    if isinstance(e, A.Contains) and e.substance == "*":
        return A.Contains(e.container, substance)
    if isinstance(e, A.Neg):
        return A.Neg(_instantiate(e.operand, substance))
    if isinstance(e, A.Not):
        return A.Not(_instantiate(e.operand, substance))
    if isinstance(e, (A.Arith, A.Compare)):
        return type(e)(e.op, _instantiate(e.left, substance), _instantiate(e.right, substance))
    if isinstance(e, (A.And, A.Or, A.Implies)):
        return type(e)(_instantiate(e.left, substance), _instantiate(e.right, substance))
    return e


def monitors_of(specs: Iterable[Any], signature: Signature, registry: Any,
                 semantics: str) -> list[PlanMonitor]:
    out = []
    for s in specs:
        spec = getattr(s, "spec", s)
        expr = getattr(s, "expr", None) or parse(spec.predicate, signature)
        mon = None
        if semantics == "monitor":
            try:
                mon = spec_meaning(spec, registry, signature)
            except CompileError:
                mon = None
        out.append(PlanMonitor(spec.id, frozenset(str(getattr(t, "value", t)) for t in spec.scope),
                            str(getattr(spec.intervention, "value", spec.intervention)), expr, mon))
    return out
