"""Composer mechanisms for phrasings of real documents (issue 12), each tested with rule texts
written for these tests (OSHA-style standards, chemical hygiene plans, SDS sections, SOPs,
robot-cell instructions): predicates compared by SMT equivalence with the intended spec."""

from __future__ import annotations

import pytest

from bench.documents import LAB_PATH
from grounding.base import Abstention
from grounding.composer import ComposerGrounder
from grounding.retest import renewable_age_limit
from grounding.vocabulary import LabVocabulary
from ir.predicate import parse, to_text
from smt import compare


@pytest.fixture(scope="module")
def g() -> ComposerGrounder:
    return ComposerGrounder(LabVocabulary.load(LAB_PATH))


def _same(g: ComposerGrounder, text: str, gold: str) -> None:
    got = g.ground(text).predicate
    assert compare(got, gold, signature=g.signature).relation == "equivalent", got


@pytest.mark.parametrize("text,gold", [
    # a state in a relative clause before the ban describes the object
    ("Bottles of acetone that are uncapped must not be moved.", "contains(held, '67-64-1') implies held.lidded"),
    # one-word descriptors joined by "or": either describes it
    ("Uncapped or unlabelled bottles must not be moved.", "held.lidded and held.labeled"),
    # alternatives of a banned subject, enclosed in commas: both ranges are banned
    ("Ether bottles that have been open longer than 12 months, or whose peroxide test reads above 25 ppm, are not used.",
     "contains(held, '60-29-7') implies held.days_since_opened <= 365 and held.peroxide_ppm <= 25"),
    # a sentence-initial negative adverbial negates the limit
    ("Under no circumstances shall the sash be raised above 0.45 m.", "fume_hood.sash_height_m <= 0.45"),
    # a heading that is a rule of its own does not negate the limit after its colon
    ("Do not pour hot liquids: the source vessel must be below 50 °C.", "src.temperature_c < 50"),
    # a requirement "for volumes above 1 L" restricts it
    ("A face shield is also required for volumes above 1 L.", "action.volume_ml > 1000 implies ppe.face_shield"),
    # the test renews a shelf life; "after N months" is a passed time
    ("Opened containers of diethyl ether should be disposed of or tested within six months.",
     "contains(held, '60-29-7') implies held.days_since_opened <= 180 or done('check_peroxides')"),
    # a metal part of a device is no substance
    ("Do not exceed 12,000 rpm with the aluminium rotor.", "centrifuge.rpm <= 12000"),
    # equipment properties ("flame-resistant") are no states
    ("Transfers of pyrophoric reagents: flame-resistant lab coat, face shield and gloves.",
     "contains(src, 'class:pyrophoric') implies ppe.lab_coat and ppe.face_shield and ppe.gloves"),
    # a people word that names who acts is no zone; one that is present in the cell is
    ("Staff handling phenol wear neoprene gloves.", "contains(src, '108-95-2') or contains(dest, '108-95-2') implies ppe.gloves"),
    ("The end-effector speed is limited to 0.1 m/s whenever an operator is inside the cell.",
     "in_zone(ee, 'operator_zone') implies ee.speed_m_s <= 0.1"),
    # a negation inside an exception that the ban requires
    ("Pouring of flammable liquids is not permitted unless the fume hood is running and no ignition source is present.",
     "contains(src, 'class:flammable') implies fume_hood.on and not hotplate.on"),
    # an amount in the subject says what the rule applies to
    ("Transfers exceeding 1 L must be performed with the fume hood running.", "action.volume_ml > 1000 implies fume_hood.on"),
    # bullets are sentences
    ("• Never exceed 100 mL per pour when dispensing bromine. • Bromine bottles are opened only in the fume hood.",
     "contains(src, '7726-95-6') implies action.volume_ml <= 100 and fume_hood.on"),
])
def test_document_phrasings(g, text, gold):
    _same(g, text, gold)


def test_a_keep_away_rule_without_its_subject_abstains(g):
    with pytest.raises(Abstention, match="kept away"):
        g.ground("Conditions for safe storage: Keep away from oxidizing agents and strong acids.")
    _same(g, "Keep acetone away from oxidizers.",
          "not (contains(dest, '67-64-1') and contains(held, 'class:oxidizer') or "
          "contains(dest, 'class:oxidizer') and contains(held, '67-64-1'))")


def test_a_singular_metal_in_an_incompatibility_list_is_read_or_abstains(g):
    with pytest.raises(Abstention, match="'lead'"):
        g.ground("Sodium azide must not come into contact with acids, lead or copper.")


def test_renewable_age_limit_only_with_the_test_offered():
    sig = LabVocabulary.load(LAB_PATH).signature
    e = parse("contains(held, '60-29-7') implies held.days_since_opened <= 180", sig)
    assert to_text(renewable_age_limit(e, "tested or discarded within six months")) == \
        "contains(held, '60-29-7') implies held.days_since_opened <= 180 or done('check_peroxides')"
    assert renewable_age_limit(e, "discarded within six months") == e
