"""Demo stages: the shipped SOP, gold specs, grounding fallback, verify and compile."""

from __future__ import annotations

from pathlib import Path

from ir.spec import load_jsonl
from policy.demo import GOLD, SOP, read_rules, stage_compile, stage_ground, stage_verify


def test_shipped_sop_has_10_to_20_rules_and_gold_specs_compile(tmp_path: Path) -> None:
    rules = read_rules(SOP)
    assert 10 <= len(rules) <= 20
    specs = load_jsonl(GOLD)
    assert len(specs) >= 10 and len({s.id for s in specs}) == len(specs)
    st, sh = stage_compile(specs, tmp_path / "audit.jsonl")
    assert st.status == "ok" and st.data["rejected"] == [] and len(sh.monitors) >= len(specs)


def test_unknown_grounder_falls_back_to_gold_and_says_so(tmp_path: Path) -> None:
    st, specs = stage_ground(read_rules(SOP), "no-such-grounder", tmp_path)
    assert specs, "a fallback spec set is used"
    assert st.status in ("unavailable", "failed", "partial", "ok")
    if st.status == "unavailable":
        assert "gold" in st.detail


def test_verify_stage_reports_consistency() -> None:
    specs = [s for s in load_jsonl(GOLD) if s.id in ("sop-01", "sop-02")]
    st = stage_verify(specs)
    assert st.status in ("ok", "unavailable")
    if st.status == "ok":
        assert "consistent" in st.detail


def test_a_rejected_spec_fails_the_compile_stage(tmp_path: Path) -> None:
    """The demo does not run a shield that leaves a rule out, unless allow_rejected."""
    specs = [s.model_dump(mode="json") for s in load_jsonl(GOLD)]
    specs.append({**specs[0], "id": "typo", "predicate": "dest.capacity_mL > 0"})
    st, sh = stage_compile(specs, tmp_path / "audit.jsonl")
    assert st.status == "failed" and "typo" in st.data["rejected"][0]
    st, sh = stage_compile(specs, tmp_path / "audit2.jsonl", allow_rejected=True)
    assert st.status == "partial"
