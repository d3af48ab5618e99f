"""compile(spec) -> Monitor: the runtime monitor of a spec, built over its meaning.

A spec is compiled whole or rejected with the reason (`CompileError`), never half-compiled:
`semantics.meaning.spec_meaning` validates it (registry-resolved substances, a type-checked
predicate over the lab's signature that fits the constraint type, every `action.*`
parameter it reads carried by a tag of its scope); here the check class of its type is
instantiated, whose meaning must compile into a closure for every tag of its scope.
Parameters recorded for display (`Monitor.params`): the numeric thresholds of comparisons
with a literal, the names of the resolved substances, and whether a modify spec has a repair.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable

from ir.enums import Intervention
from ir.predicate import ast as A
from ir.predicate.signature import Signature
from ir.registry import default_registry
from semantics.meaning import CompileError, spec_meaning
from shield.monitors import CHECKS
from shield.monitors.base import Monitor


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


def _names(substances: Iterable[str], registry: Any) -> dict[str, str]:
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


def compile_spec(spec: Any, registry: Any = None, signature: Signature | None = None) -> Monitor:
    """The monitor of one spec (a `Spec`, its JSON dict, or a `ValidatedSpec`: one checked
    against the same registry and signature is not checked again); raises CompileError."""
    if registry is None:
        registry = default_registry()
    sm = spec_meaning(spec, registry, signature)
    cls = CHECKS.get(sm.constraint_type)
    if cls is None:  # pragma: no cover - CHECKS covers every type (tested)
        raise CompileError(sm.spec_id, f"no check class for {sm.constraint_type.value}")
    params: dict[str, Any] = {"thresholds": _thresholds(sm.expr),
                              "substances": _names(sm.substances, registry)}
    try:
        mon = cls(spec_id=sm.spec_id, text=sm.text, scope=sm.scope, severity=sm.severity,
                  intervention=sm.intervention, expr=sm.expr, substances=sm.substances,
                  params=params)
    except (TypeError, ValueError, RecursionError) as e:
        raise CompileError(sm.spec_id, f"cannot compile the predicate: {e}") from None
    if sm.intervention == Intervention.MODIFY:
        params["repair"] = (list(cls.REPAIR_FIELDS) if mon.repairable else
                            "none: this check has no repair for this predicate; violations block")
    return mon


def compile_specs(specs: Iterable[Any], registry: Any = None, signature: Signature | None = None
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
