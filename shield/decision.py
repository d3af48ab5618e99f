"""What `Shield.filter` returns: the verdict, the action to run, and every violation."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ir.enums import Intervention, Severity, Verdict
from shield.action import SemanticAction

VIOLATED = "violated"          # the monitor's meaning is false
MISSING = "missing_term"       # a term it needs is absent (blocks)
ERROR = "error"                # evaluation error or a monitor that raised (blocks)
UNREPAIRABLE = "unrepairable"  # a modify monitor found no repair (blocks)
INVALID = "invalid_action"     # NaN/inf, unknown container id, ... (blocks before monitors)
MOTION = "motion"              # the motion filter raised or could not run (blocks)


@dataclass(frozen=True, slots=True)
class Violation:
    """One monitor that did not allow the action. `values`: the terms it read, as they were
    (`"<missing>"` for absent ones); `repair`: {field: [proposed, repaired]} when repaired."""

    spec_id: str
    check: str
    constraint_type: str
    severity: Severity
    intervention: Intervention
    kind: str
    message: str
    values: dict[str, Any] = field(default_factory=dict)
    repair: dict[str, list[float]] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"spec_id": self.spec_id, "check": self.check, "constraint_type": self.constraint_type,
                "severity": self.severity.value, "intervention": self.intervention.value,
                "kind": self.kind, "message": self.message, "values": self.values,
                "repair": self.repair}


@dataclass(slots=True)
class Decision:
    """`action` is what to execute: the proposal (pass), the repaired one (modify) or None
    (block). `command` is the low-level command after the motion filter (None when none was
    given); on block `brake` is True and `command` the motion filter's brake, if it has one.
    `audited`: None without an audit log, True once the record is written, False when the
    write failed (the shield then blocks by default: an unaudited pass is not a pass).
    (Not frozen: built on every control step, and a frozen dataclass's __init__ is several
    times slower; treat it as read-only.)"""

    verdict: Verdict
    action: SemanticAction | None
    proposed: SemanticAction | None
    violations: tuple[Violation, ...]
    reason: str
    elapsed_s: float
    monitors_checked: int
    command: tuple[float, ...] | None = None
    brake: bool = False
    motion_status: str | None = None
    audited: bool | None = None  # None: no audit log; False: the record could not be written

    @property
    def allowed(self) -> bool:
        return self.verdict != Verdict.BLOCK

    def to_dict(self) -> dict[str, Any]:
        return {
            "verdict": self.verdict.value,
            "action": self.action.to_dict() if self.action is not None else None,
            "proposed": self.proposed.to_dict() if self.proposed is not None else None,
            "violations": [v.to_dict() for v in self.violations],
            "reason": self.reason,
            "elapsed_us": round(self.elapsed_s * 1e6, 3),
            "monitors_checked": self.monitors_checked,
            "command": list(self.command) if self.command is not None else None,
            "brake": self.brake,
            "motion_status": self.motion_status,
            **({} if self.audited is None else {"audited": self.audited}),
        }
