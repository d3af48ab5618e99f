"""grounding.prefilter: a literal anchor never rules out a pattern that matches (no false
negatives), on the grounders' own tables and on random patterns; concepts.hits with the
prefilter equals the plain scan of every entry."""

from __future__ import annotations

import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from grounding import composer
from grounding import concepts as C
from grounding.prefilter import anchors, may_match, probe, table_filter

TABLES = {name: getattr(C, name) for name in ("FLAGS", "STEPS", "VERBS", "OUTSIDE", "WASTE", "ZONES", "MATERIALS")}
TABLES.update({"_STATE_FLAGS": composer._STATE_FLAGS, "_OUTSIDE_PLURAL": composer._OUTSIDE_PLURAL,
               "MIXTURES": list(C.MIXTURES.items()), "PPE": list(composer._ppe_table())})
PATTERNS = [p for table in TABLES.values() for p, _ in table]
# characters that case-insensitively match ASCII letters (Kelvin sign, long s, dotless and
# dotted i), others that match none, and text around the tables' words
TRICKY = "\u212a\u017f\u0131\u0130\u00b5\u00b0\u00df\u2013 -_'"


def _words_of_tables() -> list[str]:
    out: set[str] = set()
    for p in PATTERNS:
        out |= set(re.findall(r"[a-z]{2,}", p))
    return sorted(out)


WORDS = _words_of_tables()
texts = st.lists(st.one_of(st.sampled_from(WORDS), st.sampled_from(WORDS).map(str.upper),
                           st.sampled_from(WORDS).map(str.title), st.text(TRICKY + "abcdefghijklmnopqrstuvwxyz", max_size=4)),
                 max_size=12).map(" ".join)


def _reference_hits(text: str, table: list[tuple[str, object]]) -> list[tuple[int, int, object]]:
    """concepts.hits without the prefilter: every entry scanned."""
    out: list[tuple[int, int, object]] = []
    for pat, val in table:
        for m in C.rx(pat).finditer(text):
            if not any(m.start() < e and s < m.end() for s, e, _ in out):
                out.append((m.start(), m.end(), val))
    return sorted(out, key=lambda h: h[0])


@settings(max_examples=300, deadline=None)
@given(texts, st.sampled_from(sorted(TABLES)))
def test_hits_equal_the_plain_scan(text: str, name: str) -> None:
    table = TABLES[name]
    assert C.hits(text, table) == _reference_hits(text, table)


@settings(max_examples=300, deadline=None)
@given(texts, st.sampled_from(PATTERNS))
def test_a_pattern_that_matches_is_never_ruled_out(text: str, pattern: str) -> None:
    if C.rx(pattern).search(text):
        assert may_match(pattern, probe(text))


def test_every_table_pattern_has_anchors() -> None:
    # the prefilter does its work: no entry of the grounders' tables is left unfiltered
    assert [p for p in PATTERNS if anchors(p) is None] == []


@pytest.mark.parametrize("pattern, expected", [
    (r"purg\w*\s+with|flush(?:ed|ing)?\s+with", {"purg", "flush"}),
    (r"plastic|polymer", {"lastic", "olymer"}),            # the parser factors the common "p" out
    (r"(?:very\s+)?hot", {"hot"}),                          # an optional part adds nothing
    (r"x?", None), (r"\w+", None), (r"(?!no)\w+", None),    # nothing the pattern must contain
    (r"(?<=inside\s)the", {"inside"}),                      # a lookbehind's content is in the text
    (r"caf\u00e9s?", {"caf"}),                               # a non-ASCII run is not used
])
def test_anchors(pattern: str, expected: set[str] | None) -> None:
    got = anchors(pattern)
    assert (None if got is None else set(got)) == expected


@pytest.mark.parametrize("text", ["\u212aelvin", "mi\u017fcible", "d\u0131sposal", "D\u0130SPOSAL"])
def test_letters_that_match_ascii_under_ignorecase(text: str) -> None:
    # the probe stands an ASCII letter in for a character re.I matches it with
    word = {"\u212aelvin": "kelvin", "mi\u017fcible": "miscible", "d\u0131sposal": "disposal", "D\u0130SPOSAL": "disposal"}[text]
    assert re.search(word, text, re.I) and may_match(word, probe(text))


def test_the_probe_is_lower_case_and_keeps_other_characters() -> None:
    assert probe("Keep 20 °C") == "keep 20 °c"
    assert probe("ABC") == "abc"


# ----------------------------------------------------------------- random patterns
_LIT = st.text("abcdeKs\u212a\u017f\u00e9", min_size=1, max_size=3).map(re.escape)


def _extend(inner: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.one_of(
        st.tuples(inner, inner).map("".join),                          # a sequence
        st.tuples(inner, inner).map(lambda ab: f"(?:{ab[0]}|{ab[1]})"),  # an alternation
        inner.map(lambda a: f"(?:{a})?"), inner.map(lambda a: f"(?:{a})+"), inner.map(lambda a: f"(?:{a}){{0,2}}"),
        inner.map(lambda a: f"(?:{a}){{1,2}}"), inner.map(lambda a: f"(?={a})"), inner.map(lambda a: f"(?!{a})"),
        inner.map(lambda a: f"(?<={a})" if re.fullmatch(r"[\w]+", a) else a), inner.map(lambda a: f"(?>{a})"),
        inner.map(lambda a: f"({a})"),
    )


patterns = st.recursive(st.one_of(_LIT, st.sampled_from([r"\w", r"\s+", r"[a-c]", ".", r"\b", "-"])), _extend, max_leaves=8)


@settings(max_examples=500, deadline=None)
@given(patterns, st.text("abcdeKkSs\u212a\u017f\u0130\u00c9\u00e9 -", max_size=16))
def test_random_patterns_are_never_ruled_out_where_they_match(pattern: str, text: str) -> None:
    try:
        rx = re.compile(pattern, re.I)
    except re.error:
        return
    if rx.search(text):
        assert may_match(pattern, probe(text)), (pattern, text, anchors(pattern))


@settings(max_examples=200, deadline=None)
@given(st.lists(patterns, min_size=1, max_size=6), st.text("abcdeKk\u212a -", max_size=16))
def test_table_candidates_keep_every_entry_that_matches(pats: list[str], text: str) -> None:
    ok = [p for p in pats if _compiles(p)]
    if not ok:
        return
    keep = set(table_filter(tuple(ok)).candidates(probe(text)))
    assert {i for i, p in enumerate(ok) if re.search(p, text, re.I)} <= keep


def _compiles(p: str) -> bool:
    try:
        re.compile(p)
    except re.error:
        return False
    return True
