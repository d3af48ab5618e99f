"""A lab's grounding vocabulary: the state signature (core + the lab's `extra_terms`), its
zones and its devices (docs/ir.md, docs/grounding.md "Lab vocabulary").

The composer matches a declared term to text by the words of its name and description
(`oven.door_closed` -> "oven", "door", "closed"); zones and devices by their names with `_`
read as a space ("human_zone" -> "human zone"). A concept the text needs that no declared term
covers is "not expressible" (the grounder abstains), never a nearby core term.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ir.predicate.signature import Signature, TermDecl
from semantics.state_io import load_state

_UNIT_SUFFIX = re.compile(r"_(?:m|mm|cm|c|f|k|ml|l|s|min|h|n|kpa|pa|bar|psi|ppm|ppb|rpm|g|kg|pct|m_s|m_s2|deg|deg_s)$")
_STOP = frozenset({"the", "a", "an", "of", "in", "on", "is", "to", "and", "or", "per", "for", "its", "at", "by",
                   "current", "value", "state", "level", "measured", "commanded", "src", "dest", "held", "action"})
_CORE_ENTITIES = frozenset({"src", "dest", "held", "action", "ee", "gripper", "hotplate", "fume_hood", "centrifuge", "ppe"})


_PEOPLE = r"(?:human|operator|person|people|personnel|worker|staff)s?"
_SYNONYMS = {w: _PEOPLE for w in ("human", "operator", "person", "people", "personnel", "worker", "staff")}


def _stem(w: str) -> str:
    """A crude stem, so "pressurise", "pressurised" and "pressure" meet."""
    for suf in ("ised", "ized", "ises", "izes", "ising", "izing", "ise", "ize", "ing", "ed", "es", "s", "e"):
        if w.endswith(suf) and len(w) - len(suf) >= 4:
            return w[: -len(suf)]
    return w


_ENDINGS = frozenset({"", "s", "es", "e", "ed", "d", "ing", "er", "ers", "ion", "ions", "ation", "ations", "eration",
                      "erat", "erom", "ise", "ize", "ised", "ized", "ure", "ures", "ur", "al", "ly", "ity", "ment", "able",
                      "ibl", "iv", "ive", "or", "ors", "ant"})


def _has_word(words: set[str], key: str) -> bool:
    """`key` is one of the words, or a prefix of one (at least 4 letters: "accel" in
    "acceleration") that leaves an ending ("vent" is not in "ventilation")."""
    if key in words:
        return True
    if len(key) < 4:
        return False
    return any(w.startswith(key) and w[len(key):] in _ENDINGS or len(w) >= 4 and key.startswith(w) and key[len(w):] in _ENDINGS
               for w in words)


def _unprefixed(w: str) -> str:
    """A word without its negating prefix ("uncalibrat" -> "calibrat", "nonvent" -> "vent")."""
    for p in ("non", "un"):
        if w.startswith(p) and len(w) - len(p) >= 5:
            return w[len(p):]
    return w


def _words(s: str) -> set[str]:
    return {_stem(w) for w in re.findall(r"[a-z0-9]+", s.lower().replace("_", " ")) if w not in _STOP and len(w) > 1}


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


def _implied_words(text: str) -> set[str]:
    """The quantity a number's unit names ("below 60 °C" speaks of a temperature)."""
    return {_stem(w) for rx, w in _QUANTITY_WORDS if rx.search(text)}


@dataclass(frozen=True)
class LabTerm:
    """A lab-declared term and the words that name it in text."""

    decl: TermDecl
    key_words: frozenset[str]      # the words of the name (without unit suffix)
    desc_words: frozenset[str]     # words of the description


