"""The grounders' indexed lookups answer exactly what the plain scans they replace answer:
vocabulary `_has_word` and `_KeyIndex` against the word-by-word test, substance spans against
the longest-first scan of every span, `registry_cas` against `Registry.lookup`, and the memo
registry (grounding.memo)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.documents import LAB_PATH
from grounding import memo
from grounding.substances import MAX_SPAN, Mention, _gap_runs, _index, _longest_at, _token_key, _TOKEN, find_substances, \
    registry_cas
from grounding.vocabulary import _ENDINGS, LabVocabulary, _has_word, _KeyIndex
from ir.registry import UnknownSubstanceError, default_registry
from ir.registry.keys import normalize


# ----------------------------------------------------------------- vocabulary word tests
def _reference_has_word(words: frozenset[str], key: str) -> bool:
    """The word-by-word definition: `key` is a word, or (4+ letters) a word is `key` plus an
    ending, or a word of 4+ letters plus an ending is `key`."""
    if key in words:
        return True
    if len(key) < 4:
        return False
    return any(w.startswith(key) and w[len(key):] in _ENDINGS or len(w) >= 4 and key.startswith(w) and key[len(w):] in _ENDINGS
               for w in words)


_ROOTS = ["vent", "calibr", "pressur", "temperat", "clos", "door", "accel", "ph", "o2", "cap", "trap", "ventil"]
_word = st.tuples(st.sampled_from(_ROOTS), st.sampled_from(sorted(_ENDINGS)), st.sampled_from(sorted(_ENDINGS))).map(
    lambda t: t[0] + t[1] + t[2]) | st.text("acdeilnorstuv", min_size=1, max_size=9)
_words = st.frozensets(_word, max_size=8)


@settings(max_examples=500, deadline=None)
@given(_words, _word)
def test_has_word_is_the_word_by_word_test(words: frozenset[str], key: str) -> None:
    assert _has_word(words, key) == _reference_has_word(words, key)


@settings(max_examples=300, deadline=None)
@given(st.frozensets(_word, min_size=1, max_size=12), _words)
def test_key_index_names_the_keys_has_word_finds(keys: frozenset[str], words: frozenset[str]) -> None:
    assert _KeyIndex(keys).named(words) == {k for k in keys if _reference_has_word(words, k)}


@pytest.fixture(scope="module")
def lab() -> LabVocabulary:
    return LabVocabulary.load(LAB_PATH)


def test_match_terms_is_memoised_per_vocabulary_and_returns_fresh_lists(lab: LabVocabulary) -> None:
    text = "Open the oven door only once the oven temperature is below 50 °C."
    first = lab.match_terms(text)
    assert [t.decl.name for t in first] == ["oven.temperature_c", "oven.door_closed"]
    first.append(first[0])  # a caller's list is its own
    assert lab.match_terms(text) == first[:-1]


def test_a_used_vocabulary_still_pickles_and_copies(lab: LabVocabulary) -> None:
    import copy
    import pickle

    text = "Open the oven door only once the oven temperature is below 50 °C."
    names = [t.decl.name for t in lab.match_terms(text)]  # builds its memo and key index
    for other in (pickle.loads(pickle.dumps(lab)), copy.deepcopy(lab)):
        assert other == lab and [t.decl.name for t in other.match_terms(text)] == names


def test_device_and_zone_hits_need_their_words(lab: LabVocabulary) -> None:
    assert lab.device_hits("Vent the Gas Cylinders first.") == [(9, 22, "gas_cylinder")]
    assert lab.device_hits("nothing declared here") == []
    assert lab.zone_hits("keep the operator zone clear") == [(9, 17, "operator_zone")]  # a trailing "zone" may be left out
    assert lab.zone_hits("keep the human zone clear") == [(9, 14, "operator_zone")]  # people words stand for each other


# ----------------------------------------------------------------- substances
def _reference_longest_at(text: str, toks: list[tuple[str, int, int]], i: int) -> tuple[int, str] | None:
    """Every span from the longest down, its key normalised from the text (the plain scan)."""
    from grounding.substances import _GAP, _STOP, _formula_hit

    idx = _index(0)
    for n in range(min(MAX_SPAN, len(toks) - i), 0, -1):
        span = toks[i:i + n]
        if any(not _GAP.fullmatch(text[x[2]:y[1]]) for x, y in zip(span, span[1:], strict=False)):
            continue
        key = normalize(text[span[0][1]:span[-1][2]])
        cas = idx.names.get(key) if key not in _STOP else None
        if cas is None and n == 1:
            cas = _formula_hit(idx, span[0][0], text, span[0][1])
        if cas is not None:
            return n, cas
    return None


_NAMES = ["sodium", "hypochlorite", "hydrochloric", "acid", "nitric", "acetone", "HCl", "NaOH", "sand", "and", "the",
          "hydrogen", "peroxide", "sulfuric", "1,2-dichloroethane", "no", "NO", "K", "300", "m/s", "ethyl", "acetate",
          "tert-butyllithium", "water", "oxidizing", "agents", "Cl2", "H2SO4"]
_gap = st.sampled_from([" ", "  ", "-", " - ", ", ", "/", "\u00a0", "\u2009", ". ", "\n"])
_texts = st.lists(st.tuples(st.sampled_from(_NAMES), _gap), max_size=10).map(lambda xs: "".join(a + b for a, b in xs))


@settings(max_examples=400, deadline=None)
@given(_texts)
def test_longest_span_equals_the_plain_scan(text: str) -> None:
    toks = [(m.group(0), m.start(), m.end()) for m in _TOKEN.finditer(text)]
    keys = [_token_key(t) for t, _, _ in toks]
    runs = _gap_runs(text, toks)
    for i in range(len(toks)):
        assert _longest_at(_index(0), text, toks, keys, runs, i) == _reference_longest_at(text, toks, i)


def test_find_substances_returns_a_fresh_list_of_frozen_mentions() -> None:
    got = find_substances("Never mix bleach with hydrochloric acid.")
    assert all(isinstance(m, Mention) for m in got) and len(got) == 2
    got.clear()
    assert len(find_substances("Never mix bleach with hydrochloric acid.")) == 2


def _lookup_cas(text: str) -> str | None:
    try:
        return default_registry().lookup(text).cas
    except UnknownSubstanceError:
        return None


def test_registry_cas_is_lookup_without_suggestions() -> None:
    reg = default_registry()
    probes = [s.name for s in reg.all()][:40] + [syn for s in reg.all() for syn in s.synonyms][:40]
    probes += [s.cas for s in reg.all()][:20] + [s.formula for s in reg.all() if s.formula][:40]
    probes += [p + " solution" for p in probes[:40]] + ["sodium hypochlorite solution", "ammonia solution", "xyzzy solution",
                                                         "", "7647010", "CAS 7647-01-0", "C3H8O", "x" * 2000]
    for p in probes:
        assert registry_cas(p) == _lookup_cas(p), p


# ----------------------------------------------------------------- memo
def test_memo_clear_empties_every_registered_cache() -> None:
    calls: list[str] = []

    @memo.memoised(8)
    def twice(s: str) -> str:
        calls.append(s)
        return s * 2

    assert twice("a") == twice("a") == "aa" and calls == ["a"]
    assert memo.clear() >= 1
    twice("a")
    assert calls == ["a", "a"]


def test_memo_needs_a_bound() -> None:
    with pytest.raises(ValueError, match="maxsize"):
        memo.memoised(0)
