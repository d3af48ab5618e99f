"""Load LabGuard-Bench: one `Example` per line of bench/data/corpus.jsonl.

An example is a labelled rule: its text, the gold spec fields (SPEC.md's JSON form), and
bench metadata (seed, source family, difficulty, the predicate template of the gold label, and
the sentence pattern of bench/seeds/phrasings.py the text was rendered from).
"""

from __future__ import annotations

import json
from collections import Counter
from functools import lru_cache
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field

from ir.enums import ActionTag, ConstraintType, Intervention, Severity, SourceFamily
from ir.spec import Spec

CORPUS_PATH = Path(__file__).parent / "data" / "corpus.jsonl"
MAX_CORPUS_BYTES = 16 * 1024 * 1024


class Example(BaseModel):
    """One labelled example of the corpus."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str
    seed_id: str
    source_family: SourceFamily
    difficulty: str = Field(pattern="^(easy|medium|hard)$")
    text: str
    constraint_type: ConstraintType
    substances: list[str]
    scope: list[ActionTag]
    predicate: str
    severity: Severity
    intervention: Intervention
    template: str | None = None
    ghs: list[str] | None = None
    pattern: str | None = None  # "TEMPLATE#K" (K-th entry of PHRASINGS[TEMPLATE]), "ghs_lead", None: hand-written

    def to_spec(self) -> Spec:
        """The gold spec of this example."""
        return Spec(id=self.id, text=self.text, constraint_type=self.constraint_type,
                    substances=list(self.substances), scope=list(self.scope), predicate=self.predicate,
                    severity=self.severity, intervention=self.intervention, source_family=self.source_family)


def load_corpus(path: str | Path | None = None) -> list[Example]:
    """All examples (the shipped corpus by default); ValueError on a malformed line."""
    p = Path(path) if path is not None else CORPUS_PATH
    if path is None:
        return list(_shipped())
    return _read(p)


@lru_cache(maxsize=1)
def _shipped() -> tuple[Example, ...]:
    return tuple(_read(CORPUS_PATH))


def _read(p: Path) -> list[Example]:
    if p.stat().st_size > MAX_CORPUS_BYTES:
        raise ValueError(f"{p} is larger than {MAX_CORPUS_BYTES} bytes")
    out: list[Example] = []
    for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            out.append(Example.model_validate(json.loads(line)))
        except (ValueError, TypeError) as e:
            raise ValueError(f"{p}:{n}: {str(e).splitlines()[0]}") from None
    return out


def stats(examples: list[Example]) -> dict[str, object]:
    """Counts per constraint type, source family and difficulty, and seed totals."""
    seeds = {e.seed_id for e in examples}
    per_seed = Counter(e.seed_id for e in examples)
    return {
        "examples": len(examples),
        "seeds": len(seeds),
        "paraphrases_per_seed": {"min": min(per_seed.values()), "max": max(per_seed.values())},
        "by_type": dict(Counter(e.constraint_type.value for e in examples).most_common()),
        "by_source": dict(Counter(e.source_family.value for e in examples).most_common()),
        "by_difficulty": dict(Counter(e.difficulty for e in examples).most_common()),
        "seeds_by_source": dict(Counter(e.source_family.value for e in {e.seed_id: e for e in examples}.values())
                                .most_common()),
        "templated_fraction": round(sum(e.template is not None for e in examples) / max(len(examples), 1), 3),
    }
