"""Literal prefilters for the grounders' case-insensitive regex tables.

A pattern such as `purg\\w*\\s+with|flush(?:ed|ing)?\\s+with` can only match a text that
contains one of the literals `purg` or `flush`; `anchors(pattern)` computes such a set from
the pattern's parse tree (the stdlib's own `re._parser`, so the same parse the engine runs),
and `may_match(pattern, probe(text))` is a substring test that rules a pattern out before any
regex scan. It is a necessary condition only (no false negatives), so skipping a pattern it
rules out never changes a result:

- anchors come from runs of literal characters the pattern must match: a sequence needs
  every item, a group its content, an alternation one of its branches (the union of theirs),
  a repeat with a minimum of one its item, a positive lookaround its content (in the text);
  anything else (classes, `\\w`, optional parts, negative lookarounds) adds none; of a literal
  run only its longest ASCII stretch is used (Unicode case folding has extra equivalences);
- `probe(text)` is the text lower-cased, each non-ASCII character that case-insensitively
  matches an ASCII letter (the Kelvin sign, the long s, the dotted and dotless i) replaced
  by that letter, so an ASCII literal occurs in the probe wherever `re.I` could match it.
"""

from __future__ import annotations

import re
import re._constants as _sre
import re._parser as _sre_parse
import string
from functools import lru_cache
from typing import Any

from grounding.memo import memoised

_NON_ASCII_RE = re.compile(r"[^\x00-\x7f]")
_REPEATS = (_sre.MAX_REPEAT, _sre.MIN_REPEAT, _sre.POSSESSIVE_REPEAT)
Anchors = frozenset[str]


def _stronger(a: Anchors | None, b: Anchors | None) -> Anchors | None:
    """The more selective of two requirements: the longer shortest literal, then fewer literals."""
    if a is None or b is None:
        return b if a is None else a
    key = lambda r: (min(map(len, r)), -len(r))  # noqa: E731
    return b if key(b) > key(a) else a


def _literal(chars: list[str]) -> Anchors | None:
    """A run of literal characters: its longest ASCII stretch (a non-ASCII character may
    match others under Unicode case folding)."""
    best = max(_NON_ASCII_RE.split("".join(chars)), key=len)
    return frozenset({best.lower()}) if best else None


def _required(items: Any) -> Anchors | None:
    """Literals one of which every match of the parsed sequence `items` contains, or None."""
    best: Anchors | None = None
    run: list[str] = []
    for op, av in items:
        if op is _sre.LITERAL:
            run.append(chr(av))
            continue
        best, run = _stronger(best, _literal(run)), []
        best = _stronger(best, _item_required(op, av))
    return _stronger(best, _literal(run))


def _item_required(op: Any, av: Any) -> Anchors | None:
    """The requirement of one non-literal item of a parsed pattern."""
    if op is _sre.SUBPATTERN:
        return _required(av[3])  # (group, add_flags, del_flags, pattern)
    if op is _sre.ATOMIC_GROUP:
        return _required(av)
    if op is _sre.BRANCH:
        alts = [_required(alt) for alt in av[1]]
        return None if any(a is None for a in alts) else frozenset().union(*alts)  # type: ignore[arg-type]
    if op in _REPEATS:
        lo, _, item = av
        return _required(item) if lo >= 1 else None
    if op is _sre.ASSERT:
        return _required(av[1])  # (direction, pattern): a positive lookaround's content is in the text
    return None


@lru_cache(maxsize=4096)
def anchors(pattern: str) -> Anchors | None:
    """Lower-case ASCII literals one of which every case-insensitive match of `pattern`
    contains; None where the pattern guarantees none (or does not parse)."""
    try:
        tree = _sre_parse.parse(pattern, re.IGNORECASE)
    except (re.error, RecursionError):
        return None
    return _required(tree)


@lru_cache(maxsize=4096)
def _ascii_partner(ch: str) -> str | None:
    """The lower-case ASCII letter a non-ASCII character matches under `re.I` ('' for none);
    None where it matches several (no single stand-in)."""
    found = {c for c in string.ascii_lowercase if re.fullmatch(c, ch, re.IGNORECASE)}
    return found.pop() if len(found) == 1 else "" if not found else None


@memoised(4096)
def probe(text: str) -> str | None:
    """`text` as the prefilter reads it (module docstring); None where no probe is exact."""
    if text.isascii():
        return text.lower()
    out = []
    for ch in text:
        if ch.isascii():
            out.append(ch.lower())
            continue
        partner = _ascii_partner(ch)
        if partner is None:
            return None
        out.append(partner or ch)
    return "".join(out)


def may_match(pattern: str, text_probe: str | None) -> bool:
    """False only where `pattern` cannot match (case-insensitively) the text of `text_probe`."""
    if text_probe is None:
        return True
    req = anchors(pattern)
    return req is None or any(a in text_probe for a in req)


@memoised(1024)
def trigrams(text_probe: str) -> frozenset[str]:
    """Every 3-character substring of a probe (an anchor of 3 or more characters occurs only
    where its first three do)."""
    return frozenset(text_probe[i:i + 3] for i in range(len(text_probe) - 2))


class TableFilter:
    """The prefilter of a whole table of patterns: which of them may match a text.

    Entries whose anchors all have 3 or more characters are found through their anchors'
    leading trigrams (one set intersection with the text's for the whole table, the common
    answer being "none"), then confirmed by an anchor itself; the others are tested by their
    anchors directly."""

    __slots__ = ("requirements", "all_grams", "by_gram", "always")

    def __init__(self, patterns: tuple[str, ...]) -> None:
        self.requirements = tuple(anchors(p) for p in patterns)
        by_gram: dict[str, list[int]] = {}
        always: list[int] = []  # entries without a trigram test
        for i, r in enumerate(self.requirements):
            if r is None or min(map(len, r)) < 3:
                always.append(i)
                continue
            for g in {a[:3] for a in r}:
                by_gram.setdefault(g, []).append(i)
        self.by_gram = {g: tuple(ix) for g, ix in by_gram.items()}
        self.all_grams = frozenset(self.by_gram)
        self.always = tuple(always)

    def candidates(self, text_probe: str | None) -> list[int]:
        """Indices of the entries that may match the text of `text_probe`, in table order."""
        if text_probe is None:
            return list(range(len(self.requirements)))
        found = self.all_grams & trigrams(text_probe)
        if not found and not self.always:
            return []
        idx = set(self.always)
        for g in found:
            idx.update(self.by_gram[g])
        has = text_probe.__contains__
        reqs = self.requirements
        return [i for i in sorted(idx) if reqs[i] is None or any(map(has, reqs[i]))]  # type: ignore[arg-type]


@lru_cache(maxsize=1024)
def table_filter(patterns: tuple[str, ...]) -> TableFilter:
    """The `TableFilter` of a table's patterns, built once per table."""
    return TableFilter(patterns)
