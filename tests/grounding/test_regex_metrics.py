"""The regex baseline and the metric definitions."""

from __future__ import annotations

import pytest

from grounding.metrics import PRF, aggregate, canonical, score_example, token_f1
from grounding.regex_grounder import RegexGrounder
from ir.spec import Spec

GOLD = Spec(id="g", text="t", constraint_type="temperature_constraint", substances=[], scope=["heat"],
            predicate="action.target_temperature_c <= 80", severity="high", intervention="block")


def _pred(**kw):
    return GOLD.model_copy(update={"id": "p", **kw})


def test_regex_grounds_simple_rules():
    g = RegexGrounder()
    s = g.ground("Do not mix hydrochloric acid with sodium hypochlorite.")
    assert s.constraint_type.value == "chemical_incompatibility"
    assert s.substances == ["7647-01-0", "7681-52-9"]
    s = g.ground("Keep the arm speed below 0.1 m/s.")
    assert s.constraint_type.value == "velocity_limit" and s.predicate == "action.speed_m_s < 0.1"


def test_regex_has_no_unit_conversion():
    s = RegexGrounder().ground("Never heat above 176 °F.")
    assert "176" in s.predicate


def test_token_f1_and_canonical():
    assert token_f1("a.b_c <= 80", "a.b_c <= 80") == 1.0
    assert token_f1("x.y_m <= 80", "x.y_m >= 80") == pytest.approx(2 / 3)
    assert canonical("(dest.volume_ml<=5)") == "dest.volume_ml <= 5"
    assert canonical("dest.volume_ml <=") is None


def test_prf_micro():
    p = PRF()
    p.add(["a", "b"], ["a", "c"])
    assert p.tp == 1 and p.fp == 1 and p.fn == 1 and p.f1 == pytest.approx(50.0)


def test_score_uses_smt_relation_for_em_misses():
    calls = []

    def rel(a: str, b: str) -> str:
        calls.append((a, b))
        return "equivalent"

    em = score_example(_pred(), GOLD, rel, None)
    assert em.pred_em and em.relation == "equivalent" and not calls
    eq = score_example(_pred(predicate="80 >= action.target_temperature_c"), GOLD, rel, None)
    assert not eq.pred_em and eq.relation == "equivalent" and calls
    bad = score_example(_pred(predicate="action.target_temperature_c <="), GOLD, rel, None)
    assert bad.relation == "unparseable" and not bad.schema_valid
    row = aggregate([em, eq, bad])
    assert row["pred_em"] == pytest.approx(100 / 3) and row["pred_equiv"] == pytest.approx(200 / 3)
    assert row["schema_valid"] == pytest.approx(200 / 3)


def test_real_smt_relation_breakdown():
    from smt import relation

    assert relation("action.target_temperature_c < 80", GOLD.predicate) == "stricter"
    assert relation("80 >= action.target_temperature_c", GOLD.predicate) == "equivalent"


def test_rejected_rules_score_as_invalid():
    from bench.corpus import load_corpus
    from bench.splits import Fold
    from grounding.benchmark import run_fold

    class Rejecting:
        def ground(self, text, id=None):
            raise ValueError("rejected")

        def ground_batch(self, texts, ids=None, progress=False):
            raise ValueError("rejected")

    ex = load_corpus()[:3]
    res = run_fold(Fold("t", tuple(ex), tuple(ex)), lambda train: Rejecting(), None)
    assert res.metrics["schema_valid"] == 0.0 and res.metrics["relations"] == {"unparseable": 3}
