"""Splits: random 80/20 fixed seed, source-held-out by family, chemistry-held-out (HCl)."""

from __future__ import annotations

import pytest

from bench.corpus import load_corpus
from bench.splits import get_split, mentions


@pytest.fixture(scope="module")
def corpus():
    return load_corpus()


def test_random_is_80_20_and_fixed(corpus):
    (a,) = get_split("random", corpus)
    (b,) = get_split("random", corpus)
    assert [e.id for e in a.test] == [e.id for e in b.test]
    assert abs(len(a.test) / len(corpus) - 0.2) < 0.01
    assert not {e.id for e in a.train} & {e.id for e in a.test}


def test_source_folds_hold_out_whole_seeds(corpus):
    folds = get_split("source", corpus)
    assert len(folds) == 4
    assert sum(len(f.test) for f in folds) == len(corpus)
    for f in folds:
        fam = {e.source_family for e in f.test}
        assert len(fam) == 1
        assert not {e.seed_id for e in f.train} & {e.seed_id for e in f.test}
        assert all(e.source_family not in fam for e in f.train)


def test_chemistry_split_holds_out_hydrochloric_acid(corpus):
    (f,) = get_split("chemistry", corpus)
    assert f.test and all(any(mentions(x, "7647-01-0") for x in f.test if x.seed_id == e.seed_id) for e in f.test)
    assert not any(mentions(e, "7647-01-0") for e in f.train)


def test_unknown_split(corpus):
    with pytest.raises(ValueError):
        get_split("nope", corpus)


def test_templated_rows_record_their_pattern(corpus):
    from bench.seeds.phrasings import PHRASINGS

    for e in corpus:
        if e.template is None:
            assert e.pattern is None
        elif e.pattern != "ghs_lead":
            tpl, k = e.pattern.split("#")
            assert tpl == e.template and 0 <= int(k) < len(PHRASINGS[tpl])


def test_pattern_folds_hold_out_families_skeletons_and_seeds(corpus):
    from bench.skeleton import skeletons
    from bench.splits import family_of

    folds = get_split("pattern", corpus)
    assert len(folds) == 5
    assert sorted(e.id for f in folds for e in f.test) == sorted(e.id for e in corpus)
    for f in folds:
        assert len(f.train) >= 250
        assert not {family_of(e) for e in f.train} & {family_of(e) for e in f.test}
        assert not {e.seed_id for e in f.train} & {e.seed_id for e in f.test}
        seen = set().union(*(skeletons(e.text) for e in f.train))
        assert not any(skeletons(e.text) & seen for e in f.test)
    assert [e.id for e in get_split("pattern", corpus)[0].test] == [e.id for e in folds[0].test]


def test_pattern_families_group_shared_frames():
    from bench.splits import pattern_families

    fam = pattern_families()
    assert fam["tp_target#0"] == fam["tp_target_sub#0"]  # "Do not heat (anything|X) {cmp} {n}"
    assert len(set(fam.values())) >= 100
