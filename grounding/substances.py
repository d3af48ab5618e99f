"""Substance mentions in rule text, normalised through the registry (rule-based, not learned).

Names and synonyms match case-insensitively on their registry key (`ir.registry.keys.normalize`);
formulas match only with their exact case ("NO" is nitric oxide, "no" is a word), and a bare
one-letter formula never right after a number ("300 K" is a temperature). Class phrases
("oxidizing agents") give `class:NAME`. Longest match wins, leftmost first, no overlaps.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from bench.lexicon import CLASSES, WASTE_KINDS, find_phrases
from ir.registry import default_registry
from ir.registry.keys import normalize

_TOKEN = re.compile(r"[A-Za-z0-9][A-Za-z0-9,'\-+]*[A-Za-z0-9]|[A-Za-z0-9]")
MAX_SPAN = 6
_GAP = re.compile(r"[\s\-]+")  # what may stand between the words of one substance name
_STOP = frozenset({"a", "an", "the", "in", "on", "at", "to", "of", "no", "do", "be", "is", "as", "or", "and",
                   "it", "if", "by", "i", "am", "he", "me", "us", "we", "so", "up", "go"})


@dataclass(frozen=True)
class Mention:
    """A substance mention: registry id (CAS or `class:NAME`) and its character span."""

    id: str
    start: int
    end: int


@dataclass(frozen=True)
class _Index:
    names: dict[str, str]
    formulas: dict[str, str]


@lru_cache(maxsize=4)
def _index(registry_key: int) -> _Index:
    reg = default_registry()
    names: dict[str, str] = {}
    formulas: dict[str, str] = {}
    for s in reg.all():
        for text in (s.name, *s.synonyms):
            key = normalize(text)
            if key and key not in _STOP:
                names.setdefault(key, s.cas)
        if s.formula:
            formulas.setdefault("".join(s.formula.split()), s.cas)
    return _Index(names, formulas)


def find_substances(text: str) -> list[Mention]:
    """Registry substances and classes mentioned in `text`, in order of appearance."""
    idx = _index(0)
    toks = [(m.group(0), m.start(), m.end()) for m in _TOKEN.finditer(text)]
    out: list[Mention] = []
    i = 0
    while i < len(toks):
        hit: tuple[int, str] | None = None
        for n in range(min(MAX_SPAN, len(toks) - i), 0, -1):
            span = toks[i:i + n]
            if any(not _GAP.fullmatch(text[x[2]:y[1]]) for x, y in zip(span, span[1:])):
                continue  # a name never spans punctuation: "m/s, and" is not "sand"
            surface = text[span[0][1]:span[-1][2]]
            key = normalize(surface)
            cas = idx.names.get(key) if key not in _STOP else None
            if cas is None and n == 1:
                cas = _formula_hit(idx, span[0][0], text, span[0][1])
            if cas is not None:
                hit = (n, cas)
                break
        if hit is None:
            i += 1
            continue
        n, cas = hit
        out.append(Mention(cas, toks[i][1], toks[i + n - 1][2]))
        i += n
    taken = [(m.start, m.end) for m in out]
    taken += [(s, e) for s, e, _ in find_phrases(text, WASTE_KINDS)]
    for s, e, cls in find_phrases(text, CLASSES):
        if not any(s < b and a < e for a, b in taken):
            out.append(Mention(cls, s, e))
    return sorted(out, key=lambda m: m.start)


def _formula_hit(idx: _Index, token: str, text: str, start: int) -> str | None:
    cas = idx.formulas.get(token)
    if cas is None:
        return None
    if len(token) <= 2 and not any(ch.isdigit() for ch in token):
        before = text[:start].rstrip()
        if before[-1:].isdigit() or token.lower() in _STOP or len(token) == 1:
            return None
    return cas


def unique_ids(mentions: list[Mention]) -> list[str]:
    """Ids in order of first mention, without repeats."""
    seen: dict[str, None] = {}
    for m in mentions:
        seen.setdefault(m.id, None)
    return list(seen)
