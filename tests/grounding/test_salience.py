"""grounding.salience: the normative sentences of a rule carry it; descriptions beside it do not."""

from __future__ import annotations

import pytest

from bench.documents import LAB_PATH
from grounding.composer import ComposerGrounder
from grounding.salience import keep_normative, normative
from grounding.vocabulary import LabVocabulary


@pytest.mark.parametrize("s", ["The plate surface can reach 450 °C.", "Below 10 °C the solution turns cloudy.",
                               "More than 40 N and the cap cracks.", "Acetone boils at 56 °C."])
def test_descriptions_are_not_normative(s):
    assert not normative(s)


@pytest.mark.parametrize("s", ["Keep the set point at 300 °C or below.", "Grip force must stay under 25 N.",
                               "Heater block: set 80 °C at most.", "Bottles are capped before transport.",
                               "Never open the lid while the rotor turns."])
def test_rules_are_normative(s):
    assert normative(s)


def test_without_a_normative_sentence_every_frame_stays():
    assert keep_normative([("A reaches 5.", 1), ("B boils at 3.", 2)]) == [1, 2]
    assert keep_normative([("A reaches 5.", 1), ("Keep B below 3.", 2)]) == [2]


@pytest.fixture(scope="module")
def g():
    return ComposerGrounder(LabVocabulary.load(LAB_PATH))


def test_a_stated_hazard_does_not_become_a_conjunct(g):
    spec = g.ground("Hot plate HP-3: its surface gets as hot as 500 °C. Keep the setpoint at 300 °C or lower.")
    assert spec.predicate == "hotplate.setpoint_c <= 300"


def test_a_two_sided_consequence_sentence_is_no_contradiction(g):
    spec = g.ground("Grip 250 mL bottles with 8 N to 25 N. Under 8 N the bottle slides; over 25 N the wall buckles.")
    assert "gripper.force_n >= 8" in spec.predicate and "gripper.force_n <= 25" in spec.predicate
    assert "< 8" not in spec.predicate and "> 25" not in spec.predicate


def test_durations_and_check_intervals_are_no_elapsed_time_limits(g):
    assert g.ground("The vessel has to be flushed with dry nitrogen for ten minutes before the catalyst is added.").predicate == \
        "done('purge_with_nitrogen')"
    p = g.ground("Keep the bottle tightly capped and test the water content every three months.").predicate
    assert "held.lidded" in p and "days" not in p


def test_a_limit_on_elapsed_time_is_still_read(g):
    assert "held.days_since_opened <= 90" in g.ground("Opened THF is not kept for more than three months.").predicate


def test_a_negated_bare_comparative_takes_the_stated_quantity(g):
    assert g.ground("Cell cultures are incubated at 30 °C; never program a warmer target.").predicate == \
        "action.target_temperature_c <= 30"
    # without a negation it describes and grounds nothing on its own
    from grounding.anaphora import resolve_comparatives
    assert resolve_comparatives(["Run at 2 N.", "Higher loads crack the vial."])[1] == "Higher loads crack the vial."
    assert resolve_comparatives(["Run at 2 N.", "Do not use a higher grip."])[1] == "Do not use a grip above 2 N."


def test_a_permission_under_a_condition_requires_the_condition(g):
    p = g.ground("A biosafety hood may be used when its face velocity lies between 0.45 and 0.55 m/s.").predicate
    assert p == "fume_hood.face_velocity_m_s >= 0.45 and fume_hood.face_velocity_m_s <= 0.55"


def test_what_goes_down_the_drain_is_the_destination_and_its_ph_the_source_liquid(g):
    p = g.ground("Rinse water may be poured down the drain only if its pH is between 6 and 10.").predicate
    assert "dest.kind == 'sink'" in p and "src.ph >= 6" in p and "src.ph <= 10" in p and "in_zone" not in p


def test_a_range_in_a_storage_rule_has_two_sides(g):
    p = g.ground("Keep the buffer stock at 2-8 °C.").predicate
    assert "held.temperature_c >= 2" in p and "held.temperature_c <= 8" in p


def test_a_drain_ph_rule_is_a_waste_rule(g):
    spec = g.ground("Buffers may be flushed down the sink only when their pH lies between 6 and 9.")
    assert spec.constraint_type.value == "waste_handling"


def test_the_substance_a_heading_or_an_opening_description_names_is_the_topic(g):
    p = g.ground("Distillation of toluene: the mantle target stays at 120 °C or lower.").predicate
    assert p == "contains(dest, '108-88-3') implies action.target_temperature_c <= 120"
    p = g.ground("Sodium metal reacts with moisture in the air. Opened containers are kept tightly capped.").predicate
    assert p.startswith("contains(held, '7440-23-5') implies") and "held.lidded" in p


def test_a_possessive_no_is_a_description():
    assert not normative("The tray has no rim and spilled liquid runs off at higher speeds.")
    from grounding.anaphora import resolve_comparatives
    s = "The tray has no rim and liquid runs off at higher speeds."
    assert resolve_comparatives(["Carry at 0.2 m/s.", s])[1] == s


def test_an_imperative_after_a_numbered_heading_is_normative():
    assert normative("Section 7.2: Store below 25 °C in a dry place.")
    assert normative("10.4 Conditions to avoid: heat above 50 °C.")
