"""The monitor base class: a spec's predicate compiled into a check over (state, action).

Meaning of a monitor for an action with tag t (`Monitor.meaning(t)`): the predicate
`semantics.meaning.monitor_meaning` defines for the class's constraint type (its
`MeaningRule`: post-state or pre-state only, repair fields, mixture conditions), the same
formula the verifier lowers to Z3 (`smt.verify`, `smt.unroll`). The monitor allows the action
iff meaning(t) evaluates to true; a missing term or an evaluation error blocks (the Shield
catches and reports them).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from ir.enums import ActionTag, ConstraintType, Intervention, Severity
from ir.predicate import ast as A
from ir.predicate.printer import to_text
from ir.registry import Registry
from semantics.action import SemanticAction
from semantics.env import StateEnv
from shield.fastpath import Fn, compile_expr
from semantics.meaning import RULES, is_transition, monitor_meaning
from shield.keys import ActionKey, action_key
from shield.repair import Repair, RepairPlan, repair_action
from shield.report import Reader, compile_readers, read
from semantics.state import LabState
from shield.verdicts import as_verdict, not_a_verdict

__all__ = ["Monitor", "action_key"]


@dataclass(eq=False)
class Monitor:
    """One compiled spec. Subclasses (one per constraint type) set the class variables."""

    spec_id: str
    text: str
    scope: frozenset[ActionTag]
    severity: Severity
    intervention: Intervention
    expr: A.Expr
    substances: tuple[str, ...] = ()
    params: dict[str, Any] = field(default_factory=dict)

    CONSTRAINT_TYPE: ClassVar[ConstraintType]
    POST_STATE: ClassVar[bool] = True
    REPAIR_FIELDS: ClassVar[tuple[str, ...]] = ()
    """Action parameters a modify repair may change, in order of preference. POST_STATE and
    REPAIR_FIELDS are the type's `semantics.meaning.RULES` entry (set for each subclass)."""
    REPAIR_MODE: ClassVar[str] = "reduce"
    """`reduce`: the largest feasible value in [0, proposed]; `nearest`: the closest one."""
    PLAN_BY_MEANING: ClassVar[bool] = True
    """True when `fn` is the closure of `meaning` (the Shield's plan may then split it)."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if not hasattr(cls, "CONSTRAINT_TYPE"):  # an intermediate base: its subclasses set it
            return
        rule = RULES[cls.CONSTRAINT_TYPE]
        cls.POST_STATE = rule.post_state
        cls.REPAIR_FIELDS = rule.repair_fields

    def __post_init__(self) -> None:
        cls = type(self)
        self.label = (cls.__name__, cls.CONSTRAINT_TYPE.value)
        """(check name, constraint type) as a violation names them."""
        self.repair_verifies = cls.PLAN_BY_MEANING and cls.fn is Monitor.fn and cls.repair is Monitor.repair
        """A repaired action this monitor returns satisfies it: its search evaluated its whole
        meaning there (so a re-check need not evaluate it again)."""
        self._fns: dict[ActionKey, Fn] = {}
        self._meanings: dict[ActionKey, A.Expr] = {}
        self._readers: dict[ActionKey, tuple[Reader, ...]] = {}
        self._repairs: dict[ActionKey, RepairPlan] = {}
        for tag in self.scope:
            self.fn(tag)
            if self.intervention == Intervention.MODIFY and self.REPAIR_FIELDS:
                self.repair_plan((tag, None, None))  # compiled once, here

    # ----- meaning ----------------------------------------------------------------------
    @property
    def check_name(self) -> str:
        return type(self).__name__

    @property
    def constraint_type(self) -> ConstraintType:
        return self.CONSTRAINT_TYPE

    def is_transition(self) -> bool:
        return is_transition(self.expr)

    def meaning(self, tag: ActionTag | str, equipment: str | None = None,
                zone: str | None = None) -> A.Expr:
        """The predicate this monitor evaluates for an action with this tag, device and
        target zone (see module doc)."""
        tag = ActionTag(tag)
        key = (tag, equipment, zone)
        hit = self._meanings.get(key)
        if hit is not None:
            return hit
        out = monitor_meaning(self.expr, RULES[self.CONSTRAINT_TYPE], self.substances, tag, equipment, zone)
        self._meanings[key] = out
        return out

    def fn(self, tag: ActionTag, equipment: str | None = None, zone: str | None = None) -> Fn:
        """The compiled closure of `meaning(tag, equipment, zone)` (cached)."""
        key = (tag, equipment, zone)
        f = self._fns.get(key)
        if f is None:
            if len(self._fns) > 4096:
                self._fns.clear()
                self._meanings.clear()
                self._readers.clear()
                self._repairs.clear()
            f = self._fns[key] = compile_expr(self.meaning(tag, equipment, zone))
        return f

    def reads_only_meaning(self) -> bool:
        """True when `fn` is the closure of `meaning` (so it reads only the meaning's terms)."""
        return self.PLAN_BY_MEANING and type(self).fn is Monitor.fn

    def check(self, state: LabState, action: SemanticAction, registry: Registry | None = None) -> bool:
        """True when the action is allowed (raises MissingTermError / EvaluationError, also
        for a result that is not a real bool)."""
        r = as_verdict(self.fn(*action_key(action))(StateEnv(state, action, registry)))
        if r is True or r is False:
            return r
        raise not_a_verdict(r)

    def values(self, env: StateEnv) -> dict[str, Any]:
        """The values this monitor read on env (for the violation report; `shield.report`)."""
        key = action_key(env.action)
        readers = self._readers.get(key)
        if readers is None:
            readers = self._readers[key] = compile_readers(self.meaning(*key))
        return read(readers, env)

    def explain(self, env: StateEnv) -> str | None:
        """A specific message for a violation on this env (None: the spec's text)."""
        return None

    def report(self, env: StateEnv) -> tuple[dict[str, Any], str | None]:
        """(values, explain) for a violation on env; a part that raises is left out ({} or
        None). Subclasses that share work between the two override this."""
        try:
            values = self.values(env)
        except Exception:
            values = {}
        try:
            specific = self.explain(env)
        except Exception:
            specific = None
        return values, specific

    # ----- repair -----------------------------------------------------------------------
    def repair(self, action: SemanticAction, state: LabState, registry: Registry | None = None,
               env: StateEnv | None = None, key: ActionKey | None = None) -> Repair | None:
        """A repaired action that satisfies this monitor, and what changed, or None. `env`:
        the caller's env over (state, action), whose resolved roles the search reuses; `key`:
        the action's key (`keys.action_key`), if the caller has it."""
        if not self.REPAIR_FIELDS:
            return None
        return repair_action(self, action, state, registry, env, key)

    def repair_plan(self, key: ActionKey) -> RepairPlan:
        """The compiled repair of `meaning(*key)` (`shield.repair.RepairPlan`, cached)."""
        plan = self._repairs.get(key)
        if plan is None:
            plan = self._repairs[key] = RepairPlan.build(self, key)
        return plan

    @property
    def repairable(self) -> bool:
        read: set[str] = set()
        for tag in self.scope:
            read |= A.terms(self.meaning(tag))
        return any(f"action.{f}" in read for f in self.REPAIR_FIELDS)

    # ----- description ------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "spec_id": self.spec_id, "check": self.check_name,
            "constraint_type": self.constraint_type.value,
            "scope": sorted(t.value for t in self.scope), "severity": self.severity.value,
            "intervention": self.intervention.value, "predicate": to_text(self.expr),
            "substances": list(self.substances), "repairable": self.repairable,
            "params": self.params,
        }
