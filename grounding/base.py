"""The grounder interface: `ground(text) -> Spec`, and a batch variant with a progress bar.

A grounder may also abstain: return an `Abstention` (spec None, a `reason` such as
"not expressible: needs a term for <concept>") instead of a Spec. `as_result` reads either
form (and any object or dict with `spec` / `reason`) for evaluators; an abstention is
counted and reported, never scored as a wrong spec.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Protocol, Sequence, runtime_checkable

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


@dataclass(frozen=True)
class Abstention:
    """No spec for this rule, and why (JSON form: `{"id", "text", "spec": null, "reason"}`)."""

    id: str
    text: str
    reason: str
    spec: None = None
    abstained: bool = True

    def to_json(self) -> dict[str, object]:
        return {"id": self.id, "text": self.text, "spec": None, "reason": self.reason}


def as_result(result: object) -> tuple[Spec | None, str | None]:
    """(spec, None) for an answer, (None, reason) for an abstention; TypeError otherwise.

    Accepts a Spec, an `Abstention`, an object with `spec` (Spec or None) and `reason`, or a
    dict of that shape; an abstention must carry a non-empty reason."""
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
    if not isinstance(reason, str) or not reason.strip():
        raise TypeError("an abstention (spec None) must give its reason")
    return None, reason


@runtime_checkable
class Grounder(Protocol):
    name: str

    def ground(self, text: str, id: str | None = None) -> Spec | Abstention: ...

    def ground_batch(self, texts: Sequence[str], ids: Sequence[str] | None = None,
                     progress: bool = False) -> list[Spec | Abstention]: ...


class BaseGrounder:
    """Shared batch loop; subclasses implement `ground` (and may override `ground_batch`)."""

    name = "base"

    def ground(self, text: str, id: str | None = None) -> Spec:  # pragma: no cover - abstract
        raise NotImplementedError

    def ground_batch(self, texts: Sequence[str], ids: Sequence[str] | None = None,
                     progress: bool = False) -> list[Spec]:
        from tqdm import tqdm

        ids = list(ids) if ids is not None else [None] * len(texts)  # type: ignore[list-item]
        it = tqdm(list(zip(texts, ids)), desc=f"ground[{self.name}]", disable=not progress, unit="rule")
        return [self.ground(t, i) for t, i in it]
