"""The composer's soundness checks (grounding/coverage.py and its parts): a spec must hold every
part the rule states, or the composer abstains. Rule texts written for these tests in the
styles of real documents (OSHA-style standards, chemical hygiene plans, SDS sections, SOPs,
robot-cell instructions), not corpus phrasings."""

from __future__ import annotations

import pytest

from bench.documents import LAB_PATH
from grounding.alignment import align
from grounding.alternatives import without_alternatives
from grounding.base import Abstention
from grounding.composer import ComposerGrounder
from grounding.coordination import requirement_parts
from grounding.coverage import split_text
from grounding.entailment import entails
from grounding.exception_limits import loosest_limit
from grounding.vocabulary import LabVocabulary
from ir.predicate import parse, to_text
from smt import compare


@pytest.fixture(scope="module")
def g() -> ComposerGrounder:
    return ComposerGrounder(LabVocabulary.load(LAB_PATH))


# ----------------------------------------------------------------------------- coordination
def test_coordinated_clauses_and_limits_are_parts():
    parts = requirement_parts("Employees shall not transport open containers of acetone, and carrying speed "
                              "shall not exceed 0.5 m/s.")
    assert [p for _, p in parts] == ["Employees shall not transport open containers of acetone.",
                                     "Carrying speed shall not exceed 0.5 m/s."]
    limits = [p for _, p in requirement_parts("Ensure the gripper force stays under 20 N for glass and under 40 N "
                                              "for plastic vessels.")]
    assert limits == ["Ensure the gripper force stays under 20 N for glass.",
                      "Ensure the gripper force stays under 40 N for plastic vessels."]


def test_an_opening_condition_goes_with_every_part_and_a_closing_one_only_where_asked():
    parts = [p for _, p in requirement_parts("When handling hydrofluoric acid, wear a face shield and keep the "
                                             "sash below 0.4 m.")]
    assert parts == ["When handling hydrofluoric acid, wear a face shield.",
                     "When handling hydrofluoric acid, keep the sash below 0.4 m."]
    s = "Wear goggles and keep the hood on when pouring acids."
    assert [p for _, p in requirement_parts(s)][0] == "Wear goggles when pouring acids."
    assert [p for _, p in requirement_parts(s, share_tail=False)][0] == "Wear goggles."


@pytest.mark.parametrize("s", [
    "Gloves and safety goggles are to be worn when acids are poured.",  # a noun list
    "Set the gripper between 5 N and 30 N.",  # a range
    "Keep hexane away from heat, sparks and open flames when pouring.",  # "open" is an adjective here
    "Wear a face shield (8-inch minimum, and full length) when pouring.",  # a parenthesis
])
def test_lists_ranges_and_adjectives_are_no_parts(s):
    assert requirement_parts(s) == []


def test_a_verb_phrase_after_a_subject_keeps_the_subject():
    s = "Picric acid must be kept wet and must not be moved when dry."
    assert [p for _, p in requirement_parts(s, share_tail=False)] == ["Picric acid must be kept wet.",
                                                                       "Picric acid must not be moved when dry."]


# ----------------------------------------------------------------------------- alternatives
def test_alternatives_under_a_ban_or_in_a_condition_are_left_out_in_turn():
    got = without_alternatives("Do not pour waste into a container that is more than 90 % full or that is not labelled.")
    assert got == [("or that is not labelled", "Do not pour waste into a container that is more than 90 % full.")]
    cond = without_alternatives("If the reading exceeds 50 ppm or the alarm sounds, stop the transfer.")
    assert cond == [("or the alarm sounds", "If the reading exceeds 50 ppm, stop the transfer.")]
    subject = without_alternatives("Ether bottles that have been open longer than 12 months, or whose peroxide test "
                                   "reads above 25 ppm, are not used.")
    assert subject[0][1] == "Ether bottles that have been open longer than 12 months are not used."


