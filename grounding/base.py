"""The grounder interface: `ground(text) -> Spec`, and a batch variant with a progress bar.

A grounder may also abstain: `ground` raises `Abstention` (a ValueError whose message is the
reason, such as "not expressible: needs a term for <concept>"), `ground_result` returns a
`GroundingResult` with no spec and `abstained` set. `as_result` reads a Spec, a result (and
any object or dict with `spec` / `reason`) for evaluators; an abstention is counted and
reported, never scored as a wrong spec.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Protocol, Sequence, runtime_checkable

from tqdm import tqdm

from ir.spec import Spec

MAX_RULE_CHARS = 4000


def rule_id(text: str) -> str:
    """A stable id for a rule text: `rule-` + 12 hex digits of its SHA-1."""
    return "rule-" + hashlib.sha1(text.encode("utf-8")).hexdigest()[:12]


def check_text(text: str) -> str:
    """The rule text, stripped; ValueError when empty or too long."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError("rule text is empty")
    if len(text) > MAX_RULE_CHARS:
        raise ValueError(f"rule text is {len(text)} characters, over the {MAX_RULE_CHARS}-character limit")
    return " ".join(text.split())


class Abstention(ValueError):
    """The grounder declines a rule: its message is the reason, e.g. "not expressible: needs a
    term for local exhaust ventilation". A ValueError, so callers that treat a rule the grounder
    cannot read as a failure keep working."""


@dataclass(frozen=True)
class GroundingResult:
    """One rule's outcome: a spec, or no spec with the reason (`abstained` when the grounder
    declined on purpose, e.g. a concept the lab does not declare; else it failed)."""

    spec: Spec | None
    reason: str | None = None
    abstained: bool = False

    def to_dict(self) -> dict:
        """The JSON record `labguard ground` writes: the spec, or {"spec": null, "reason": ...}."""
        if self.spec is not None:
            return self.spec.model_dump(mode="json", exclude_none=True)
        return {"spec": None, "reason": self.reason, "abstained": self.abstained}


def as_result(result: object) -> tuple[Spec | None, str | None]:
    """(spec, None) for an answer, (None, reason) for an abstention; TypeError otherwise.

    Accepts a Spec, a `GroundingResult`, an object with `spec` (Spec or None) and `reason`, or
    a dict of that shape; an abstention must carry a non-empty reason. A result that says it
    failed (`abstained` False, no spec) is no abstention: TypeError, so it scores as invalid."""
    if isinstance(result, Spec):
        return result, None
    if isinstance(result, dict):
        spec, reason = result.get("spec"), result.get("reason")
        if isinstance(spec, dict):
            spec = Spec.model_validate(spec)
    elif hasattr(result, "spec"):
        spec, reason = getattr(result, "spec"), getattr(result, "reason", None)
    else:
        raise TypeError(f"a grounder returned {type(result).__name__}, not a Spec or an abstention")
    if spec is not None:
        if not isinstance(spec, Spec):
            raise TypeError(f"a grounder result's spec is {type(spec).__name__}, not a Spec")
        return spec, None
    if getattr(result, "abstained", True) is False or (isinstance(result, dict) and result.get("abstained") is False):
        raise TypeError(f"the grounder failed on this rule: {reason}")
    if not isinstance(reason, str) or not reason.strip():
        raise TypeError("an abstention (spec None) must give its reason")
    return None, reason


@runtime_checkable
class Grounder(Protocol):
    name: str

    def ground(self, text: str, id: str | None = None) -> Spec: ...

    def ground_batch(self, texts: Sequence[str], ids: Sequence[str] | None = None,
                     progress: bool = False) -> list[Spec]: ...


class BaseGrounder:
    """Shared batch loop; subclasses implement `ground` (and may override `ground_batch`)."""

    name = "base"

    def ground(self, text: str, id: str | None = None) -> Spec:  # pragma: no cover - abstract
        raise NotImplementedError

    def ground_batch(self, texts: Sequence[str], ids: Sequence[str] | None = None,
                     progress: bool = False) -> list[Spec]:
        ids = list(ids) if ids is not None else [None] * len(texts)  # type: ignore[list-item]
        it = tqdm(list(zip(texts, ids)), desc=f"ground[{self.name}]", disable=not progress, unit="rule")
        return [self.ground(t, i) for t, i in it]

    def ground_result(self, text: str, id: str | None = None) -> GroundingResult:
        """`ground` as a result: an `Abstention` becomes spec None with its reason."""
        try:
            return GroundingResult(self.ground(text, id))
        except Abstention as e:
            return GroundingResult(None, str(e), abstained=True)

    def ground_results(self, texts: Sequence[str], ids: Sequence[str] | None = None) -> list[GroundingResult]:
        """One result per rule; a rule that fails (ValueError) is a result with the reason,
        never an exception that loses the others."""
        out: list[GroundingResult] = []
        for k, t in enumerate(texts):
            try:
                out.append(self.ground_result(t, ids[k] if ids else None))
            except ValueError as e:
                out.append(GroundingResult(None, f"error: {e}"))
        return out
