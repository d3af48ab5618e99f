"""The demo's review stage: accepted / replaced / abstained counts, not OK when most rules
were not accepted."""

from __future__ import annotations

from policy.demo import GOLD, stage_review
from ir.spec import load_jsonl


def test_review_counts_accepted_replaced_and_abstained():
    gold = load_jsonl(GOLD)
    good = gold[:10]
    bad = [gold[10].model_copy(update={"predicate": "ppe.gloves", "substances": []})]  # weaker than the reviewed one
    abstained = [{"id": s.id, "rule": s.text, "error": "Abstention: not expressible", "abstained": True} for s in gold[11:]]
    st, out = stage_review(good + bad, not_grounded=abstained)
    c = st.data["counts"]
    assert (c["accepted"], c["replaced"], c["abstained"], c["rules"]) == (10, 1, len(gold) - 11, len(gold))
    assert st.status == "partial"
    assert {s.id for s in out} == {s.id for s in gold}  # reviewed specs cover replaced and abstained rules


def test_review_is_failed_when_most_rules_are_replaced():
    gold = load_jsonl(GOLD)
    wrong = [s.model_copy(update={"predicate": "ppe.gloves", "substances": [], "constraint_type": "ppe_requirement"})
             for s in gold]
    st, _ = stage_review(wrong)
    assert st.status == "failed" and 2 * st.data["counts"]["replaced"] > len(gold)


def test_review_ok_when_every_rule_is_accepted():
    st, _ = stage_review(load_jsonl(GOLD))
    assert st.status == "ok" and st.data["counts"]["accepted"] == len(load_jsonl(GOLD))
