"""A lab's grounding vocabulary: the state signature (core + the lab's `extra_terms`), its
zones and its devices (docs/ir.md, docs/grounding.md "Lab vocabulary").

The composer matches a declared term to text by the words of its name and description
(`oven.door_closed` -> "oven", "door", "closed"); zones and devices by their names with `_`
read as a space ("human_zone" -> "human zone"). A concept the text needs that no declared term
covers is "not expressible" (the grounder abstains), never a nearby core term.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, fields
from functools import cached_property
from pathlib import Path
from typing import Any, Callable

from grounding.memo import memoised
from ir.predicate.signature import Signature, TermDecl

_UNIT_SUFFIX = re.compile(r"_(?:m|mm|cm|c|f|k|ml|l|s|min|h|n|kpa|pa|bar|psi|ppm|ppb|rpm|g|kg|pct|m_s|m_s2|deg|deg_s)$")
_STOP = frozenset({"the", "a", "an", "of", "in", "on", "is", "to", "and", "or", "per", "for", "its", "at", "by",
                   "current", "value", "state", "level", "measured", "commanded", "src", "dest", "held", "action"})
_CORE_ENTITIES = frozenset({"src", "dest", "held", "action", "ee", "gripper", "hotplate", "fume_hood", "centrifuge", "ppe"})


_PEOPLE = r"(?:human|operator|person|people|personnel|worker|staff)s?"
_SYNONYMS = {w: _PEOPLE for w in ("human", "operator", "person", "people", "personnel", "worker", "staff")}


@memoised(1 << 16)
def _stem(w: str) -> str:
    """A crude stem, so "pressurise", "pressurised" and "pressure" meet."""
    for suf in ("ised", "ized", "ises", "izes", "ising", "izing", "ise", "ize", "ing", "ed", "es", "s", "e"):
        if w.endswith(suf) and len(w) - len(suf) >= 4:
            return w[: -len(suf)]
    return w


_ENDINGS = frozenset({"", "s", "es", "e", "ed", "d", "ing", "er", "ers", "ion", "ions", "ation", "ations", "eration",
                      "erat", "erom", "ise", "ize", "ised", "ized", "ure", "ures", "ur", "al", "ly", "ity", "ment", "able",
                      "ibl", "iv", "ive", "or", "ors", "ant"})


_MAX_ENDING = max(map(len, _ENDINGS))
@memoised(1 << 10)
def _bases(words: frozenset[str]) -> frozenset[str]:
    """Every word of `words` with one of its `_ENDINGS` cut off (the word itself included)."""
    return frozenset(w[:len(w) - j] for w in words for j in range(min(len(w), _MAX_ENDING) + 1) if w[len(w) - j:] in _ENDINGS)


@memoised(1 << 14)
def _key_stems(key: str) -> tuple[str, ...]:
    """`key` with one of its non-empty `_ENDINGS` cut off, where at least 4 letters stay."""
    return tuple(key[:-len(e)] for e in sorted(_ENDINGS) if e and len(key) - len(e) >= 4 and key.endswith(e))


def _has_word(words: frozenset[str], key: str) -> bool:
    """`key` is one of the words, or a prefix of one (at least 4 letters: "accel" in
    "acceleration") that leaves an ending ("vent" is not in "ventilation"), or one of the
    words (at least 4 letters) is a prefix of `key` that leaves an ending.

    Indexed: `key` + an ending is a word exactly when `key` is among the words' `_bases`;
    a word + an ending is `key` exactly when one of `_key_stems(key)` is a word."""
    if key in words:
        return True
    if len(key) < 4:
        return False
    return key in _bases(words) or not words.isdisjoint(_key_stems(key))


def _unprefixed(w: str) -> str:
    """A word without its negating prefix ("uncalibrat" -> "calibrat", "nonvent" -> "vent")."""
    for p in ("non", "un"):
        if w.startswith(p) and len(w) - len(p) >= 5:
            return w[len(p):]
    return w


_WORD_RE = re.compile(r"[a-z0-9]+")
_TOKEN_RE = re.compile(r"[A-Za-z0-9]+")
_JOINER_RE = re.compile(r"[\s-]+")


@memoised(1 << 12)
def _words(s: str) -> frozenset[str]:
    """The stemmed content words of `s` (`_` read as a space)."""
    return frozenset(_stem(w) for w in _WORD_RE.findall(s.lower().replace("_", " ")) if w not in _STOP and len(w) > 1)


@memoised(1 << 10)
def _stem_tokens(text: str) -> tuple[tuple[int, int, str], ...]:
    """(start, end, stem) of every alphanumeric token of `text`."""
    return tuple((m.start(), m.end(), _stem(m.group(0).lower())) for m in _TOKEN_RE.finditer(text))


@memoised(1 << 10)
def _span_tokens(text: str) -> tuple[tuple[int, int, str], ...]:
    """(start, end, stem without a negating prefix) of every alphanumeric token of `text`."""
    return tuple((a, b, _unprefixed(w)) for a, b, w in _stem_tokens(text))


# description words too common to name a device on their own
_GENERIC_DESC = frozenset({"container", "contents", "receiving", "source", "vessel", "since", "days", "last", "reading",
                           "first", "not", "an", "nearest", "check", "passed", "today", "running"})
_QUANTITY_WORDS = (
    (re.compile(r"\d\s*(?:°\s*[CF]|deg(?:rees)?\s*[CF]|degrees?\s+(?:celsius|fahrenheit)|K)\b", re.I), "temperature"),
    (re.compile(r"\d\s*(?:k?pa|bar|psi[ag]?|mbar|atm|torr)\b", re.I), "pressure"),
    (re.compile(r"\d\s*(?:m/s|mm/s|cm/s|in/s|ft/s|ft/min|fpm)\b", re.I), "speed"),
    (re.compile(r"\d\s*(?:k?g|mg|lbs?|oz)\b", re.I), "mass"),
    (re.compile(r"\d\s*(?:ppm|ppb)\b", re.I), "ppm"),
    (re.compile(r"\d\s*(?:rpm)\b", re.I), "rpm"),
    (re.compile(r"\b(?:\d+|one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve|eighteen|twenty|thirty|ninety)"
                r"[\s-]*(?:days?|weeks?|months?|years?)\b", re.I), "days"),
)


@memoised(1 << 12)
def _implied_words(text: str) -> frozenset[str]:
    """The quantity a number's unit names ("below 60 °C" speaks of a temperature)."""
    return frozenset(_stem(w) for rx, w in _QUANTITY_WORDS if rx.search(text))