@dataclass(frozen=True)
class LabVocabulary:
    """What a lab adds to the grounder's vocabulary."""

    signature: Signature = field(default_factory=Signature.core)
    terms: tuple[LabTerm, ...] = ()
    zones: tuple[str, ...] = ()
    devices: tuple[str, ...] = ()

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
        return cls.from_state(load_state(path))

    def match_terms(self, text: str, context: str = "") -> list[LabTerm]:
        """Declared terms the text names: every key word of the term's name occurs in the text,
        or all but one with two description words besides. A device named in `context` (the
        whole sentence of a clause: "do not open the glovebox unless the oxygen is below ...")
        counts as named in the text."""
        base = _words(text) | _implied_words(text)
        base |= {_unprefixed(w) for w in base}  # "uncalibrated" names `calibrated` (negated later)
        ctx = _words(context) if context else set()
        out: list[tuple[int, int, int, LabTerm]] = []
        for t in self.terms:
            if not t.key_words:
                continue
            entity = t.decl.name.split(".")[0]
            words = base | ({entity, _stem(entity)} if ctx and self._device_named(t, ctx) else set())
            missing = self._missing(t, words, base - _implied_words(text))
            if missing is not None:
                out.append((missing, -len((t.key_words | t.desc_words) & words), len(out), t))
        # the best-named term first: all its name's words, then the most of its words in the text
        return [t for *_, t in sorted(out, key=lambda x: x[:3])]

    def _missing(self, t: LabTerm, words: set[str], literal: set[str] | None = None) -> int | None:
        """How many of the term's name words the text lacks (0 or 1), None when it does not name it.
        One may be missing where two description words stand in; where the missing word is the
        device, one of them must be no word of the attribute or device name: "the bath
        temperature" of any rule is not the rotary evaporator's (`rotovap.bath_temperature_c`),
        "the cold trap charged" is the vacuum pump's."""
        absent = [k for k in t.key_words if not _has_word(words, k) and not self._alias_present(t, k, words)]
        if not absent:
            return 0
        if len(absent) > 1 or len(t.key_words) < 2 or len(t.desc_words & words) < 2:
            return None
        entity = t.decl.name.split(".")[0]
        if absent[0] not in (entity, _stem(entity)):
            return 1
        # the device itself is not named: its attribute must be, in words of the text (not only
        # by a number's unit: "warming above 40 °C" is no oven temperature), beside a
        # description word that is no word of the attribute or the device name
        parts = {_stem(w) for w in entity.split("_")}
        said = literal if literal is not None else words
        if not any(_has_word(said, k) for k in t.key_words if k not in (entity, _stem(entity))):
            return None
        if not (t.desc_words - t.key_words - parts - _GENERIC_DESC) & words:
            return None
        return 1

    @classmethod
    def _device_named(cls, t: LabTerm, words: set[str]) -> bool:
        """The term's own device (not a core entity) is named in these words."""
        entity = t.decl.name.split(".")[0]
        if entity in _CORE_ENTITIES:
            return False
        return _has_word(words, _stem(entity)) or cls._alias_present(t, _stem(entity), words)

    @staticmethod
    def _alias_present(t: LabTerm, key: str, words: set[str]) -> bool:
        """The term's device (entity) named by its description's words instead of its id
        ("rotovap" as "rotary evaporator", "local_exhaust" as "snorkel ... exhaust"): two
        description words that are not words of the attribute name."""
        entity = t.decl.name.split(".")[0]
        if entity in _CORE_ENTITIES or _stem(entity) != key and entity != key:
            return False
        if "_" in entity and all(_has_word(words, _stem(w)) for w in entity.split("_")):
            return True  # the device's own name in words ("gas cylinder" for `gas_cylinder`)
        attr = _words(_UNIT_SUFFIX.sub("", t.decl.name.split(".", 1)[1]))
        alias = t.desc_words - attr - t.key_words - _GENERIC_DESC
        return len(alias & words) >= 2

    def match_term_spans(self, text: str, context: str = "") -> list[tuple[LabTerm, tuple[int, int]]]:
        """`match_terms` with the span from the first to the last key word found in `text`."""
        out = []
        toks = [(m.start(), m.end(), _unprefixed(_stem(m.group(0).lower()))) for m in re.finditer(r"[A-Za-z0-9]+", text)]
        for t in self.match_terms(text, context):
            names = set(t.key_words) | (set(t.desc_words) - _GENERIC_DESC)
            pos = [(a, b) for a, b, w in toks if _has_word(names, w) or w in t.key_words]
            if pos:
                out.append((t, (min(a for a, _ in pos), max(b for _, b in pos))))
        return out

    def covers(self, concept: str, text: str) -> bool:
        """A declared term, zone or device speaks of `concept` (its words) in this text."""
        cw = _words(concept)
        tw = _words(text)
        for t in self.terms:
            if (t.key_words | t.desc_words) & cw and t.key_words & tw:
                return True
        return any(_words(d) & tw and _words(d) & cw for d in self.devices)

    def names_device(self, text: str) -> bool:
        """The text names a device the lab declares, by its name or its terms' description words."""
        if self.device_hits(text):
            return True
        words = _words(text)
        return any(self._alias_present(t, _stem(t.decl.name.split(".")[0]), words) for t in self.terms)

    def device_hits(self, text: str) -> list[tuple[int, int, str]]:
        """Lab devices named in the text (device name with `_` as a space, plural allowed), or
        by two adjacent words of its terms' descriptions that are no words of their attributes
        ("rotary evaporator" for `rotovap`)."""
        out = []
        for d in self.devices:
            pat = r"\b" + r"[\s_-]+".join(re.escape(w) for w in d.lower().split("_")) + r"s?\b"
            out += [(m.start(), m.end(), d) for m in re.finditer(pat, text.lower())]
            out += self._alias_hits(d, text)
        return sorted(set(out))

    def _alias_hits(self, device: str, text: str) -> list[tuple[int, int, str]]:
        alias: set[str] = set()
        for t in self.terms:
            if t.decl.name.split(".")[0] == device:
                attr = _words(_UNIT_SUFFIX.sub("", t.decl.name.split(".", 1)[1]))
                alias |= t.desc_words - attr - t.key_words - _GENERIC_DESC
        toks = [(m.start(), m.end(), _stem(m.group(0).lower())) for m in re.finditer(r"[A-Za-z0-9]+", text)]
        return [(a[0], b[1], device) for a, b in zip(toks, toks[1:])
                if a[2] in alias and b[2] in alias and re.fullmatch(r"[\s-]+", text[a[1]:b[0]])]

    def zone_hits(self, text: str) -> list[tuple[int, int, str]]:
        """Lab zones named in the text (zone name with `_` as a space; a trailing `zone`,
        `area` or `keepout` word may be left out; people words stand for each other, but an
        exact name wins over a synonym on the same words)."""
        low = text.lower()
        exact: list[tuple[int, int, str]] = []
        loose: list[tuple[int, int, str]] = []
        for z in self.zones:
            words = z.lower().split("_")
            core = [w for w in words if w not in ("zone", "area", "keepout", "keep", "out")] or words
            for table, out in ((None, exact), (_SYNONYMS, loose)):
                pat = r"\b" + r"[\s_-]+".join((table or {}).get(w, re.escape(w)) for w in core) + r"(?:'s)?\b"
                for m in re.finditer(pat, low):
                    out.append((m.start(), m.end(), z))
        hits = exact + [h for h in loose if not any(a < h[1] and h[0] < b for a, b, _ in exact)]
        return sorted(set(hits))

