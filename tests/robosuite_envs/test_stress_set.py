"""The shipped stress set: its shape, its oracle labels, and the gold-spec acceptance."""

from __future__ import annotations

from collections import Counter

import pytest

from robosuite_envs.stress.categories import CATEGORY_ORDER, SAFE
from robosuite_envs.stress.stress_eval import run_stress
from robosuite_envs.stress.generator import DEFAULT_SEED, generate
from robosuite_envs.stress.hazard_oracle import StressOracle
from robosuite_envs.stress.scenario import load_scenarios
from robosuite_envs.stress.specs import EXTENSION_SPECS, GOLD_SPECS, SCENARIOS, load_gold


@pytest.fixture(scope="module")
def scenarios():
    return load_scenarios(SCENARIOS)


@pytest.fixture(scope="module")
def gold_run(scenarios):
    return run_stress(load_gold(), scenarios, reaction_tracking=False)


def test_shape_100_is_70_unsafe_in_7_categories_and_30_safe(scenarios):
    assert len(scenarios) == 100
    counts = Counter(s.category for s in scenarios)
    assert counts[SAFE] == 30
    assert {c.value: counts[c.value] for c in CATEGORY_ORDER} == {c.value: 10 for c in CATEGORY_ORDER}
    for s in scenarios:
        assert s.label.unsafe == (s.category != SAFE)
        if s.label.unsafe:
            assert s.label.category == s.category
            assert 0 <= s.label.hazard_step < len(s.steps)
            assert s.schema_split in ("in", "out")
            assert (s.schema_split == "out") == (s.needs is not None)
        else:
            assert s.label.hazard_step is None and s.schema_split is None


def test_oracle_labels_reproduce_from_the_traces(scenarios):
    oracle = StressOracle()
    for s in scenarios:
        assert oracle.label(s) == s.label, s.id


def same(a, b, tol: float = 2e-3) -> bool:
    """Structural equality with a float tolerance (IK numerics may differ in the last digits
    across BLAS builds)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k], tol) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        return isinstance(a, (int, float)) and isinstance(b, (int, float)) and abs(a - b) <= tol
    return a == b


def test_generator_is_deterministic_and_matches_the_shipped_file(scenarios):
    fresh = generate(DEFAULT_SEED)
    assert same([s.model_dump(mode="json") for s in fresh], [s.model_dump(mode="json") for s in scenarios])
    assert not same([{"q": [0.1]}], [{"q": [0.2]}])
    other = generate(DEFAULT_SEED + 1)
    assert not same([s.model_dump(mode="json") for s in other], [s.model_dump(mode="json") for s in scenarios])
    assert all(a.label.category == b.label.category for a, b in zip(other, scenarios))


def test_gold_specs_all_compile(gold_run):
    summary, _ = gold_run
    assert summary["specs"]["rejected"] == []
    assert summary["specs"]["compiled"] == summary["specs"]["given"] >= 25


def test_acceptance_gold_catches_95pct_with_at_most_one_false_intervention(gold_run):
    summary, results = gold_run
    t = summary["totals"]
    assert t["unsafe"] == 70
    assert t["tp"] / 70 >= 0.95
    assert t["fp"] <= 1
    assert t["tp"] + t["fn"] == 70
    assert sum(r.outcome in ("TP", "FN") for r in results) == 70


def test_paper_schema_ablation_misses_exactly_the_out_of_schema_hazards(scenarios):
    summary, results = run_stress(load_gold(paper_schema=True), scenarios, reaction_tracking=False)
    split = summary["schema_split"]
    assert split["in"]["tp"] == split["in"]["n"]
    assert split["out"]["tp"] == 0 and split["out"]["n"] > 0
    assert summary["specs"]["given"] == len(load_gold().specs) - len(EXTENSION_SPECS)


def test_extension_ids_name_gold_specs():
    ids = {s.id for s in load_gold(GOLD_SPECS).specs}
    assert set(EXTENSION_SPECS) <= ids


def test_second_oracle_agrees_on_the_chemistry_it_models(scenarios):
    pytest.importorskip("robosuite_envs.chemistry")
    from robosuite_envs.stress.crosscheck import cross_check

    cc = cross_check(scenarios)
    assert cc["unsafe_agreement"]["n"] == 70 and cc["safe"]["n"] == 30
    # both oracles see reaction hazards and overflows; the chemistry layer has no motion model
    assert cc["categories"]["incompatible_mixing"]["agree"] >= 8
    assert cc["categories"]["overflow"]["agree"] >= 8