class _KeyIndex:
    """Which of a fixed set of key words a set of text words names (`_has_word`), found word
    by word: a text word names itself, itself less an ending (4 letters or more left), and
    every key of which it is a stem (`_key_stems`). Memoised per word."""

    def __init__(self, keys: frozenset[str]) -> None:
        self.keys = keys
        by_stem: dict[str, set[str]] = {}
        for k in keys:
            for st in _key_stems(k):
                by_stem.setdefault(st, set()).add(k)
        self._by_stem = {st: frozenset(ks) for st, ks in by_stem.items()}
        self._named_by_word = memoised(1 << 14)(self._named_by)

    def _named_by(self, w: str) -> frozenset[str]:
        out = {w[:len(w) - j] for j in range(1, min(len(w), _MAX_ENDING) + 1)
               if len(w) - j >= 4 and w[len(w) - j:] in _ENDINGS} & self.keys
        if w in self.keys:
            out.add(w)
        return frozenset(out | self._by_stem.get(w, frozenset()))

    def named(self, words: frozenset[str]) -> frozenset[str]:
        """The keys `k` with `_has_word(words, k)`."""
        return frozenset().union(*map(self._named_by_word, words))


@dataclass(frozen=True)
class LabTerm:
    """A lab-declared term and the words that name it in text."""

    decl: TermDecl
    key_words: frozenset[str]      # the words of the name (without unit suffix)
    desc_words: frozenset[str]     # words of the description

    # what the matcher derives from the declaration, computed once per term
    @cached_property
    def entity(self) -> str:
        """The device (or core entity) the term belongs to: `oven` of `oven.door_closed`."""
        return self.decl.name.split(".")[0]

    @cached_property
    def entity_stem(self) -> str:
        return _stem(self.entity)

    @cached_property
    def entity_part_stems(self) -> tuple[str, ...]:
        """The stems of the words of the device's name (`gas`, `cylind` of `gas_cylinder`)."""
        return tuple(_stem(w) for w in self.entity.split("_"))

    @cached_property
    def entity_words(self) -> frozenset[str]:
        """The entity's id and its stem (the words that name the device itself)."""
        return frozenset({self.entity, self.entity_stem})

    @cached_property
    def attr_words(self) -> frozenset[str]:
        """The words of the attribute name (without its unit suffix)."""
        return _words(_UNIT_SUFFIX.sub("", self.decl.name.split(".", 1)[1]))

    @cached_property
    def alias_words(self) -> frozenset[str]:
        """Description words that may name the device instead of its id: no words of the
        attribute or the name, none too generic."""
        return self.desc_words - self.attr_words - self.key_words - _GENERIC_DESC

    @cached_property
    def all_words(self) -> frozenset[str]:
        return self.key_words | self.desc_words

    @cached_property
    def span_names(self) -> frozenset[str]:
        """The words whose tokens mark the term's span in a text."""
        return self.key_words | (self.desc_words - _GENERIC_DESC)

    @cached_property
    def distinct_desc(self) -> frozenset[str]:
        """Description words that are no word of the attribute or the device name."""
        parts = frozenset(_stem(w) for w in self.entity.split("_"))
        return self.desc_words - self.key_words - parts - _GENERIC_DESC