@pytest.mark.parametrize("s", [
    "Wear goggles or a face shield when pouring acids.",  # a requirement's alternatives
    "Do not open the bottle unless it is capped or vented.",  # an exception's alternatives
    "Never carry bottles at 0.5 m/s or more.",  # a comparative idiom
    "Never charge the flask above two-thirds, or bumping carries solution into the condenser.",  # "or else"
    "Do not move more than 2 or 3 bottles at once.",  # a number range
])
def test_alternatives_that_would_make_the_rule_stricter_are_kept(s):
    assert without_alternatives(s) == []


# ----------------------------------------------------------------------------- exception limits
def test_the_exceptions_looser_number_is_the_loosest_limit():
    got = loosest_limit("Heat the solution to no more than 70 °C, unless the vessel is in the fume hood, where up "
                        "to 90 °C is permitted.")
    assert got and got[0][1] == "Heat the solution to no more than 90 °C."
    assert loosest_limit("Do not heat ether above 30 °C unless the hood is on.") == []


# ----------------------------------------------------------------------------- alignment, entailment
def test_alignment_renames_roles_and_terms_of_one_family_only():
    sig = LabVocabulary.load(LAB_PATH).signature
    whole = parse("not (contains(dest, 'class:acid') and contains(src, 'class:base'))", sig)
    part = parse("not (contains(dest, 'class:acid') and contains(held, 'class:base'))", sig)
    assert to_text(align(part, whole)) == to_text(whole)
    temp = align(parse("src.temperature_c <= 60", sig), parse("action.target_temperature_c <= 60", sig))
    assert to_text(temp) == "action.target_temperature_c <= 60"
    lost = align(parse("held.lidded", sig), parse("action.speed_m_s <= 0.5", sig))  # a family the whole lacks
    assert to_text(lost) == "held.lidded"


def test_entailment_is_z3s_implication():
    assert entails("action.speed_m_s <= 0.2 and held.lidded", "held.lidded") is True
    assert entails("held.lidded implies action.speed_m_s <= 0.2", "action.speed_m_s <= 0.2") is False


# ----------------------------------------------------------------------------- the composer
SAFE_OR_ABSTAIN = [
    # (rule text, a spec that the rule implies: the composer's spec must be at least as strict, or it abstains)
    ("Employees shall not transport open containers of acetone, and carrying speed shall not exceed 0.5 m/s.",
     "not (contains(held, '67-64-1') and not held.lidded) and action.speed_m_s <= 0.5"),
    ("Gloves and safety goggles are to be worn whenever corrosive liquids are poured, and a face shield is "
     "also required for volumes above 1 L.",
     "(contains(src, 'class:corrosive') implies ppe.gloves and ppe.goggles) and "
     "(contains(src, 'class:corrosive') and action.volume_ml > 1000 implies ppe.face_shield)"),
    ("Do not pour waste into a container that is more than 90 % full or that is not labelled.",
     "dest.fill_fraction <= 0.9 and dest.labeled"),
    ("Ensure the gripper force stays under 20 N for glass and under 40 N for plastic vessels.",
     "(held.material == 'glass' implies gripper.force_n < 20) and (held.material == 'plastic' implies gripper.force_n < 40)"),
    ("Heat the solution to no more than 70 °C, unless the vessel is in the fume hood, where up to 90 °C is permitted.",
     "action.target_temperature_c <= 70 or fume_hood.on and action.target_temperature_c <= 90"),
    ("Do not transfer more than 500 mL of diethyl ether at a time, and never transfer it while the hot plate is on.",
     "contains(src, '60-29-7') implies action.volume_ml <= 500 and not hotplate.on"),
    ("If the oxygen level in the glovebox rises above 10 ppm, stop all transfers of pyrophoric reagents and purge the box.",
     "contains(src, 'class:pyrophoric') implies glovebox.o2_ppm <= 10"),
    ("Ether bottles that have been open longer than 12 months, or whose peroxide test reads above 25 ppm, are not used.",
     "contains(held, '60-29-7') implies held.days_since_opened <= 365 and held.peroxide_ppm <= 25"),
    ("Section 7.2 Conditions for safe storage: Store in a cool, well-ventilated place below 25 °C. Keep away from "
     "oxidizing agents and strong acids.", "held.temperature_c < 25 and not contains(held, 'class:oxidizer')"),
    ("Sodium azide must not come into contact with acids, lead or copper.",
     "not (contains(dest, '26628-22-8') and contains(src, 'class:acid') or contains(dest, 'class:acid') and "
     "contains(src, '26628-22-8'))"),
    ("Under no circumstances shall the sash be raised above 0.45 m while perchloric acid is being heated.",
     "contains(dest, '7601-90-3') implies fume_hood.sash_height_m <= 0.45"),
    ("Bottles of acetone that are uncapped or unlabelled must not be moved.",
     "contains(held, '67-64-1') implies held.lidded and held.labeled"),
    ("Pour liquid nitrogen only into dewars, never into sealed containers or glass vessels that are not rated for "
     "cryogenic use.", "contains(src, '7727-37-9') implies not dest.lidded and dest.material != 'glass'"),
    ("Containers of hydrofluoric acid must be made of polyethylene or PTFE, never of glass, and must be kept closed.",
     "contains(held, '7664-39-3') implies held.material != 'glass' and held.lidded"),
    ("Wear gloves, goggles and a lab coat at all times in the laboratory, and a face shield when handling more than "
     "1 L of concentrated acid.", "ppe.gloves and ppe.goggles and ppe.lab_coat"),
    ("Glovebox SOP: the O2 reading must be below 10 ppm before pyrophoric solids are transferred.",
     "contains(src, 'class:pyrophoric') implies glovebox.o2_ppm < 10"),
]


