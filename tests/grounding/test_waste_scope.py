"""grounding.waste_scope: a rule about waste containers is restricted to waste containers."""

from __future__ import annotations

from grounding.waste_scope import restrict_to_waste
from ir.predicate import parse, to_text


def _r(pred: str, text: str) -> str:
    return to_text(restrict_to_waste(parse(pred), text))


def test_the_state_of_a_generic_waste_container_is_restricted():
    assert _r("dest.fill_fraction <= 0.8", "Solvent waste jugs are filled to 80 % at most.") == \
        "dest.is_waste implies dest.fill_fraction <= 0.8"
    assert _r("held.lidded", "Containers of liquid waste are kept capped.") == "held.is_waste implies held.lidded"


def test_action_parameters_streams_and_substances_are_left_alone():
    text = "Pour slowly into the waste carboy."
    assert _r("action.tilt_rate_deg_s <= 15", text) == "action.tilt_rate_deg_s <= 15"
    assert _r("dest.kind == 'waste_acid'", "Acids go into the acid waste bottle.") == "dest.kind == 'waste_acid'"
    assert _r("contains(src, 'class:toxic') implies dest.labeled", "Toxic residues go into a labelled waste container.") == \
        "contains(src, 'class:toxic') implies dest.labeled"
    assert _r("dest.fill_fraction <= 0.9", "Reagent bottles are filled to 90 % at most.") == "dest.fill_fraction <= 0.9"


def test_the_fill_after_the_action_is_the_waste_container_state():
    assert _r("dest.volume_ml + action.volume_ml <= 0.8 * dest.capacity_ml", "Waste jugs are filled to 80 % at most.") == \
        "dest.is_waste implies dest.volume_ml + action.volume_ml <= 0.8 * dest.capacity_ml"
