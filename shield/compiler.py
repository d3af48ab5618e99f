"""compile(spec) -> Monitor: pick the check class of the spec's type, fill its parameters.

A spec is compiled whole or rejected with the reason (`CompileError`), never half-compiled:
- it must pass `ir.spec.validate_spec` (registry-resolved substances, a type-checked
  predicate over the lab's signature, a predicate that fits the constraint type);
- the action parameters it reads (`action.volume_ml`, ...) must be carried by at least one
  tag of its scope (`TAG_PARAMS`), else the monitor could only ever block;
- its meaning must compile into a closure for every tag of its scope.
Parameters recorded for display (`Monitor.params`): the numeric thresholds of comparisons
with a literal, the names of the resolved substances, and whether a modify spec has a repair.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

from ir.enums import ActionTag, ConstraintType, Intervention
from ir.predicate import ast as A
from ir.predicate.signature import Signature
from ir.registry import Registry, default_registry
from ir import spec as ir_spec
from ir.spec import Spec, SpecValidationError, ValidatedSpec, spec_from_dict
from shield.monitors import CHECKS
from shield.monitors.base import Monitor

_ALL = frozenset(ActionTag)
_MIXING = frozenset({ActionTag.POUR, ActionTag.TRANSFER, ActionTag.MIX, ActionTag.DISPOSE})
TAG_PARAMS: dict[str, frozenset[ActionTag]] = {
    "volume_ml": _MIXING | {ActionTag.CLEAN, ActionTag.WEIGH},
    "tilt_rate_deg_s": _MIXING,
    "target_temperature_c": frozenset({ActionTag.HEAT, ActionTag.STIR, ActionTag.MIX}),
    "speed_m_s": _ALL,
    "force_n": _ALL,
    "tilt_deg": _MIXING | {ActionTag.TRANSPORT, ActionTag.SHAKE, ActionTag.CLEAN, ActionTag.PLACE},
    "drop_height_m": frozenset({ActionTag.PLACE}),
}
"""Which tags can carry each action parameter."""


class CompileError(ValueError):
    """A spec that cannot be lowered to a monitor; `.spec_id`, `.reason` (one line)."""

    def __init__(self, spec_id: str, reason: str) -> None:
        super().__init__(f"spec {spec_id!r}: {reason}")
        self.spec_id = spec_id
        self.reason = reason


class RejectedSpecsError(ValueError):
    """Specs that did not compile, raised by a strict `Shield.from_specs`: a shield built
    without them would silently not enforce them. `.rejected`: every CompileError."""

    def __init__(self, rejected: Iterable[CompileError]) -> None:
        self.rejected = list(rejected)
        listing = "; ".join(f"{e.spec_id}: {e.reason}" for e in self.rejected)
        super().__init__(f"{len(self.rejected)} spec(s) rejected and so not enforceable "
                         f"(strict=False builds the shield without them): {listing}")


@dataclass
class CompileReport:
    monitors: list[Monitor] = field(default_factory=list)
    rejected: list[CompileError] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        by_type: dict[str, int] = {}
        by_check: dict[str, int] = {}
        for m in self.monitors:
            by_type[m.constraint_type.value] = by_type.get(m.constraint_type.value, 0) + 1
            by_check[m.check_name] = by_check.get(m.check_name, 0) + 1
        return {"compiled": len(self.monitors), "rejected": len(self.rejected),
                "by_type": dict(sorted(by_type.items())), "by_check": dict(sorted(by_check.items())),
                "rejections": [{"spec_id": e.spec_id, "reason": e.reason} for e in self.rejected]}


def _thresholds(expr: A.Expr) -> dict[str, float | str | bool]:
    out: dict[str, float | str | bool] = {}
    for n in A.walk(expr):
        if isinstance(n, A.Compare):
            if isinstance(n.left, A.Term) and isinstance(n.right, (A.Num, A.Str, A.BoolLit)):
                out[f"{n.left.name} {n.op}"] = n.right.value
            elif isinstance(n.right, A.Term) and isinstance(n.left, (A.Num, A.Str, A.BoolLit)):
                out[f"{n.left.value} {n.op}"] = n.right.name  # type: ignore[assignment]
        elif isinstance(n, A.AirPpm):
            out.setdefault(f"air_ppm('{n.substance}')", "read")
    return out


def _names(substances: Iterable[str], registry: Registry) -> dict[str, str]:
    out = {}
    for s in substances:
        if s.startswith("class:"):
            out[s] = s
            continue
        try:
            out[s] = registry.get(s).name
        except Exception:
            out[s] = s
    return out


def compile_spec(spec: Any, registry: Registry | None = None, signature: Signature | None = None) -> Monitor:
    """The monitor of one spec (a `Spec`, its JSON dict, or a `ValidatedSpec`: one checked
    against the same registry and signature is not checked again); raises CompileError."""
    spec, validated = _as_spec(spec)
    if registry is None:
        registry = default_registry()
    expr = _checked_expr(spec, validated, registry, signature)
    cls = CHECKS.get(ConstraintType(spec.constraint_type))
    if cls is None:  # pragma: no cover - CHECKS covers every type (tested)
        raise CompileError(spec.id, f"no check class for {spec.constraint_type}")
    scope = frozenset(ActionTag(t) for t in spec.scope)
    _check_carried(spec.id, expr, scope)
    params: dict[str, Any] = {"thresholds": _thresholds(expr),
                              "substances": _names(spec.substances, registry)}
    try:
        mon = cls(spec_id=spec.id, text=spec.text, scope=scope, severity=spec.severity,
                  intervention=spec.intervention, expr=expr, substances=tuple(spec.substances),
                  params=params)
    except (TypeError, ValueError, RecursionError) as e:
        raise CompileError(spec.id, f"cannot compile the predicate: {e}") from None
    if spec.intervention == Intervention.MODIFY:
        params["repair"] = (list(cls.REPAIR_FIELDS) if mon.repairable else
                            "none: this check has no repair for this predicate; violations block")
    return mon


def _as_spec(spec: Any) -> tuple[Spec, ValidatedSpec | None]:
    """(the Spec, the ValidatedSpec it came in, if any); a JSON dict is read into a Spec."""
    validated: ValidatedSpec | None = None
    if isinstance(spec, ValidatedSpec):
        validated, spec = spec, spec.spec
    if isinstance(spec, Mapping):
        try:
            spec = spec_from_dict(dict(spec))
        except SpecValidationError as e:
            raise CompileError(str(spec.get("id", "?")), str(e)) from None
    return spec, validated


def _checked_expr(spec: Spec, validated: ValidatedSpec | None, registry: Registry,
                  signature: Signature | None) -> A.Expr:
    """The spec's checked predicate (`validate_spec`, unless already validated alike)."""
    try:
        if validated is not None and validated.checked_against(registry, signature):
            return validated.expr
        return ir_spec.validate_spec(spec, registry, signature).expr  # looked up per call (tests count it)
    except SpecValidationError as e:
        raise CompileError(spec.id, str(e).removeprefix(f"spec {spec.id!r}: ")) from None


def _check_carried(spec_id: str, expr: A.Expr, scope: frozenset[ActionTag]) -> None:
    """Every action parameter the predicate reads is carried by some tag of its scope."""
    for name in sorted(A.terms(expr)):
        if not name.startswith("action."):
            continue
        carriers = TAG_PARAMS.get(name.removeprefix("action."), _ALL)
        if not scope & carriers:
            raise CompileError(spec_id, (
                f"the predicate reads {name}, which no action in its scope "
                f"({', '.join(sorted(t.value for t in scope))}) carries; the monitor could only "
                f"block (such actions: {', '.join(sorted(t.value for t in carriers))})"))


def compile_specs(specs: Iterable[Any], registry: Registry | None = None, signature: Signature | None = None
                  ) -> CompileReport:
    """Compile all; rejected specs are listed with their reasons, the rest compiled."""
    if registry is None:
        registry = default_registry()
    report = CompileReport()
    for s in specs:
        try:
            report.monitors.append(compile_spec(s, registry, signature))
        except CompileError as e:
            report.rejected.append(e)
    return report


# `compile` is the name the issue uses; it shadows the builtin only inside this module's API.
compile = compile_spec  # noqa: A001
