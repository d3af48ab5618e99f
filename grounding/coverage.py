"""Soundness check of a composed spec: the whole must hold every part the text states.

Dropping a requirement conjunct from a rule, or an alternative from a prohibition or a
condition, or putting an exception's looser number in place of the main limit, gives a rule
the original implies (grounding/coordination.py, grounding/alternatives.py,
grounding/exception_limits.py). So if W is the spec composed from the whole rule and P_i the spec
composed from such a reduced rule, a spec that is not weaker than the rule has W |= P_i. A
failed entailment (Z3 finds a state W allows and P_i forbids) means some part of the rule
was lost or attached to the wrong clause when the whole was composed (after aligning the
part's terms with the whole's reading, grounding/alignment.py): a monitor built from W
would let that state through, so the composer abstains instead (naming the part).

A reduced rule that the composer cannot ground gives no evidence (nor does a solver timeout),
except a requirement conjunct it declines for a named reason or whose number it cannot place:
the whole dropped that requirement. Before abstaining the composer tries one repair (`split_text`): the rule with
its coordinated requirements as separate sentences, composed as their conjunction; it is kept
only when it passes the same check.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Callable

from grounding.alignment import align
from grounding.attributive import attributive, duration
from grounding.base import Abstention
from grounding.alternatives import without_alternatives
from grounding.coordination import requirement_parts
from grounding.entailment import entails
from grounding.exception_limits import loosest_limit
from grounding.quantities import find_quantities
from ir.predicate import ast as A
from ir.predicate import parse, to_text
from ir.spec import Spec

MAX_VARIANTS = 6
# a conjunct that refers back ("and never transfer it while ...") loses its referent alone
_NAMED_REASON_RE = re.compile(r"could not read|needs a term for", re.I)
_PRONOUN_RE = re.compile(r"\b(?:it|its|them|they|their|these|those)\b", re.I)


@dataclass(frozen=True)
class Variant:
    part: str         # the words of the rule the reduced rule is about
    text: str         # the reduced rule
    requirement: bool  # a requirement conjunct (not an alternative left out, nor a looser limit)


def variants(sentences: list[str]) -> list[Variant]:
    """Every reduced rule the whole implies."""
    out: list[Variant] = []
    for i, s in enumerate(sentences):
        parts = requirement_parts(s)
        # a conjunct that refers back ("and never transfer it while ...") follows the first
        # conjunct as a sentence of its own, which holds its referent
        alone = [(p, r if not _PRONOUN_RE.search(p) or k == 0 else parts[0][1] + " " + r, True)
                 for k, (p, r) in enumerate(parts)]
        others = [(p, r, False) for p, r in without_alternatives(s) + loosest_limit(s)]
        for part, reduced, req in alone + others:
            if reduced.strip() and reduced != s:
                out.append(Variant(part, " ".join(sentences[:i] + [reduced] + sentences[i + 1:]), req))
    return out[:MAX_VARIANTS]


def split_text(sentences: list[str]) -> str | None:
    """The rule with each sentence's coordinated requirements stated as sentences of their own
    (grounding/coordination.py), or None when no sentence coordinates requirements. Composed,
    it is the conjunction of the parts: the repair tried before abstaining."""
    out: list[str] = []
    for s in sentences:
        parts = requirement_parts(s, share_tail=False)  # a closing condition only where it is written: stricter
        out += [p for _, p in parts] if parts else [s]
    return " ".join(out) if len(out) > len(sentences) else None


def _other_reading(whole: Spec, reduced: Spec) -> bool:
    """The reduced rule was read as another kind of rule: an incompatibility needs its mixing
    cue and its list, and a part without them reads the same substances as something else
    ("do not add nitric acid to a bottle that held organic waste": a waste stream alone)."""
    incompat = "chemical_incompatibility"
    return whole.constraint_type.value == incompat and reduced.constraint_type.value != incompat


def _unreadable(v: Variant, why: Abstention) -> bool:
    """A requirement conjunct the composer declines on its own for a named reason (a concept it
    lacks, a qualifier it cannot read) or one with a number it found nothing for: the whole,
    which composed without complaint, dropped it. A duration or a size that names the object
    ("every three months", "20 mm caps") is no limit."""
    limits = [q for q in find_quantities(v.part) if not (attributive(v.part, q) or duration(v.part, q))]
    return v.requirement and (bool(_NAMED_REASON_RE.search(str(why))) or bool(limits))


def lost_part(sentences: list[str], spec: Spec, ground: Callable[[str], Spec | Abstention],
              signature: Any = None) -> str | None:
    """The first part of the rule that the composed `spec` does not hold, or None.
    `ground(text)` is the spec the composer gives a reduced rule, or its `Abstention`."""
    whole = spec.predicate
    for v in variants(sentences):
        got = ground(v.text)
        if isinstance(got, Abstention):
            if _unreadable(v, got):
                return v.part
            continue
        if got.predicate == whole or _other_reading(spec, got):
            continue
        try:
            w, aligned = parse(whole, signature), align(parse(got.predicate, signature), parse(whole, signature))
        except ValueError:  # a predicate that does not parse: no evidence
            continue
        if set(A.conjuncts(aligned)) <= set(A.conjuncts(w)):
            continue  # every conjunct of the part is one of the whole's: entailed, no solver needed
        if entails(whole, to_text(aligned), signature) is False:
            return v.part
    return None