@dataclass(frozen=True)
class LabVocabulary:
    """What a lab adds to the grounder's vocabulary."""

    signature: Signature = field(default_factory=Signature.core)
    terms: tuple[LabTerm, ...] = ()
    zones: tuple[str, ...] = ()
    devices: tuple[str, ...] = ()

    def __getstate__(self) -> dict[str, Any]:
        """The declared fields only (pickle, copy): the derived indexes and memos are rebuilt on use."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @classmethod
    def core(cls) -> "LabVocabulary":
        return cls()

    @classmethod
    def from_state(cls, state: Any) -> "LabVocabulary":
        """From a `semantics.state.LabState` (its extra_terms, zones, zone boxes and devices)."""
        sig = state.signature()
        terms = []
        for d in state.extra_terms:
            entity, _, attr = d.name.partition(".")
            attr = _UNIT_SUFFIX.sub("", attr)
            keys = _words(attr) | ({entity} if entity not in _CORE_ENTITIES else set())
            terms.append(LabTerm(d, frozenset(keys), frozenset(_words(d.description))))
        zones = set(getattr(state, "zone_boxes", {}) or {})
        for zs in (getattr(state, "zones", {}) or {}).values():
            zones |= set(zs)
        return cls(sig, tuple(terms), tuple(sorted(zones)), tuple(sorted(getattr(state, "devices", ()) or ())))

    @classmethod
    def load(cls, path: str | Path) -> "LabVocabulary":
        """From a lab YAML/JSON file (`semantics.state_io.load_state`); ValueError on bad input."""
        from semantics.state_io import load_state  # lazy: numpy (semantics.state_io); a rule without a lab needs neither

        return cls.from_state(load_state(path))

    def match_terms(self, text: str, context: str = "") -> list[LabTerm]:
        """Declared terms the text names: every key word of the term's name occurs in the text,
        or all but one with two description words besides. A device named in `context` (the
        whole sentence of a clause: "do not open the glovebox unless the oxygen is below ...")
        counts as named in the text."""
        return list(self._match_memo(text, context))

    @cached_property
    def _match_memo(self) -> Callable[[str, str], tuple[LabTerm, ...]]:
        """`_match_terms` memoised per vocabulary (the composer asks it of a clause and of
        the spans around each of its quantities)."""
        return memoised(2048)(self._match_terms)

    def _match_terms(self, text: str, context: str) -> tuple[LabTerm, ...]:
        implied = _implied_words(text)
        base = _words(text) | implied
        base |= {_unprefixed(w) for w in base}  # "uncalibrated" names `calibrated` (negated later)
        literal = base - implied
        ctx = _words(context) if context else frozenset()
        index = self._key_index
        named_base = index.named(base)
        named_ctx = index.named(ctx)
        out: list[tuple[int, int, int, LabTerm]] = []
        for t in self.terms:
            if not t.key_words:
                continue
            words, named = base, named_base
            if ctx and self._device_named(t, ctx, named_ctx):
                words, named = base | t.entity_words, named_base | index.named(t.entity_words)
            missing = self._missing(t, words, literal, named)
            if missing is not None:
                out.append((missing, -len(t.all_words & words), len(out), t))
        # the best-named term first: all its name's words, then the most of its words in the text
        return tuple(t for *_, t in sorted(out, key=lambda x: x[:3]))

    @cached_property
    def _key_index(self) -> _KeyIndex:
        """The `_KeyIndex` of every word the matcher tests: the terms' key words, their devices'
        stems and the stems of the devices' name parts."""
        keys = {k for t in self.terms for k in t.key_words}
        keys |= {t.entity_stem for t in self.terms} | {st for t in self.terms for st in t.entity_part_stems}
        return _KeyIndex(frozenset(keys))

    def _missing(self, t: LabTerm, words: frozenset[str], literal: frozenset[str], named: frozenset[str]) -> int | None:
        """How many of the term's name words the text lacks (0 or 1), None when it does not name it.
        One may be missing where two description words stand in; where the missing word is the
        device, one of them must be no word of the attribute or device name: "the bath
        temperature" of any rule is not the rotary evaporator's (`rotovap.bath_temperature_c`),
        "the cold trap charged" is the vacuum pump's. `named`: the keys `words` names
        (`_KeyIndex.named`); `literal`: the text's own words (no unit-implied ones)."""
        absent = [k for k in t.key_words - named  # only the device has aliases
                  if not (k in t.entity_words and self._alias_present(t, k, words, named))]
        if not absent:
            return 0
        if len(absent) > 1 or len(t.key_words) < 2 or len(t.desc_words & words) < 2:
            return None
        if absent[0] not in t.entity_words:
            return 1
        # the device itself is not named: its attribute must be, in words of the text (not only
        # by a number's unit: "warming above 40 °C" is no oven temperature), beside a
        # description word that is no word of the attribute or the device name
        if not any(_has_word(literal, k) for k in t.key_words if k not in t.entity_words):
            return None
        if not t.distinct_desc & words:
            return None
        return 1

    @classmethod
    def _device_named(cls, t: LabTerm, words: frozenset[str], named: frozenset[str]) -> bool:
        """The term's own device (not a core entity) is named in these words (`named`: the
        keys they name)."""
        if t.entity in _CORE_ENTITIES:
            return False
        return t.entity_stem in named or cls._alias_present(t, t.entity_stem, words, named)

    @staticmethod
    def _alias_present(t: LabTerm, key: str, words: frozenset[str], named: frozenset[str]) -> bool:
        """The term's device (entity) named by its description's words instead of its id
        ("rotovap" as "rotary evaporator", "local_exhaust" as "snorkel ... exhaust"): two
        description words that are not words of the attribute name. `named`: the keys `words`
        names."""
        entity = t.entity
        if entity in _CORE_ENTITIES or t.entity_stem != key and entity != key:
            return False
        if "_" in entity and all(st in named for st in t.entity_part_stems):
            return True  # the device's own name in words ("gas cylinder" for `gas_cylinder`)
        return len(t.alias_words & words) >= 2

    def match_term_spans(self, text: str, context: str = "") -> list[tuple[LabTerm, tuple[int, int]]]:
        """`match_terms` with the span from the first to the last key word found in `text`."""
        out = []
        toks = _span_tokens(text)
        for t in self.match_terms(text, context):
            names = t.span_names
            pos = [(a, b) for a, b, w in toks if _has_word(names, w) or w in t.key_words]
            if pos:
                out.append((t, (min(a for a, _ in pos), max(b for _, b in pos))))
        return out

    def covers(self, concept: str, text: str) -> bool:
        """A declared term, zone or device speaks of `concept` (its words) in this text."""
        cw = _words(concept)
        tw = _words(text)
        for t in self.terms:
            if t.all_words & cw and t.key_words & tw:
                return True
        return any(_words(d) & tw and _words(d) & cw for d in self.devices)

    def names_device(self, text: str) -> bool:
        """The text names a device the lab declares, by its name or its terms' description words."""
        if self.device_hits(text):
            return True
        words = _words(text)
        named = self._key_index.named(words)
        return any(self._alias_present(t, t.entity_stem, words, named) for t in self.terms)

    def device_hits(self, text: str) -> list[tuple[int, int, str]]:
        """Lab devices named in the text (device name with `_` as a space, plural allowed), or
        by two adjacent words of its terms' descriptions that are no words of their attributes
        ("rotary evaporator" for `rotovap`)."""
        out = []
        low = text.lower()
        for d, pat, need, alias in self._device_patterns:
            if all(w in low for w in need):  # the name's words, each a literal of the pattern
                out += [(m.start(), m.end(), d) for m in pat.finditer(low)]
            out += self._alias_hits(d, alias, text)
        return sorted(set(out))

    @cached_property
    def _device_patterns(self) -> tuple[tuple[str, re.Pattern[str], tuple[str, ...], frozenset[str]], ...]:
        """(device, its name pattern, the words the pattern needs, its alias words) for every
        declared device, compiled once."""
        out = []
        for d in self.devices:
            words = tuple(d.lower().split("_"))
            pat = r"\b" + r"[\s_-]+".join(re.escape(w) for w in words) + r"s?\b"
            alias: frozenset[str] = frozenset().union(*(t.alias_words for t in self.terms if t.entity == d))
            out.append((d, re.compile(pat), words, alias))
        return tuple(out)

    @staticmethod
    def _alias_hits(device: str, alias: frozenset[str], text: str) -> list[tuple[int, int, str]]:
        """Two adjacent tokens of `text` that are both alias words of the device."""
        if not alias:
            return []
        toks = _stem_tokens(text)
        return [(a[0], b[1], device) for a, b in zip(toks, toks[1:])
                if a[2] in alias and b[2] in alias and _JOINER_RE.fullmatch(text[a[1]:b[0]])]

    def zone_hits(self, text: str) -> list[tuple[int, int, str]]:
        """Lab zones named in the text (zone name with `_` as a space; a trailing `zone`,
        `area` or `keepout` word may be left out; people words stand for each other, but an
        exact name wins over a synonym on the same words)."""
        low = text.lower()
        exact: list[tuple[int, int, str]] = []
        loose: list[tuple[int, int, str]] = []
        for z, exact_rx, loose_rx, need_exact, need_loose in self._zone_patterns:
            if all(w in low for w in need_exact):  # the words each pattern needs literally
                exact += [(m.start(), m.end(), z) for m in exact_rx.finditer(low)]
            if all(w in low for w in need_loose):
                loose += [(m.start(), m.end(), z) for m in loose_rx.finditer(low)]
        hits = exact + [h for h in loose if not any(a < h[1] and h[0] < b for a, b, _ in exact)]
        return sorted(set(hits))

    @cached_property
    def _zone_patterns(self) -> tuple[tuple[str, re.Pattern[str], re.Pattern[str], tuple[str, ...], tuple[str, ...]], ...]:
        """(zone, its exact-name pattern, its pattern with people words as synonyms, the words
        each needs literally), compiled once."""
        out = []
        for z in self.zones:
            words = z.lower().split("_")
            core = [w for w in words if w not in ("zone", "area", "keepout", "keep", "out")] or words
            exact, loose = (re.compile(r"\b" + r"[\s_-]+".join((table or {}).get(w, re.escape(w)) for w in core) + r"(?:'s)?\b")
                            for table in (None, _SYNONYMS))
            out.append((z, exact, loose, tuple(core), tuple(w for w in core if w not in _SYNONYMS)))
        return tuple(out)

