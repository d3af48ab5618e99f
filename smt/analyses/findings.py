"""What `verify_specs` reports: conflicts (exit 1), warnings, proofs, undecided queries."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..plan import PlanReport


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
class VerifyWarning:
    """A finding that does not stop any action (redundant spec, vacuous log monitor, a spec
    the shield compiler rejects)."""

    kind: str  # redundant | vacuous_log | not_compiled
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
    warnings: list[VerifyWarning] = field(default_factory=list)
    proven: list[str] = field(default_factory=list)
    unknown: list[str] = field(default_factory=list)
    tags: dict[str, dict[str, Any]] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)
    n_queries: int = 0
    plan: PlanReport | None = None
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
