"""The monitor set as the analyses see it: each spec's predicate and, per tag of its scope, the
meaning its compiled shield monitor evaluates, lowered to Z3 once (identical formulas share
one `Lowered`, so an analysis can tell duplicates by identity)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

from ir.predicate import ast as A
from ir.predicate import parse
from semantics.meaning import CompileError, spec_meaning

from ..frame import Frame
from ..lower import Lowered, lower_parts
from .findings import VerifyWarning


@dataclass
class MonitorItem:
    """One spec: id, scope tags, intervention, predicate, and its lowered forms."""

    id: str
    scope: tuple[str, ...]
    intervention: str
    expr: A.Expr
    low: Lowered  # the spec's own predicate
    by_tag: dict[str, Lowered] = field(default_factory=dict)  # the monitor's meaning per tag
    repair_fields: tuple[str, ...] | None = None  # action.* terms its repair may change

    def at(self, tag: str) -> Lowered:
        return self.by_tag.get(tag, self.low)

    @property
    def enforcing(self) -> bool:
        """A `block` or `modify` monitor (a `log` monitor never stops an action)."""
        return self.intervention != "log"


def _value(x: Any) -> str:
    return str(getattr(x, "value", x))


class _Lowering:
    """Lowers predicates over one frame, each distinct formula once."""

    def __init__(self, frame: Frame) -> None:
        self.frame = frame
        self.memo: dict[A.Expr, Lowered] = {}

    def __call__(self, expr: A.Expr) -> Lowered:
        low = self.memo.get(expr)
        if low is None:
            low = self.memo[expr] = lower_parts(expr, self.frame)
        return low


def build_items(specs: Sequence[Any], frame: Frame, semantics: str,
                warnings: list[VerifyWarning]) -> list[MonitorItem]:
    """`specs` (`Spec` or `ValidatedSpec`) as items; `semantics="monitor"` adds the per-tag
    monitor meanings. A predicate that does not parse or lower raises ValueError naming the spec."""
    lowering = _Lowering(frame)
    out = []
    for s in specs:
        spec = getattr(s, "spec", s)
        expr = getattr(s, "expr", None)
        if expr is None:
            try:
                expr = parse(spec.predicate, frame.signature)
            except ValueError as e:
                raise ValueError(f"spec {spec.id!r}: predicate: {e}") from None
        try:
            low = lowering(expr)
        except ValueError as e:
            raise ValueError(f"spec {spec.id!r}: {e}") from None
        item = MonitorItem(spec.id, tuple(_value(t) for t in spec.scope), _value(spec.intervention),
                           expr, low)
        if semantics == "monitor":
            _monitor_meanings(item, s, lowering, warnings)
        out.append(item)
    return out


def _monitor_meanings(item: MonitorItem, spec: Any, lowering: _Lowering,
                      warnings: list[VerifyWarning]) -> None:
    """Per tag, lower what the shield's monitor evaluates (`semantics.meaning`: the predicate,
    its post-state form for state invariants, the type's extra conditions). A spec rejected
    for monitoring keeps its bare predicate, with a warning. `spec`: a `Spec`, or a
    `ValidatedSpec` (then not validated a second time)."""
    frame = lowering.frame
    try:
        mon = spec_meaning(spec, frame.vocab.registry, frame.signature)
    except CompileError as e:
        warnings.append(VerifyWarning("not_compiled", item.id, f"the shield compiler rejects it "
                                      f"({e.reason}); checked on its bare predicate"))
        return
    item.repair_fields = tuple(f"action.{f}" for f in mon.repair_fields)
    for tag in item.scope:
        item.by_tag[tag] = lowering(mon.meaning(tag))
