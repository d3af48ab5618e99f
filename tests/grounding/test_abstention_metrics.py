"""Abstentions are counted and reported, never scored as a wrong spec or dropped; gold
"not expressible" rules; the unsafe (weaker-than-gold) share; lab-signature scoring."""

from __future__ import annotations

import pytest

from grounding.base import GroundingResult, as_result
from grounding.metrics import Gold, aggregate, score_example
from ir.spec import Spec

GOLD = Spec(id="g", text="t", constraint_type="temperature_constraint", substances=[], scope=["heat"],
            predicate="action.target_temperature_c <= 80", severity="high", intervention="block")
NOT_EXPR = Gold(id="n", constraint_type="force_limit", substances=(), scope=("move",), predicate=None,
                severity="critical", intervention="block")


def _pred(base: Spec = GOLD, **kw) -> Spec:
    return Spec.model_validate({**base.model_dump(mode="json"), "id": "p", **kw})


def _rel(a: str, b: str) -> str:
    from smt import relation

    return relation(a, b)


def test_as_result_reads_specs_and_abstentions():
    assert as_result(GOLD) == (GOLD, None)
    assert as_result(GroundingResult(None, "not expressible: needs a term for x", abstained=True)) == (
        None, "not expressible: needs a term for x")
    with pytest.raises(TypeError):  # a failure is not an abstention
        as_result(GroundingResult(None, "error: bad text"))
    assert as_result({"spec": None, "reason": "r"}) == (None, "r")
    spec, _ = as_result({"spec": GOLD.model_dump(mode="json"), "reason": None})
    assert spec == GOLD
    with pytest.raises(TypeError):
        as_result({"spec": None})
    with pytest.raises(TypeError):
        as_result("a string")
    assert GroundingResult(None, "why", abstained=True).to_dict() == {"spec": None, "reason": "why", "abstained": True}


def test_abstentions_counted_not_scored_as_answers():
    ok = score_example(_pred(), GOLD, _rel, None)
    weak = score_example(_pred(predicate="action.target_temperature_c <= 90"), GOLD, _rel, None)
    abst = score_example(None, GOLD, _rel, None, reason="not expressible: needs a term for y")
    right_abst = score_example(None, NOT_EXPR, _rel, None, reason="not expressible: needs a term for z")
    subst = score_example(_pred(constraint_type="force_limit", predicate="action.force_n <= 5"), NOT_EXPR, _rel, None)
    assert abst.abstained and abst.relation == "abstained" and subst.relation == "substituted"
    row = aggregate([ok, weak, abst, right_abst, subst])
    assert row["n"] == 5 and row["n_answered"] == 3 and row["n_abstained"] == 2 and row["n_expressible"] == 3
    assert row["abstain"] == pytest.approx(40.0)
    assert row["pred_equiv"] == pytest.approx(100 / 3)  # over the 3 expressible rules; the abstention is not equivalent
    assert row["unsafe"] == pytest.approx(50.0)  # 1 weaker of 2 answered expressible
    assert row["type_acc"] == pytest.approx(100.0)  # over answered rules only
    assert row["abstain_expressible"] == pytest.approx(100 / 3)
    assert row["abstain_not_expressible"] == pytest.approx(50.0) and row["substituted"] == pytest.approx(50.0)


def test_old_rows_unchanged_without_abstentions():
    row = aggregate([score_example(_pred(), GOLD, _rel, None)])
    assert row["n_answered"] == row["n"] == 1 and row["abstain"] == 0.0 and row["pred_equiv"] == 100.0


def test_lab_signature_scoring():
    from bench.documents import lab_signature

    sig = lab_signature()
    gold = _pred(constraint_type="equipment_check", predicate="dest.pressure_kpa <= 200", id="g")
    pred = _pred(gold, predicate="200 >= dest.pressure_kpa")
    from grounding.benchmark import _relation_under

    s = score_example(pred, gold, _relation_under(sig), None, sig)
    assert s.schema_valid and not s.pred_em and s.relation == "equivalent"
    weaker = score_example(_pred(gold, predicate="dest.pressure_kpa <= 300"), gold, _relation_under(sig), None, sig)
    assert weaker.relation == "weaker"
    core = score_example(pred, gold, lambda a, b: "unknown", None)
    assert not core.schema_valid


def test_run_fold_with_an_abstaining_grounder():
    from bench.corpus import load_corpus
    from bench.splits import Fold
    from grounding.benchmark import run_fold, summarize

    class Abstaining:
        def ground_batch(self, texts, ids=None, progress=False):
            return [GroundingResult(None, "not expressible: needs a term for everything", abstained=True)
                    for t, i in zip(texts, ids)]

    ex = load_corpus()[:4]
    res = run_fold(Fold("t", tuple(ex), tuple(ex)), lambda train: Abstaining(), None)
    assert res.metrics["n_abstained"] == 4 and res.metrics["abstain"] == 100.0 and res.metrics["pred_equiv"] == 0.0
    assert res.similarity["nn_mean"] == pytest.approx(1.0)
    rep = summarize([res])
    assert rep["counts"]["n_abstained"] == 4 and "skeleton_seen" in rep["similarity"]
