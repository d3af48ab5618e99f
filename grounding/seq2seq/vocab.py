"""The closed output vocabulary of the seq2seq grounder.

A spec is serialised as

    <bos> TYPE:t TAG:a TAG:b ... SEV:s INT:i  p_1 ... p_n  <eos>

with tags in `ActionTag` order and p_1..p_n the canonical predicate (`ir.predicate.to_text`)
as tokens: operators, parentheses and keywords; one token per core-signature term; `contains`
ROLE SUB, `done` STEP:x, `in_zone` ENT ZONE:x, `air_ppm` SUB; `VAL:x` for an enum value.
Substances and numbers are pointers into the rule text (`SUB_k`, `NUM_k`: the k-th substance
the registry finds, the k-th unit-converted number), so the vocabulary does not grow with the
registry; `CLASS:x` tokens name the 12 substance classes directly. Nothing here depends on the
training data, so a checkpoint's vocabulary is checked by equality.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from bench import lexicon as L
from ir.enums import ActionTag, ConstraintType, Intervention, Severity, SubstanceClass
from ir.predicate.signature import CONTAINER_ROLES, ZONE_ENTITIES, Signature, TermKind

PAD, BOS, EOS = "<pad>", "<bos>", "<eos>"
MAX_SUBS = 6
MAX_NUMS = 8
BOOL_OPS = ("and", "or", "implies")
CMP_OPS = ("<", "<=", ">", ">=", "==", "!=")
ARITH_OPS = ("+", "-", "*", "/")
ATOM_HEADS = ("contains", "done", "in_zone", "air_ppm")
LITERALS = ("true", "false")


def sub_token(k: int) -> str:
    return f"SUB_{k}"


def num_token(k: int) -> str:
    return f"NUM_{k}"


def entity_token(name: str) -> str:
    """A container role or zone entity (`@dest`, `@ee`)."""
    return f"@{name}"


def _signature_values() -> tuple[str, ...]:
    out: dict[str, None] = {}
    for d in Signature.core().decls.values():
        for v in d.values or ():
            out.setdefault(v, None)
    for v in (*L.WASTE_KINDS.values(), *L.MATERIALS.values()):
        out.setdefault(v, None)
    return tuple(out)


@dataclass(frozen=True)
class Vocab:
    """Token list with index; category tuples give the ids of each token family."""

    tokens: tuple[str, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "index", {t: i for i, t in enumerate(self.tokens)})

    def __len__(self) -> int:
        return len(self.tokens)

    def id(self, token: str) -> int:
        return self.index[token]  # type: ignore[attr-defined]

    def ids(self, tokens: list[str]) -> list[int]:
        return [self.id(t) for t in tokens]

    def has(self, token: str) -> bool:
        return token in self.index  # type: ignore[attr-defined]


TYPES = tuple(f"TYPE:{t.value}" for t in ConstraintType)
TAGS = tuple(f"TAG:{t.value}" for t in ActionTag)
SEVERITIES = tuple(f"SEV:{s.value}" for s in Severity)
INTERVENTIONS = tuple(f"INT:{i.value}" for i in Intervention)
CLASSES = tuple(f"CLASS:{c.value}" for c in SubstanceClass)
STEPS = tuple(f"STEP:{s}" for s in dict.fromkeys(L.STEPS.values()))
ZONES = tuple(f"ZONE:{z}" for z in dict.fromkeys(L.ZONES.values()))
ROLES = tuple(entity_token(r) for r in CONTAINER_ROLES)
ENTITIES = tuple(entity_token(e) for e in ZONE_ENTITIES)


def term_names(kind: TermKind) -> tuple[str, ...]:
    """Core terms of a kind the grounders may emit (`TermDecl.groundable`: runtime-only action
    features such as `action.drop_height_m` are not, so the shipped vocabulary is unchanged)."""
    return tuple(sorted(d.name for d in Signature.core().decls.values() if d.kind is kind and d.groundable))


@lru_cache(maxsize=1)
def default_vocab() -> Vocab:
    values = tuple(f"VAL:{v}" for v in _signature_values())
    entities = tuple(dict.fromkeys(ROLES + ENTITIES))
    toks = ((PAD, BOS, EOS) + TYPES + TAGS + SEVERITIES + INTERVENTIONS + ("(", ")", "not") + BOOL_OPS
            + CMP_OPS + ARITH_OPS + LITERALS + ATOM_HEADS + entities
            + term_names(TermKind.BOOL) + term_names(TermKind.NUMBER) + term_names(TermKind.ENUM)
            + values + STEPS + ZONES + CLASSES
            + tuple(sub_token(k) for k in range(MAX_SUBS)) + tuple(num_token(k) for k in range(MAX_NUMS)))
    assert len(set(toks)) == len(toks), "vocabulary tokens must be unique"
    return Vocab(toks)
