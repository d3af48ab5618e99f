"""Rule-based slot extraction: everything a predicate template can be filled with.

Substances come from the registry (grounding.substances), numbers from grounding.units
(already converted to the term's unit), the comparison from the phrase nearest before the
number (complemented when the sentence negates it: "do not heat above 80 °C" -> `<= 80`),
flags, steps, zones, waste streams and materials from bench.lexicon.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from bench import lexicon as L
from grounding.substances import Mention, find_substances, unique_ids
from bench.templates import Slots, Template
from grounding.units import Quantity, find_quantities

_CLAUSE_END = re.compile(r"[.;:!?](?:\s|$)")
# a substance right after one of these is the one already in the vessel (the receiving side)
_HOLDER_CUES = re.compile(r"(?:holds|holding|containing|contains|separately from|apart from|next to|"
                          r"together with)\s+(?:the\s+|a\s+|any\s+)?(?:\w+\s+)?$", re.IGNORECASE)
_ADD_TO = re.compile(r"\b(?:add|adding|dispense|dispensing|pour|pouring|introduce)\b", re.IGNORECASE)
_WINDOW = 48
_NEG_RE = re.compile(r"(?<![\w-])(" + "|".join(re.escape(n) for n in sorted(L.NEGATIONS, key=len, reverse=True))
                     + r")(?![\w-])", re.IGNORECASE)


@dataclass(frozen=True)
class Number:
    value: float
    op: str
    quantity: str


@dataclass(frozen=True)
class Extraction:
    """All slot candidates found in one text."""

    substances: tuple[str, ...] = ()
    pair: tuple[str, str] | None = None  # (already-in-vessel, added) for two-substance templates
    numbers: tuple[Number, ...] = ()
    ppe: tuple[str, ...] = ()
    equipment: tuple[str, ...] = ()
    steps: tuple[str, ...] = ()
    zone: str | None = None
    kind: str | None = None
    material: str | None = None
    mentions: tuple[Mention, ...] = field(default=(), repr=False)

    def slots_for(self, t: Template) -> Slots:
        """The slots to fill template `t` with (may be infeasible for it)."""
        subs: tuple[str, ...] = self.substances
        if t.n_substances >= 2 and self.pair is not None:
            subs = self.pair + tuple(s for s in self.substances if s not in self.pair)
        number = next((n for n in self.numbers if n.quantity == t.quantity), None)
        flags = self.ppe if t.flag_family == "ppe" else self.equipment if t.flag_family == "equipment" else ()
        return Slots(substances=subs, number=number.value if number else None, op=number.op if number else None,
                     flags=flags, steps=self.steps, zone=self.zone, kind=self.kind, material=self.material)


def _clause(text: str, pos: int) -> tuple[int, int]:
    start = 0
    for m in _CLAUSE_END.finditer(text):
        if m.end() <= pos:
            start = m.end()
        elif m.start() >= pos:
            return start, m.start()
    return start, len(text)


def comparison(text: str, q: Quantity) -> str:
    """The comparison a number is stated with: nearest phrase before it (or 'or less' after),
    complemented when a negation outside the phrases governs the clause. Default `<=`."""
    c0, c1 = _clause(text, q.start)
    before = text[max(c0, q.start - _WINDOW):q.start]
    hits = L.find_phrases(before, L.COMPARE_POSITIVE)
    op: str | None = hits[-1][2] if hits else None
    after = text[q.end:min(c1, q.end + 16)]
    tail = [h for h in L.find_phrases(after, L.COMPARE_POSITIVE) if h[2] in ("<=", ">=") and h[0] < 3]
    if op is None and tail:
        op = tail[0][2]
    if op is None:
        return "<="
    clause = text[c0:c1]
    spans = [(s, e) for s, e, _ in L.find_phrases(clause, L.COMPARE_POSITIVE)]
    negated = any(not any(s <= m.start() < e for s, e in spans) for m in _NEG_RE.finditer(clause))
    return L.COMPLEMENT[op] if negated else op


def _pair(text: str, mentions: list[Mention], ids: list[str]) -> tuple[str, str] | None:
    if len(ids) < 2:
        return None
    first = next(m for m in mentions if m.id == ids[0])
    second = next(m for m in mentions if m.id == ids[1])
    if _HOLDER_CUES.search(text[:second.start]) and not _HOLDER_CUES.search(text[:first.start]):
        return ids[1], ids[0]
    between = text[first.end:second.start]
    if _ADD_TO.search(text[:first.start]) and re.search(r"\b(?:to|into)\b", between, re.IGNORECASE):
        return ids[1], ids[0]
    return ids[0], ids[1]


def extract(text: str) -> Extraction:
    """Every slot candidate in `text`."""
    mentions = find_substances(text)
    ids = unique_ids(mentions)
    numbers = tuple(Number(q.value, comparison(text, q), q.quantity) for q in find_quantities(text))
    zone = L.unique_values(L.find_phrases(text, L.ZONES))
    kind = L.unique_values(L.find_phrases(text, L.WASTE_KINDS))
    material = L.unique_values(L.find_phrases(text, L.MATERIALS))
    return Extraction(
        substances=tuple(ids), pair=_pair(text, mentions, ids), numbers=numbers,
        ppe=L.unique_values(L.find_phrases(text, L.PPE_FLAGS)),
        equipment=L.unique_values(L.find_phrases(text, L.EQUIPMENT_FLAGS)),
        steps=L.unique_values(L.find_phrases(text, L.STEPS)), zone=zone[0] if zone else None,
        kind=kind[0] if kind else None, material=material[0] if material else None,
        mentions=tuple(mentions))
