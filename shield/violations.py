"""The violations and reasons of a decision, built lazily: no text is formatted until a
decision is logged, audited or read (`shield.decision.Violation`'s `render`)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ir.enums import Intervention, Severity
from ir.predicate.errors import EvaluationError, MissingTermError
from shield.decision import ERROR, MISSING, VIOLATED, Violation
from semantics.env import StateEnv
from shield.monitors.base import Monitor

_I_BLOCK = Intervention.BLOCK
Failure = tuple[Monitor, str, "Exception | None"]
"""A monitor that did not allow the action: (monitor, kind, what it raised or None)."""


def violation(m: Monitor, kind: str, e: Exception | None, env: StateEnv,
              after_repair: bool = False) -> Violation:
    """The violation of monitor m on env; its message and values are rendered when first
    read (`render`), from this env."""
    check, ctype = m.label
    return Violation.deferred(m.spec_id, check, ctype, m.severity,
                              m.intervention if kind == VIOLATED else _I_BLOCK, kind,
                              lambda: render(m, kind, e, env, after_repair))


def render(m: Monitor, kind: str, e: Exception | None, env: StateEnv,
           after_repair: bool) -> tuple[str, dict[str, Any]]:
    """(message, values) of a violation of m on env."""
    values, specific = m.report(env)
    if kind == MISSING:
        assert isinstance(e, MissingTermError)
        msg = f"{m.spec_id}: {e} (a term the monitor needs is missing: blocked)"
        values["missing"] = e.term
    elif kind == ERROR:
        what = "evaluation error" if isinstance(e, EvaluationError) else f"monitor raised {type(e).__name__}"
        msg = f"{m.spec_id}: {what}: {e} (blocked)"
    else:
        msg = f"{m.spec_id} ({m.check_name}, {m.intervention.value}): {m.text}"
        if specific:
            msg = f"{specific} [{m.check_name}, {m.intervention.value}]"
            if m.spec_id not in specific:
                msg = f"{m.spec_id}: {msg}"
    if after_repair:
        msg = "after repair: " + msg
    return msg, values


def fault(spec_id: str, kind: str, message: str, m: Monitor | None = None) -> Violation:
    """A violation that blocks, from the shield itself (`m` None) or about monitor m."""
    return Violation(spec_id, m.check_name if m else "Shield",
                     m.constraint_type.value if m else "none",
                     m.severity if m else Severity.CRITICAL, Intervention.BLOCK, kind, message)


def summary(vs: list[Violation], prefix: str = "") -> Callable[[], str]:
    """The reason of a block: the first violation's message and how many more (built when
    first read)."""
    def text() -> str:
        head = prefix + vs[0].message
        return head if len(vs) == 1 else f"{head} (+{len(vs) - 1} more)"

    return text


def repaired(repairs: dict[str, list[float]]) -> Callable[[], str]:
    """The reason of a modify (built when first read)."""
    return lambda: "repaired " + ", ".join(f"{k} {a:g} -> {b:g}" for k, (a, b) in repairs.items())
