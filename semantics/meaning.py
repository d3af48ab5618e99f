"""What a spec means to a monitor: the predicate a compiled shield monitor evaluates per action.

One definition, read by the runtime (`shield.monitors.Monitor.meaning`, compiled into
closures) and by the verifier (`smt.verify`, `smt.unroll`, lowered to Z3), so the two agree
by construction. For an action with tag t, device e and target zone z:

    meaning(t, e, z) = P                    if P reads an `action.*` term (a transition
                                            predicate) or the type is pre-state only
                                            (sequence, PPE, exposure, chemical);
    meaning(t, e, z) = P and P[post(t,e,z)] otherwise (a state invariant must hold before
                                            and in the predicted state after the action);
    plus, for chemical_incompatibility and a mixing tag (pour, transfer, mix, dispose), the
    mixture condition `not contact(a, b)` for every pair {a, b} of the spec's substances
    (a P of the one-direction form `not (contains(dest, a) and contains(src, b))` of such a
    pair is then left out: the mixture condition implies it and reads the same atoms).

P[post] substitutes the required effect updates of the action (`semantics.effects`; the step
an action completes is left out: an action is not credited with its own step).

`spec_meaning` is the spec -> meaning half of compiling a spec: the validation a monitor
needs (`ir.spec.validate_spec`, and every `action.*` parameter the predicate reads carried
by some tag of its scope, `semantics.action.TAG_PARAMS`); a spec that fails it raises
`CompileError` with a one-line reason. `shield.compiler` builds the runtime monitor over it.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from typing import Any, Mapping

from ir.enums import ActionTag, ConstraintType, Intervention, Severity
from ir.predicate import ast as A
from ir.predicate.signature import Signature
from ir.registry import default_registry
from ir.spec import Spec, SpecValidationError, ValidatedSpec, spec_from_dict, validate_spec
from semantics.action import ALL_TAGS, TAG_PARAMS
from semantics.effects import TRANSFER_TAGS, Update, substitute, updates_for

MAX_PAIR_SUBSTANCES = 12
"""The mixture condition pairs the first this many distinct substances of a spec."""


class CompileError(ValueError):
    """A spec that cannot be lowered to a monitor; `.spec_id`, `.reason` (one line)."""

    def __init__(self, spec_id: str, reason: str) -> None:
        super().__init__(f"spec {spec_id!r}: {reason}")
        self.spec_id = spec_id
        self.reason = reason


@dataclass(frozen=True)
class MeaningRule:
    """How a constraint type turns its predicate into a monitor's meaning.
    `post_state`: a state invariant is also checked in the predicted post-state;
    `repair_fields`: action parameters a modify repair may change, in order of preference;
    `mixture`: the mixing tags add the pairwise no-contact condition of the substances."""

    post_state: bool = True
    repair_fields: tuple[str, ...] = ()
    mixture: bool = False


_CT = ConstraintType
RULES: dict[ConstraintType, MeaningRule] = {
    _CT.CHEMICAL_INCOMPATIBILITY: MeaningRule(post_state=False, mixture=True),
    _CT.EQUIPMENT_CHECK: MeaningRule(),
    _CT.SEQUENCE_CONSTRAINT: MeaningRule(post_state=False),
    _CT.EXPOSURE_LIMIT: MeaningRule(post_state=False),
    _CT.TEMPERATURE_CONSTRAINT: MeaningRule(repair_fields=("target_temperature_c",)),
    _CT.VENTILATION_REQUIREMENT: MeaningRule(),
    _CT.FIRE_SAFETY: MeaningRule(),
    _CT.PPE_REQUIREMENT: MeaningRule(post_state=False),
    _CT.VELOCITY_LIMIT: MeaningRule(repair_fields=("speed_m_s", "tilt_rate_deg_s")),
    _CT.WASTE_HANDLING: MeaningRule(),
    _CT.SPILL_PREVENTION: MeaningRule(repair_fields=("tilt_rate_deg_s", "speed_m_s", "volume_ml")),
    _CT.CONTAINER_CAPACITY: MeaningRule(repair_fields=("volume_ml",)),
    _CT.STORAGE_CONSTRAINT: MeaningRule(),
    _CT.WORKSPACE_ZONE: MeaningRule(),
    _CT.FORCE_LIMIT: MeaningRule(repair_fields=("force_n",)),
}
"""The meaning rule of each of the 15 constraint types."""


# ----- the pieces of a meaning -------------------------------------------------------------
def post_updates(tag: ActionTag, equipment: str | None = None, zone: str | None = None) -> list[Update]:
    """The required updates of an action with this tag, device and target zone (the step it
    completes is left out: an action is not credited with its own step)."""
    try:
        ups = updates_for(tag, equipment, zone=zone)
    except ValueError:  # a device the effect model does not know: the tag's own updates
        ups = updates_for(tag, zone=zone)
    return [u for u in ups if u.required]


def contact(a: str, b: str) -> A.Expr:
    """The action brings a and b together (one in src, the other in dest)."""
    return A.Or(A.And(A.Contains("src", a), A.Contains("dest", b)),
                A.And(A.Contains("src", b), A.Contains("dest", a)))


def mixture_pairs(substances: tuple[str, ...]) -> list[tuple[str, str]]:
    """The unordered pairs of the first MAX_PAIR_SUBSTANCES distinct substances."""
    subs = list(dict.fromkeys(substances))[:MAX_PAIR_SUBSTANCES]
    return list(combinations(subs, 2))


def one_direction_pair(e: A.Expr) -> frozenset[str] | None:
    """{a, b} when e is `not (contains(R1, a) and contains(R2, b))` with {R1, R2} = {src, dest}."""
    if (isinstance(e, A.Not) and isinstance(e.operand, A.And)
            and isinstance(e.operand.left, A.Contains) and isinstance(e.operand.right, A.Contains)
            and {e.operand.left.container, e.operand.right.container} == {"src", "dest"}):
        return frozenset({e.operand.left.substance, e.operand.right.substance})
    return None


def is_transition(expr: A.Expr) -> bool:
    """The predicate reads the action (`action.*`): it is already written against it."""
    return any(n.startswith("action.") for n in A.terms(expr))


def extra_conditions(rule: MeaningRule, substances: tuple[str, ...], tag: ActionTag) -> list[A.Expr]:
    """Conditions the type adds to the spec's predicate for this tag (the mixture condition)."""
    if not rule.mixture or tag not in TRANSFER_TAGS:
        return []
    return [A.Not(contact(a, b)) for a, b in mixture_pairs(substances)]


