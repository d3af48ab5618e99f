"""What `Shield.filter` returns: the verdict, the action to run, and every violation."""

from __future__ import annotations

from typing import Any, Callable

from ir.enums import Intervention, Severity, Verdict
from semantics.action import SemanticAction

VIOLATED = "violated"          # the monitor's meaning is false
MISSING = "missing_term"       # a term it needs is absent (blocks)
ERROR = "error"                # evaluation error or a monitor that raised (blocks)
UNREPAIRABLE = "unrepairable"  # a modify monitor found no repair (blocks)
INVALID = "invalid_action"     # NaN/inf, unknown container id, ... (blocks before monitors)
MOTION = "motion"              # the motion filter raised or could not run (blocks)


Render = Callable[[], "tuple[str, dict[str, Any]]"]
"""Builds a violation's (message, values) when they are first read."""

_new = object.__new__
_VFIELDS = ("spec_id", "check", "constraint_type", "severity", "intervention", "kind", "message",
            "values", "repair")


class Violation:
    """One monitor that did not allow the action. `values`: the terms it read, as they were
    (`"<missing>"` for absent ones); `repair`: {field: [proposed, repaired]} when repaired.

    `message` and `values` may be given as a `render` callable instead: they are then built
    on first read (`shield.Shield` does so: a block or modify costs no formatting until the
    decision is logged, audited or read). Read-only by convention (slots, no frozen check:
    built on every intervention)."""

    __slots__ = ("spec_id", "check", "constraint_type", "severity", "intervention", "kind",
                 "_message", "_values", "repair", "_render")
    _values: dict[str, Any] | None  # None only while `_render` is set (`deferred`)

    def __init__(self, spec_id: str, check: str, constraint_type: str, severity: Severity,
                 intervention: Intervention, kind: str, message: str = "",
                 values: dict[str, Any] | None = None, repair: dict[str, list[float]] | None = None,
                 *, render: Render | None = None) -> None:
        self.spec_id = spec_id
        self.check = check
        self.constraint_type = constraint_type
        self.severity = severity
        self.intervention = intervention
        self.kind = kind
        self._message = message
        self._values = {} if values is None else values
        self.repair = repair
        self._render = render

    def _realise(self) -> None:
        r, self._render = self._render, None
        try:
            self._message, self._values = r()  # type: ignore[misc]
        except Exception as e:  # a report must not turn into a crash; the verdict stands
            self._message = (f"{self.spec_id}: {self.kind} ({self.check}); the message could not "
                             f"be rendered ({type(e).__name__}: {e})")
            self._values = {}

    @property
    def message(self) -> str:
        if self._render is not None:
            self._realise()
        return self._message

    @property
    def values(self) -> dict[str, Any]:
        if self._render is not None:
            self._realise()
        if self._values is None:
            self._values = {}
        return self._values

    def __getstate__(self) -> dict[str, Any]:  # pickled rendered (a render closure is not)
        return {f: getattr(self, f) for f in _VFIELDS}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state)  # type: ignore[misc]

    @classmethod
    def deferred(cls, spec_id: str, check: str, constraint_type: str, severity: Severity,
                 intervention: Intervention, kind: str, render: Render) -> "Violation":
        """A violation whose message and values `render` builds on first read: the
        constructor the Shield uses on every block or modify, without `__init__`'s keyword
        handling (one per violated monitor: 100 of them on a 1000-spec modify)."""
        v = _new(cls)
        v.spec_id, v.check, v.constraint_type, v.severity = spec_id, check, constraint_type, severity
        v.intervention, v.kind, v._message, v._values = intervention, kind, "", None
        v.repair, v._render = None, render
        return v

    def with_repair(self, repair: dict[str, list[float]] | None) -> "Violation":
        """A copy with `repair` set (still rendered on demand)."""
        out = Violation(self.spec_id, self.check, self.constraint_type, self.severity,
                        self.intervention, self.kind, self._message, self._values, repair,
                        render=self._render)
        return out

    def _key(self) -> tuple[Any, ...]:
        return tuple(getattr(self, f) for f in _VFIELDS)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return self._key() == other._key()  # type: ignore[attr-defined]

    __hash__ = None  # type: ignore[assignment]  # values is a dict, as before

    def __repr__(self) -> str:
        return "Violation(" + ", ".join(f"{f}={getattr(self, f)!r}" for f in _VFIELDS) + ")"

    def to_dict(self) -> dict[str, Any]:
        return {"spec_id": self.spec_id, "check": self.check, "constraint_type": self.constraint_type,
                "severity": self.severity.value, "intervention": self.intervention.value,
                "kind": self.kind, "message": self.message, "values": self.values,
                "repair": self.repair}


_DFIELDS = ("verdict", "action", "proposed", "violations", "reason", "elapsed_s", "monitors_checked",
            "command", "brake", "motion_status", "audited")


class Decision:
    """`action` is what to execute: the proposal (pass), the repaired one (modify) or None
    (block). `command` is the low-level command after the motion filter (None when none was
    given); on block `brake` is True and `command` the motion filter's brake, if it has one.
    `audited`: None without an audit log, True once the record is written, False when the
    write failed (the shield then blocks by default: an unaudited pass is not a pass).
    `reason` may be given as a zero-argument callable: it is built on first read.
    (Not frozen: built on every control step; treat it as read-only, `replace` copies.)"""

    __slots__ = ("verdict", "action", "proposed", "violations", "_reason", "elapsed_s",
                 "monitors_checked", "command", "brake", "motion_status", "audited")

    def __init__(self, verdict: Verdict, action: SemanticAction | None, proposed: SemanticAction | None,
                 violations: tuple[Violation, ...], reason: "str | Callable[[], str]", elapsed_s: float,
                 monitors_checked: int, command: tuple[float, ...] | None = None, brake: bool = False,
                 motion_status: str | None = None, audited: bool | None = None) -> None:
        self.verdict = verdict
        self.action = action
        self.proposed = proposed
        self.violations = violations
        self._reason = reason
        self.elapsed_s = elapsed_s
        self.monitors_checked = monitors_checked
        self.command = command
        self.brake = brake
        self.motion_status = motion_status
        self.audited = audited  # None: no audit log; False: the record could not be written

    @property
    def reason(self) -> str:
        r = self._reason
        if not isinstance(r, str):
            try:
                r = str(r())  # type: ignore[operator]
            except Exception as e:  # the verdict stands; say that the text failed
                r = f"{self.verdict.value} (the reason could not be rendered: {type(e).__name__}: {e})"
            self._reason = r
        return r  # type: ignore[return-value]

    @reason.setter
    def reason(self, value: "str | Callable[[], str]") -> None:
        self._reason = value

    def __getstate__(self) -> dict[str, Any]:  # pickled rendered (a lazy reason is a closure)
        return {f: getattr(self, f) for f in _DFIELDS}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state)  # type: ignore[misc]

    def replace(self, **changes: Any) -> "Decision":
        """A copy with some fields changed (a lazy reason stays lazy unless replaced)."""
        kw = {f: getattr(self, "_reason" if f == "reason" else f) for f in _DFIELDS}
        kw.update(changes)
        return Decision(**kw)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return all(getattr(self, f) == getattr(other, f) for f in _DFIELDS)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return "Decision(" + ", ".join(f"{f}={getattr(self, f)!r}" for f in _DFIELDS) + ")"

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
