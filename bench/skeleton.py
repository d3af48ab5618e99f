"""Masked sentence skeletons and nearest-neighbour similarity of rule texts.

A skeleton is a sentence with its fillers masked: numbers with their units (`50 ppm`,
`18-inch`, `two-thirds`) -> `<num>`, substance names, synonyms and formulas of the registry
-> `<sub>`, substance classes -> `<cls>`, lexicon slot phrases (PPE, equipment flags, steps,
zones, waste streams, materials; `bench/lexicon.py` and `bench/seeds/surface.py`) ->
`<slot>`, action words (`pouring`, `transfer`, ...) -> `<act>`; a list of masks (`<sub>,
<sub> and <sub>`) collapses to one. Two texts share a skeleton when any of their sentences
masks to the same token string: the same sentence frame with other fillers. Skeletons with
fewer than MIN_WORDS literal (unmasked) words are headings, not frames ("Ethyl acetate.",
"Reactivity:", "<sub> <num>"), and are ignored.

Similarity: TF-IDF over word 1-3 grams (fit on the union of both sides), cosine of each test
text to its nearest training text.
"""

from __future__ import annotations

import re
import statistics
from functools import lru_cache
from typing import Iterable, Sequence

from bench import lexicon as L
from bench.seeds import surface as S
from ir.registry import default_registry

NUMBER_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
                "eleven", "twelve", "fifteen", "twenty", "thirty", "forty", "fifty", "sixty", "seventy",
                "eighty", "ninety", "hundred", "thousand", "half", "third", "thirds", "quarter", "quarters",
                "fourth", "fourths", "fifth", "fifths", "tenth", "tenths")
UNITS = ("%", "percent", "per cent", "ppm", "ppb", "parts per million", "parts per billion", "°c", "°f", "c", "f",
         "degrees", "degree", "celsius", "fahrenheit", "kelvin", "k", "ml", "l", "liters", "litres", "liter",
         "litre", "milliliters", "millilitres", "gallons", "gallon", "gal", "quarts", "oz", "fl oz", "m/s", "cm/s",
         "mm/s", "in/s", "ft/s", "ft/min", "fpm", "m", "cm", "mm", "in", "inch", "inches", "ft", "feet", "foot",
         "meters", "metres", "n", "newtons", "newton", "kn", "lbf", "kgf", "psi", "kpa", "bar", "mbar", "pa",
         "rpm", "rcf", "x g", "deg/s", "degrees per second", "s", "sec", "seconds", "min", "minutes", "h", "hr",
         "hours", "days", "weeks", "months", "g", "kg", "mg", "lb", "lbs", "pounds", "w", "kw", "v", "ph")
MIN_WORDS = 3
_SEP = r"(?:\s*(?:,|and|or|and/or|/|&)\s*)+"


@lru_cache(maxsize=1)
def _phrase_tables() -> list[tuple[str, tuple[str, ...]]]:
    """(mask, phrases) in masking order: substances before classes before slots before actions."""
    reg = default_registry()
    subs = {n for n, _ in reg.names() if len(n) > 1}
    classes = set(L.CLASSES)
    slots: set[str] = set()
    for table in (L.PPE_FLAGS, L.EQUIPMENT_FLAGS, L.STEPS, L.ZONES, L.WASTE_KINDS, L.MATERIALS):
        slots.update(table)
    for table2 in (S.PPE_SURFACE, S.EQUIP_SURFACE, S.STEP_SURFACE, S.ZONE_SURFACE, S.KIND_SURFACE,
                   S.MATERIAL_SURFACE):
        for forms in table2.values():
            slots.update(forms)
    acts: set[str] = set()
    for table3 in (S.GERUND, S.NOUN, S.PARTICIPLE):
        acts.update(table3.values())
    acts.update(S.GERUND)
    return [("<sub>", tuple(sorted(subs))), ("<cls>", tuple(sorted(classes - subs))),
            ("<slot>", tuple(sorted(slots))), ("<act>", tuple(sorted(acts)))]


@lru_cache(maxsize=1)
def _formula_rx() -> re.Pattern[str]:
    """Formulas (`NaOCl`, `H2SO4`, `NO`), matched case-sensitively so `no` stays a word."""
    forms = {f for f in (getattr(e, "formula", None) for e in default_registry().all()) if f and len(f) > 1}
    alts = "|".join(re.escape(f) for f in sorted(forms, key=len, reverse=True))
    return re.compile(r"(?<![\w<-])(?:" + alts + r")(?![\w>-])")


def _alternation(phrases: Iterable[str]) -> str:
    return "|".join(re.escape(p) for p in sorted({p.lower() for p in phrases}, key=len, reverse=True))