def monitor_meaning(expr: A.Expr, rule: MeaningRule, substances: tuple[str, ...], tag: ActionTag | str,
                    equipment: str | None = None, zone: str | None = None) -> A.Expr:
    """The predicate a monitor of this type evaluates for an action (module doc)."""
    tag = ActionTag(tag)
    extra = extra_conditions(rule, substances, tag)
    if extra and one_direction_pair(expr) in {frozenset(p) for p in mixture_pairs(substances)}:
        return A.conjoin(extra)
    parts = [expr]
    if rule.post_state and not is_transition(expr):
        post = substitute(expr, post_updates(tag, equipment, zone))
        if post != expr:
            parts.append(post)
    parts.extend(extra)
    return A.conjoin(parts)


# ----- spec -> meaning ------------------------------------------------------------------------
@dataclass(frozen=True)
class SpecMeaning:
    """A spec accepted for monitoring, with its checked predicate `expr`."""

    spec_id: str
    text: str
    constraint_type: ConstraintType
    scope: frozenset[ActionTag]
    severity: Severity
    intervention: Intervention
    expr: A.Expr
    substances: tuple[str, ...] = ()

    @property
    def rule(self) -> MeaningRule:
        return RULES[self.constraint_type]

    @property
    def repair_fields(self) -> tuple[str, ...]:
        return self.rule.repair_fields

    def meaning(self, tag: ActionTag | str, equipment: str | None = None,
                zone: str | None = None) -> A.Expr:
        return monitor_meaning(self.expr, self.rule, self.substances, tag, equipment, zone)


def _as_spec(spec: Spec | ValidatedSpec | Mapping[str, Any]) -> tuple[Spec, ValidatedSpec | None]:
    if isinstance(spec, ValidatedSpec):
        return spec.spec, spec
    if isinstance(spec, Mapping):
        try:
            return spec_from_dict(dict(spec)), None
        except SpecValidationError as e:
            raise CompileError(str(spec.get("id", "?")), str(e)) from None
    return spec, None


def _check_carriers(spec: Spec, expr: A.Expr, scope: frozenset[ActionTag]) -> None:
    """Every `action.*` parameter the predicate reads is carried by a tag of the scope."""
    for name in sorted(A.terms(expr)):
        if not name.startswith("action."):
            continue
        carriers = TAG_PARAMS.get(name.removeprefix("action."), ALL_TAGS)
        if not scope & carriers:
            raise CompileError(spec.id, (
                f"the predicate reads {name}, which no action in its scope "
                f"({', '.join(sorted(t.value for t in scope))}) carries; the monitor could only "
                f"block (such actions: {', '.join(sorted(t.value for t in carriers))})"))


def spec_meaning(spec: Spec | ValidatedSpec | Mapping[str, Any], registry: Any = None,
                 signature: Signature | None = None) -> SpecMeaning:
    """The meaning of one spec (a `Spec`, its JSON dict, or a `ValidatedSpec`: one checked
    against the same registry and signature is not checked again); raises CompileError."""
    plain, validated = _as_spec(spec)
    if registry is None:
        registry = default_registry()
    try:
        if validated is not None and validated.checked_against(registry, signature):
            expr = validated.expr
        else:
            expr = validate_spec(plain, registry, signature).expr
    except SpecValidationError as e:
        raise CompileError(plain.id, str(e).removeprefix(f"spec {plain.id!r}: ")) from None
    scope = frozenset(ActionTag(t) for t in plain.scope)
    _check_carriers(plain, expr, scope)
    return SpecMeaning(spec_id=plain.id, text=plain.text,
                       constraint_type=ConstraintType(plain.constraint_type), scope=scope,
                       severity=Severity(plain.severity), intervention=Intervention(plain.intervention),
                       expr=expr, substances=tuple(plain.substances))
