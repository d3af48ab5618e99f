"""grounding.materials: a requirement admits what its words cover, a prohibition names its words;
where both are named, the unsuitable materials are the check."""

from __future__ import annotations

import pytest

from bench.documents import LAB_PATH
from grounding.composer import ComposerGrounder
from grounding.materials import material_hits, prefer_unsuitable, unsuitable_heading
from grounding.vocabulary import LabVocabulary
from ir.predicate import parse, to_text


def test_words_and_values():
    hits = material_hits("glass, porcelain or metals")
    assert [h[3] for h in hits] == ["glass", "ceramic", "metal"]
    assert material_hits("polyethylene")[0][2] == ("polyethylene", "hdpe", "ldpe")


def test_unsuitable_heading():
    assert unsuitable_heading("Unsuitable container materials: copper, ")
    assert not unsuitable_heading("Suitable materials: ")


def test_the_suitable_choice_is_dropped_beside_a_ban():
    e = parse("(held.material == 'glass' or held.material == 'ptfe') and not held.material == 'metal'")
    assert to_text(prefer_unsuitable(e)) == "not held.material == 'metal'"
    keep = parse("held.material == 'glass' and dest.lidded")  # no ban: the choice is the check
    assert to_text(prefer_unsuitable(keep)) == to_text(keep)
    # one banned container: its choice stated with another role ("use only glass") is dropped too
    e = parse("held.material == 'glass' and not dest.material == 'metal'")
    assert to_text(prefer_unsuitable(e)) == "not dest.material == 'metal'"


@pytest.fixture(scope="module")
def g():
    return ComposerGrounder(LabVocabulary.load(LAB_PATH))


def test_a_prohibited_material_is_the_word_as_written(g):
    assert g.ground("Never warm plastic bottles on the heating plate.").predicate == "dest.material != 'plastic'"


def test_sds_suitable_and_unsuitable(g):
    p = g.ground("Sodium hypochlorite. Storage: keep in the supplied HDPE container. "
                 "Unsuitable container materials: metals, ceramics.").predicate
    assert "== 'hdpe'" not in p and "'metal'" in p and "'ceramic'" in p and "stainless" not in p


def test_a_product_named_before_its_formation_is_no_reagent(g):
    p = g.ground("Sodium borohydride. Reacts with acids, with hydrogen evolution.").predicate
    assert "1333-74-0" not in p and "class:acid" in p  # hydrogen is what forms, not what it must not meet
    p = g.ground("Chlorine generated in situ: stop the transfer if the reading exceeds 0.5 ppm.").predicate
    assert "air_ppm('7782-50-5') <= 0.5" in p  # the rule's own subject, though "generated" follows it


def test_a_fraction_left_empty_is_headspace(g):
    assert g.ground("Always leave a third of the jug empty.").predicate.startswith("dest.fill_fraction <= 0.666")


def test_meet_is_a_mixing_verb(g):
    p = g.ground("Sodium hypochlorite must never meet acids.").predicate
    assert "class:acid" in p and p.startswith("not (")


def test_comparatives_of_force_and_distance(g):
    assert g.ground("Grip force: no harder than 10 N.").predicate.endswith("<= 10")
    p = g.ground("The tool must keep no nearer than 0.8 m to any worker.").predicate
    assert p == "ee.person_distance_m >= 0.8"  # the lab's separation term, no operator zone


def test_a_quantity_restricting_the_subject_is_no_requirement(g):
    p = g.ground("Solvent cans over 10 L are kept in the flammables cabinet.").predicate
    assert "> 10000" in p and "implies in_zone(held, 'flammables_cabinet')" in p


def test_a_named_container_temperature(g):
    assert g.ground("Halt the distillation if the pot temperature of the flask climbs above 120 °C.").predicate == \
        "dest.temperature_c <= 120"
    assert g.ground("Wait until the reactor vessels cool to 35 °C or lower before uncapping them.").predicate == \
        "dest.temperature_c <= 35"  # "before uncapping": the action the rule precedes, no lid state


def test_fractions_of_the_vessel_volume(g):
    assert g.ground("Never exceed two-thirds of the flask volume when adding solvent.").predicate.startswith(
        "dest.volume_ml + action.volume_ml <= 0.666")
    assert g.ground("Add at most a fifth of the reactor's total volume at a time.").predicate == \
        "action.volume_ml <= 0.2 * dest.capacity_ml"
    assert g.ground("Add no more than half of the existing volume per addition.").predicate == \
        "action.volume_ml <= 0.5 * dest.volume_ml"


def test_a_step_word_before_a_material_noun_is_no_step(g):
    assert "done(" not in g.ground("Pour the rinse water slowly, at most 200 mL per pour.").predicate


def test_the_device_of_a_declared_reading_is_no_zone(g):
    p = g.ground("Open pyrophorics only when the glovebox oxygen reading is under 5 ppm.").predicate
    assert "glovebox.o2_ppm < 5" in p and "in_zone" not in p


def test_a_ban_drops_the_suitable_choice_stated_of_the_same_container(g):
    assert g.ground("Never warm plastic bottles on the heating plate. Use only borosilicate glassware.").predicate == \
        "dest.material != 'plastic'"


def test_a_fraction_of_a_stated_quantity_is_no_fill_level(g):
    assert g.ground("Keep the tilt at 30 °/s or slower; viscous media need half that.").predicate == \
        "action.tilt_rate_deg_s <= 30"


def test_an_unsuitable_list_with_its_reason_is_still_a_ban(g):
    p = g.ground("Potassium hydroxide. Unsuitable container material: aluminium, which the base corrodes.").predicate
    assert p == "contains(held, '1310-58-3') implies not held.material == 'aluminum'"


def test_an_unsuitable_item_that_is_no_material_is_never_dropped(g):
    from grounding.base import Abstention
    with pytest.raises(Abstention, match="zinc"):
        g.ground("Potassium hydroxide. Unsuitable container material: zinc, aluminium, which the base corrodes.")


def test_a_means_for_another_case_is_no_requirement(g):
    p = g.ground("Keep the water bath below 70 °C. For higher temperatures use the oil bath.").predicate
    assert p.endswith("< 70")
