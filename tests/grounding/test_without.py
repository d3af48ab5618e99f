"""'without X' negates X; under a prohibition the double negation requires X (never inverted)."""

from __future__ import annotations

import pytest

from bench.documents import LAB_PATH
from grounding.composer import ComposerGrounder
from grounding.vocabulary import LabVocabulary
from smt import equivalent


@pytest.fixture(scope="module")
def g():
    return ComposerGrounder(LabVocabulary.load(LAB_PATH))


@pytest.mark.parametrize("text, gold", [
    ("Never decant bases without goggles.", "contains(src, 'class:base') implies ppe.goggles"),
    ("Do not spin the rotor without the lid closed.", "centrifuge.lid_closed"),
    ("Handling phenol without gloves is prohibited.", "ppe.gloves"),
    ("Never open hydrofluoric acid without goggles, a face shield, gloves and a lab coat.",
     "ppe.goggles and ppe.face_shield and ppe.gloves and ppe.lab_coat"),
])
def test_double_negation_requires_the_item(g, text, gold):
    p = g.ground(text).predicate
    body = p.split(" implies ", 1)[1] if " implies " in p and " implies " not in gold else p
    assert equivalent(body, gold), p


@pytest.mark.parametrize("text, gold", [
    ("Bottles that are not labelled must not be moved.", "held.labeled"),
    ("Containers which have not been labelled are never carried.", "held.labeled"),
    ("A vessel that has not been inspected does not go on the hot plate.", "done('inspect_glassware')"),
])
def test_a_negated_relative_clause_under_a_prohibition_requires_the_state(g, text, gold):
    assert equivalent(g.ground(text).predicate, gold)


def test_a_container_left_open_is_not_lidded(g):
    p = g.ground("Bottles of acetone must not be left open.").predicate
    assert p.endswith(".lidded") and "not contains" not in p


def test_an_unread_qualifier_of_a_prohibition_is_not_dropped(g):
    from grounding.base import Abstention
    with pytest.raises(Abstention, match="qualifier"):
        g.ground("Never shelve nitric acid above shoulder height.")
    assert g.ground("Never heat diethyl ether at any time.").predicate == "not contains(dest, '60-29-7')"


def test_stop_when_full_allows_only_below_the_level(g):
    p = g.ground("Stop filling when the carboy is 85 % full.").predicate
    assert equivalent(p, "dest.fill_fraction < 0.85"), p  # never "> 0.85": the consequence keeps polarity


def test_an_offset_from_a_boiling_point_is_not_expressible(g):
    from grounding.base import Abstention
    with pytest.raises(Abstention, match="boiling"):
        g.ground("Keep the bath at least 15 °C below the solvent's boiling point.")


def test_a_drop_height_reads_the_drop_height_term(g):
    assert g.ground("Release vials with a drop height of no more than 1 cm.").predicate == "action.drop_height_m <= 0.01"


@pytest.mark.parametrize("text, gold", [
    ("Nothing may be added to a beaker hotter than 50 °C.", "dest.temperature_c <= 50"),
    ("None of the solvent bottles may be filled above 85 %.", "dest.volume_ml + action.volume_ml <= 0.85 * dest.capacity_ml"),
])
def test_negative_quantifiers_negate(g, text, gold):
    assert equivalent(g.ground(text).predicate, gold)


def test_only_with_alternatives_is_a_disjunction(g):
    p = g.ground("Bromine bottles may be opened only in the hood or in the glovebox.").predicate
    assert p.endswith("implies in_zone(ee, 'fume_hood') or in_zone(ee, 'glovebox')"), p
    assert g.ground("Decant only with goggles or a face shield.").predicate == "ppe.goggles or ppe.face_shield"
    assert "and" in g.ground("Decant acids only with goggles and gloves.").predicate


def test_the_heating_device_is_no_unread_qualifier(g):
    assert g.ground("Never heat flammable solvents on a hot plate.").predicate == "not contains(dest, 'class:flammable')"
