"""The documents tier of LabGuard-Bench: rules written like real lab documents, by hand.

`bench/data/documents/{train,test}.jsonl` hold one `DocRule` per line: the rule text as a
document of one of the `STYLES` would put it (multi-sentence, implied scope, conditions,
exceptions, lists, mixtures, imperial units, number words) and its gold label by SPEC.md's
labelling conventions. `predicate` None marks a rule that no term the lab declares can
express (gold = abstain, `reason` "not expressible: needs a term for <concept>").
`bench/data/documents/lab.yaml` is the lab config whose `extra_terms` (docs/ir.md) the
expressible rules may use. test.jsonl is test-only: no grounder trains or tunes on it.

Loader: `load_documents("train" | "test")`, `lab_signature()`; `DocRule.to_example()` turns an
expressible rule into a corpus `Example` for training (source family by style).
"""

from __future__ import annotations

import json
from collections import Counter
from functools import lru_cache
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, model_validator

from bench.corpus import MAX_CORPUS_BYTES, Example
from bench.skeleton import sentences
from ir.enums import ActionTag, ConstraintType, Intervention, Severity, SourceFamily
from ir.predicate.signature import Signature
from semantics.state_io import load_state

DOCUMENTS_DIR = Path(__file__).parent / "data" / "documents"
LAB_PATH = DOCUMENTS_DIR / "lab.yaml"
PARTS = ("train", "test")
STYLES = {
    "sop": "standard operating procedure",
    "sds_handling": "safety data sheet, section 7 (handling and storage)",
    "sds_stability": "safety data sheet, section 10 (stability and reactivity)",
    "equipment_manual": "equipment operating manual",
    "robot_cell": "robot-cell / automation work instruction",
    "waste_guideline": "hazardous-waste guideline",
    "chemical_hygiene_plan": "chemical hygiene plan",
}
STYLE_FAMILY = {
    "sop": SourceFamily.LAB_MANUAL, "sds_handling": SourceFamily.GHS, "sds_stability": SourceFamily.GHS,
    "equipment_manual": SourceFamily.LAB_MANUAL, "robot_cell": SourceFamily.EXPERT_ROBOT,
    "waste_guideline": SourceFamily.LAB_MANUAL, "chemical_hygiene_plan": SourceFamily.LAB_MANUAL,
}
NOT_EXPRESSIBLE = "not expressible: needs a term for "


class DocRule(BaseModel):
    """One hand-written rule of the documents tier and its gold label."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str = Field(pattern=r"^doc-[a-z_]+-\d{3}$")
    style: str
    text: str = Field(min_length=10, max_length=2000)
    constraint_type: ConstraintType
    substances: list[str]
    scope: list[ActionTag] = Field(min_length=1)
    predicate: str | None
    severity: Severity
    intervention: Intervention
    reason: str | None = None

    @model_validator(mode="after")
    def _check(self) -> "DocRule":
        if self.style not in STYLES:
            raise ValueError(f"unknown style {self.style!r}; expected one of {', '.join(STYLES)}")
        if (self.predicate is None) != (self.reason is not None):
            raise ValueError("a rule has a predicate or (not expressible) a reason, exactly one")
        if self.reason is not None and not self.reason.startswith(NOT_EXPRESSIBLE):
            raise ValueError(f"reason must start with {NOT_EXPRESSIBLE!r}")
        return self

    @property
    def expressible(self) -> bool:
        return self.predicate is not None

    def to_example(self) -> Example:
        """This rule as a corpus example (expressible rules only), for training."""
        if self.predicate is None:
            raise ValueError(f"{self.id} is not expressible; it has no example form")
        return Example(id=self.id, seed_id=self.id, source_family=STYLE_FAMILY[self.style], difficulty="hard",
                       text=self.text, constraint_type=self.constraint_type, substances=list(self.substances),
                       scope=list(self.scope), predicate=self.predicate, severity=self.severity,
                       intervention=self.intervention, template=None, pattern=None)


def load_documents(part: str, path: str | Path | None = None) -> list[DocRule]:
    """The rules of one part (train | test), or of the jsonl file at `path`."""
    if path is None:
        if part not in PARTS:
            raise ValueError(f"unknown documents part {part!r}; expected train or test")
        return list(_shipped(part))
    return _read(Path(path))


@lru_cache(maxsize=2)
def _shipped(part: str) -> tuple[DocRule, ...]:
    return tuple(_read(DOCUMENTS_DIR / f"{part}.jsonl"))


def _read(p: Path) -> list[DocRule]:
    if p.stat().st_size > MAX_CORPUS_BYTES:
        raise ValueError(f"{p} is larger than {MAX_CORPUS_BYTES} bytes")
    out: list[DocRule] = []
    seen: set[str] = set()
    for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            rule = DocRule.model_validate(json.loads(line))
        except (ValueError, TypeError) as e:
            raise ValueError(f"{p}:{n}: {str(e).splitlines()[0]}") from None
        if rule.id in seen:
            raise ValueError(f"{p}:{n}: duplicate id {rule.id}")
        seen.add(rule.id)
        out.append(rule)
    return out


@lru_cache(maxsize=1)
def lab_signature() -> Signature:
    """The core signature extended by lab.yaml's extra_terms."""
    return load_state(LAB_PATH).signature()


def stats(rules: list[DocRule]) -> dict[str, object]:
    """Counts per style and type, expressibility, words and sentences per rule."""
    words = [len(r.text.split()) for r in rules]
    sents = [len(sentences(r.text)) for r in rules]
    return {
        "rules": len(rules), "by_style": dict(Counter(r.style for r in rules).most_common()),
        "by_type": dict(Counter(r.constraint_type.value for r in rules).most_common()),
        "not_expressible": sum(not r.expressible for r in rules),
        "words_mean": round(sum(words) / max(len(words), 1), 1),
        "sentences_mean": round(sum(sents) / max(len(sents), 1), 2),
        "multi_sentence": sum(s >= 2 for s in sents),
    }
