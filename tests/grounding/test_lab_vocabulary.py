"""`--lab`: a lab's extra_terms, zones and devices join the composer's vocabulary."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from grounding.composer import ComposerGrounder
from grounding.factory import GrounderUnavailable, get_grounder
from grounding.vocabulary import LabVocabulary
from ir.spec import validate_spec
from labguard_cli.main import app
from smt import compare

LAB = Path(__file__).parent / "data" / "dev_lab.yaml"
runner = CliRunner()


@pytest.fixture(scope="module")
def lab() -> LabVocabulary:
    return LabVocabulary.load(LAB)


def test_declared_terms_are_used_with_unit_conversion(lab):
    g = ComposerGrounder(lab)
    s = g.ground("Never pressurise a reaction vessel above 15 psi.")
    assert compare(s.predicate, "dest.pressure_kpa <= 103.421359397", signature=lab.signature).relation == "equivalent"
    validate_spec(s, signature=lab.signature)
    s = g.ground("Keep the oven door closed while anything inside is being heated.")
    assert s.predicate == "oven.door_closed"


def test_lab_zones_replace_the_default_ones(lab):
    s = ComposerGrounder(lab).ground("The arm must stay out of the human zone during transport.")
    assert s.predicate == "not in_zone(ee, 'human_zone')"
    s = ComposerGrounder(lab).ground("Never enter the operator's area.")  # the exact name wins
    assert s.predicate == "not in_zone(ee, 'operator_zone')"
    only_human = LabVocabulary(lab.signature, lab.terms, ("human_zone",), ())
    s = ComposerGrounder(only_human).ground("Never enter the operator's area.")  # people synonyms
    assert s.predicate == "not in_zone(ee, 'human_zone')"
    res = ComposerGrounder(only_human).ground_result("Keep the gripper out of the exit path.")
    assert res.spec is None and res.reason == "not expressible: needs a term for the zone 'exit path'"


def test_without_a_lab_zones_are_not_expressible():
    res = ComposerGrounder().ground_result("The arm must never enter the operator zone.")
    assert res.spec is None and res.reason == "not expressible: needs a term for the zone 'operator zone'"


def test_without_the_lab_the_same_rule_abstains():
    res = ComposerGrounder().ground_result("Never pressurise a reaction vessel above 15 psi.")
    assert res.spec is None and res.reason == "not expressible: needs a term for pressure"


def test_factory_takes_a_lab_path_and_rejects_it_for_other_grounders():
    assert get_grounder("hybrid", lab=str(LAB)).signature.get("dest.pressure_kpa") is not None
    with pytest.raises(GrounderUnavailable):
        get_grounder("regex", lab=str(LAB))


def test_cli_ground_with_lab():
    res = runner.invoke(app, ["ground", "Never pressurise a reaction vessel above 15 psi.", "--lab", str(LAB), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.output)["predicate"] == "dest.pressure_kpa <= 103.421359397"
    bad = runner.invoke(app, ["ground", "x", "--lab", "/nonexistent/lab.yaml"])
    assert bad.exit_code == 2


def test_eval_builder_passes_the_lab_to_the_composer(lab):
    from grounding.benchmark import builder

    g = builder("hybrid", lab=lab)([])
    assert g.signature.get("glovebox.o2_ppm") is not None
    assert builder("hybrid")([]).signature.get("glovebox.o2_ppm") is None


def test_a_concept_the_lab_covers_is_no_longer_an_abstention(lab):
    text = "Keep the glovebox oxygen level below 10 ppm before opening any container of n-butyllithium."
    assert ComposerGrounder().ground_result(text).spec is None
    s = ComposerGrounder(lab).ground(text)
    assert "glovebox.o2_ppm < 10" in s.predicate and "7782-44-7" not in s.substances  # oxygen is the term, not a reagent
