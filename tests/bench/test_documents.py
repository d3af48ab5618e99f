"""The documents tier: size, styles, every gold label valid under the lab signature, the
test part disjoint from (and not a near-duplicate of) the training part, coverage of the
phenomena the tier exists for."""

from __future__ import annotations

import json
from collections import Counter

import pytest

from bench.documents import DOCUMENTS_DIR, STYLES, DocRule, lab_signature, load_documents, stats
from bench.skeleton import nearest_neighbour, similarity_report
from ir.predicate import PredicateError, parse
from ir.spec import Spec, validate_spec


@pytest.fixture(scope="module")
def train():
    return load_documents("train")


@pytest.fixture(scope="module")
def test_part():
    return load_documents("test")


def test_size_styles_and_test_share(train, test_part):
    total = len(train) + len(test_part)
    assert total >= 400 and len(test_part) >= 100 and len(test_part) / total >= 0.25
    for part, least in ((train, 30), (test_part, 12)):
        by_style = Counter(r.style for r in part)
        assert set(by_style) == set(STYLES) and len(STYLES) >= 6
        assert min(by_style.values()) >= least, by_style


def test_written_like_documents(train, test_part):
    for part in (train, test_part):
        st = stats(part)
        assert st["words_mean"] >= 18 and st["sentences_mean"] >= 1.8
        assert st["multi_sentence"] / st["rules"] >= 0.6


def test_every_gold_spec_parses_validates_and_is_satisfiable(train, test_part):
    from smt.relations import satisfiable

    sig = lab_signature()
    for r in [*train, *test_part]:
        if r.predicate is None:
            assert r.reason and r.reason.startswith("not expressible: needs a term for ")
            continue
        validate_spec(Spec(id=r.id, text=r.text, constraint_type=r.constraint_type, substances=r.substances,
                           scope=r.scope, predicate=r.predicate, severity=r.severity, intervention=r.intervention),
                      signature=sig)
        assert satisfiable(r.predicate, sig), r.id


def test_lab_terms_and_not_expressible_rules_in_both_parts(train, test_part):
    for part in (train, test_part):
        needs_lab = 0
        for r in part:
            if r.predicate is None:
                continue
            try:
                parse(r.predicate)
            except PredicateError:
                needs_lab += 1
        assert needs_lab >= 10
        assert sum(r.predicate is None for r in part) >= 5


def test_test_part_is_disjoint_and_no_near_duplicate(train, test_part):
    assert not {r.id for r in train} & {r.id for r in test_part}
    assert not {r.text for r in train} & {r.text for r in test_part}
    nn = nearest_neighbour([r.text for r in test_part], [r.text for r in train])
    assert max(nn) < 0.6
    sim = similarity_report([r.text for r in test_part], [r.text for r in train])
    assert sim["skeleton_seen"] <= 5.0 and sim["nn_ge_0_8"] == 0.0


def test_phenomena_covered(train, test_part):
    for part in (train, test_part):
        text = " ".join(r.text for r in part).lower()
        for needle in ("psi", "lbf", "°f", "gallon", "unless", "except", "if ", "when ", "half", "quarter",
                       "piranha", "aqua regia", "per second", "ppm"):
            assert needle in text, needle
    both = " ".join(r.text for r in [*train, *test_part]).lower()
    for needle in ("in/s", "ft/s", "ppb", "18-inch", "two-thirds", "headspace", "unbalanced", "uncalibrated",
                   "unlabeled", "chromic acid", "exceeds", "never water to", "kgf", "fluid ounces", "fpm"):
        assert needle in both, needle
    lists = [r for r in [*train, *test_part] if r.constraint_type.value == "chemical_incompatibility"
             and len(r.substances) >= 3]
    assert len(lists) >= 10


def test_incompatibility_is_symmetric_unless_directional(train, test_part):
    for r in [*train, *test_part]:
        if r.constraint_type.value != "chemical_incompatibility" or r.predicate is None:
            continue
        if r.predicate.count("contains(src") < 2:  # one direction only: an add-order rule (water into acid)
            assert r.predicate.startswith("not (contains(src, '7732-18-5') and contains(dest, "), r.id


def test_loader_rejects_bad_rules(tmp_path):
    good = json.loads((DOCUMENTS_DIR / "train.jsonl").read_text(encoding="utf-8").splitlines()[0])
    bad_rows = [
        {**good, "style": "novel"},
        {**good, "predicate": None},
        {**good, "reason": "not expressible: needs a term for x"},
        {**good, "predicate": None, "reason": "because"},
        {**good, "extra": 1},
    ]
    for row in bad_rows:
        p = tmp_path / "x.jsonl"
        p.write_text(json.dumps(row) + "\n", encoding="utf-8")
        with pytest.raises(ValueError):
            load_documents("train", p)
    p = tmp_path / "dup.jsonl"
    p.write_text((json.dumps(good) + "\n") * 2, encoding="utf-8")
    with pytest.raises(ValueError, match="duplicate"):
        load_documents("train", p)
    with pytest.raises(ValueError):
        load_documents("validation")


def test_to_example_only_for_expressible(train):
    r = next(r for r in train if r.predicate is not None)
    assert r.to_example().predicate == r.predicate
    ne = next(r for r in train if r.predicate is None)
    with pytest.raises(ValueError):
        ne.to_example()
    assert isinstance(ne, DocRule) and not ne.expressible