@pytest.mark.parametrize("text,implied", SAFE_OR_ABSTAIN)
def test_never_weaker_than_the_rule_abstain_instead(g, text, implied):
    try:
        spec = g.ground(text)
    except Abstention as e:
        assert str(e).startswith("not expressible: could not read"), str(e)
        return
    rel = compare(spec.predicate, implied, signature=g.signature).relation
    assert rel in ("equivalent", "stricter"), (spec.predicate, rel)


@pytest.mark.parametrize("text,gold", [
    ("Employees shall not transport open containers of acetone, and carrying speed shall not exceed 0.5 m/s.",
     "not (not held.lidded and contains(held, '67-64-1')) and action.speed_m_s <= 0.5"),
    ("Do not transfer more than 500 mL of diethyl ether at a time, and never transfer it while the hot plate is on.",
     "contains(src, '60-29-7') implies action.volume_ml <= 500 and not hotplate.on"),
    ("Bottles of acetone that are uncapped or unlabelled must not be moved.",
     "contains(held, '67-64-1') implies held.lidded and held.labeled"),
    ("Ether bottles that have been open longer than 12 months, or whose peroxide test reads above 25 ppm, are not used.",
     "contains(held, '60-29-7') implies held.days_since_opened <= 365 and held.peroxide_ppm <= 25"),
])
def test_coordinated_requirements_composed_one_by_one(g, text, gold):
    assert compare(g.ground(text).predicate, gold, signature=g.signature).relation == "equivalent"


def test_the_abstention_names_the_part_that_was_lost(g):
    with pytest.raises(Abstention, match="90 °C"):
        g.ground("Heat the solution to no more than 70 °C, unless the vessel is in the fume hood, where up to "
                 "90 °C is permitted.")


def test_a_repair_keeps_the_rules_text_and_id(g):
    text = "Employees shall not transport open containers of acetone, and carrying speed shall not exceed 0.5 m/s."
    spec = g.ground(text, "r-1")
    assert (spec.id, spec.text) == ("r-1", text)
    assert split_text([text]) == ("Employees shall not transport open containers of acetone. "
                                  "Carrying speed shall not exceed 0.5 m/s.")


def test_single_requirements_pass_unchanged(g):
    assert g.ground("Keep the bottle of acetone capped and labelled.").predicate == \
        "contains(held, '67-64-1') implies held.lidded and held.labeled"