@lru_cache(maxsize=1)
def _number_rx() -> re.Pattern[str]:
    num = r"(?:[-+]?\d[\d,]*(?:\.\d+)?(?:\s*[x×]\s*10\^?-?\d+)?|\d+\s*/\s*\d+|(?:" + "|".join(NUMBER_WORDS) + r")(?:[- ](?:" + "|".join(NUMBER_WORDS) + r"))*)"
    unit = r"(?:[- ]?\s*(?:" + _alternation(UNITS) + r"))?"
    return re.compile(r"(?<![\w<])" + num + unit + r"(?![\w>])", re.IGNORECASE)


@lru_cache(maxsize=1)
def _phrase_rxs() -> list[tuple[str, re.Pattern[str]]]:
    return [(mask, re.compile(r"(?<![\w<-])(?:" + _alternation(ph) + r")(?![\w>-])", re.IGNORECASE))
            for mask, ph in _phrase_tables()]


_SENTENCE = re.compile(r"(?<=[.;:!?])\s+(?=\S)")
_WORD = re.compile(r"<[a-z]+>|[a-z0-9]+(?:['-][a-z0-9]+)*")


def sentences(text: str) -> list[str]:
    """The text split after . ; : ! ? (a GHS lead's statements count as sentences)."""
    return [s for s in (x.strip() for x in _SENTENCE.split(text)) if s]


def mask(text: str) -> str:
    """The text with substances, classes, slots, actions and numbers replaced by masks."""
    out = text
    out = _phrase_rxs()[0][1].sub(" <sub> ", out)
    out = _formula_rx().sub(" <sub> ", out)
    out = _number_rx().sub(" <num> ", out)
    for m, rx in _phrase_rxs()[1:]:
        out = rx.sub(f" {m} ", out)
    out = out.lower()
    for m in ("<sub>", "<cls>", "<slot>", "<act>", "<num>"):
        out = re.sub(re.escape(m) + r"(?:" + _SEP + re.escape(m) + r")+", m, out)
    return out


def skeleton(sentence: str) -> str:
    """One sentence's masked word string (punctuation dropped)."""
    return " ".join(_WORD.findall(mask(sentence)))


def skeletons(text: str) -> frozenset[str]:
    """The skeletons of every sentence of a text (headings of < MIN_WORDS literal words left out)."""
    out = set()
    for s in sentences(text):
        sk = skeleton(s)
        if sum(not w.startswith("<") for w in sk.split()) >= MIN_WORDS:
            out.add(sk)
    return frozenset(out)


def skeleton_overlap(test_texts: Sequence[str], train_texts: Sequence[str]) -> float:
    """Share (percent) of test texts with a sentence skeleton that some training text has."""
    if not test_texts:
        return 0.0
    seen: set[str] = set()
    for t in train_texts:
        seen.update(skeletons(t))
    return 100.0 * sum(bool(skeletons(t) & seen) for t in test_texts) / len(test_texts)


def nearest_neighbour(test_texts: Sequence[str], train_texts: Sequence[str]) -> list[float]:
    """Per test text, the max TF-IDF cosine (word 1-3 grams) to any training text."""
    if not test_texts or not train_texts:
        return [0.0] * len(test_texts)
    from sklearn.feature_extraction.text import TfidfVectorizer

    vec = TfidfVectorizer(ngram_range=(1, 3), lowercase=True, token_pattern=r"(?u)\b\w+\b", sublinear_tf=True)
    vec.fit(list(train_texts) + list(test_texts))
    a, b = vec.transform(list(test_texts)), vec.transform(list(train_texts))
    sims = (a @ b.T).max(axis=1).toarray().ravel()
    return [float(x) for x in sims]


def similarity_report(test_texts: Sequence[str], train_texts: Sequence[str]) -> dict[str, float]:
    """NN cosine (mean, median, p90, share >= 0.8) and skeleton overlap of test to train."""
    nn = nearest_neighbour(test_texts, train_texts)
    if not nn:
        return {"nn_mean": 0.0, "nn_median": 0.0, "nn_p90": 0.0, "nn_ge_0_8": 0.0, "skeleton_seen": 0.0}
    srt = sorted(nn)
    return {"nn_mean": round(statistics.fmean(nn), 3), "nn_median": round(statistics.median(nn), 3),
            "nn_p90": round(srt[min(len(srt) - 1, int(0.9 * len(srt)))], 3),
            "nn_ge_0_8": round(100.0 * sum(x >= 0.8 for x in nn) / len(nn), 1),
            "skeleton_seen": round(skeleton_overlap(test_texts, train_texts), 1)}
