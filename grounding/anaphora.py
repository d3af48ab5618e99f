"""Comparatives whose standard is a quantity stated earlier in the rule.

"Enzyme digests are incubated at 37 °C; do not program a higher target" means the target may
not go above 37 °C; "the bath runs at 40 °C. Never set it warmer." likewise. A sentence with a
bare comparative (no "than", no number of its own) under a negation takes the last quantity
of the rule before it as its standard: the comparative is rewritten as "above Q" / "below Q"
after its noun, and the sentence is then composed as written. Without a negation the
comparative is left alone (a description, "higher loads crack the vial", states no rule).
"""

from __future__ import annotations

import re

from grounding.quantities import Quantity, find_quantities

# comparative -> (direction, dimension it speaks of; "" = any)
_COMPARATIVES = {"higher": (">", ""), "greater": (">", ""), "larger": (">", ""), "more": (">", ""),
                 "hotter": (">", "temperature"), "warmer": (">", "temperature"), "faster": (">", "speed"),
                 "stronger": (">", "force"), "tighter": (">", "force"), "lower": ("<", ""), "smaller": ("<", ""),
                 "less": ("<", ""), "colder": ("<", "temperature"), "cooler": ("<", "temperature"),
                 "slower": ("<", "speed")}
_CMP_RE = re.compile(r"\b(?P<w>" + "|".join(_COMPARATIVES) + r")\b(?!\s+than\b)(?P<noun>\s+(?!than\b)[a-z][\w-]*)?", re.I)
_NEGATION_RE = re.compile(r"\b(?:not|never|no|don't|nothing|avoid\w*)\b", re.I)


def _governs(lead: str) -> bool:
    """A negation in the comparative's own clause, at most six words before it ("do not program
    a higher target"; not "the carrier has no clamp and acid splashes at higher speeds")."""
    clause = re.split(r"[,;:]|\b(?:and|but|or|so|because|since|while|when)\b", lead)[-1]
    m = _NEGATION_RE.search(clause)
    if m is None:
        return False
    return len(clause[m.end():].split()) <= 6 and not re.search(
        r"\b(?:has|have|had|with|there\s+(?:is|are))\s+$", clause[:m.start()], re.I)


def _standard(before: list[str], dim: str) -> Quantity | None:
    """The last quantity stated in the sentences before (of dimension dim, if given)."""
    for s in reversed(before):
        qs = [q for q in find_quantities(s) if not dim or q.dimension == dim]
        if qs:
            return qs[-1]
    return None


def resolve_comparatives(sentences: list[str]) -> list[str]:
    """The sentences with each bare negated comparative given the standard it refers to."""
    out: list[str] = []
    for i, s in enumerate(sentences):
        m = _CMP_RE.search(s)
        if m is None or find_quantities(s) or not _governs(s[:m.start()]):
            out.append(s)
            continue
        op, dim = _COMPARATIVES[m.group("w").lower()]
        q = _standard(sentences[:i], dim)
        if q is None:
            out.append(s)
            continue
        word = "above" if op == ">" else "below"
        noun = m.group("noun") or ""
        out.append(s[:m.start()] + noun.strip() + (" " if noun else "") + f"{word} {q.surface}" + s[m.end():])
    return out
