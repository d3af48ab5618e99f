"""grounding.scope: SPEC's scope conventions on grounded rules (phrasings written for these tests)."""

from __future__ import annotations

import pytest

from grounding.composer import ComposerGrounder
from grounding.concepts import VERBS, hits
from grounding.scope import conventional
from ir.predicate import parse

ORDER = ("pick", "place", "pour", "transfer", "mix", "heat", "stir", "shake", "open", "close", "press", "move",
         "transport", "dispose", "store", "clean", "weigh")


@pytest.fixture(scope="module")
def g() -> ComposerGrounder:
    return ComposerGrounder()


def tags(g: ComposerGrounder, text: str) -> set[str]:
    return {t.value for t in g.ground(text).scope}


def test_mixing_rule_governs_pour_transfer_mix(g: ComposerGrounder) -> None:
    # "heated" and "stirring" describe the hazard, they are no further governed actions
    assert tags(g, "Chloroform must never be combined with sodium hydroxide; stirring the heated "
                   "mixture makes it react violently.") == {"pour", "transfer", "mix"}


def test_mixing_into_waste_is_dispose_pour_mix(g: ComposerGrounder) -> None:
    assert tags(g, "Never add acetone to the nitric acid waste bottle.") == {"dispose", "pour", "mix"}


def test_speed_of_a_named_action_is_not_carrying() -> None:
    out = conventional("velocity_limit", ["pour", "move", "transport"], {"pour"}, parse("action.speed_m_s <= 0.05"),
                       "While pouring, keep the wrist speed under 5 cm/s.", ORDER)
    assert out == ["pour"]
    carried = conventional("velocity_limit", ["pour", "move", "transport"], {"pour"}, parse("action.speed_m_s <= 0.05"),
                           "Bottles are carried at 5 cm/s while pouring is under way.", ORDER)
    assert carried == ["pour", "move", "transport"]


def test_contents_temperature_governs_heating(g: ComposerGrounder) -> None:
    assert "heat" in tags(g, "Keep sodium borohydride solutions under 40 °C.")
    assert not {"move", "transport"} & tags(g, "Keep sodium borohydride solutions under 40 °C.")


def test_storage_place_only_when_placing_is_named() -> None:
    expr = parse("not contains(held, 'class:flammable')")
    assert conventional("storage_constraint", ["place", "store"], set(), expr,
                        "Oxidizers are never stored on the shelf that holds solvents.", ORDER) == ["store"]
    assert conventional("storage_constraint", ["place", "store"], {"place"}, expr,
                        "Oxidizers are never placed on the shelf that holds solvents.", ORDER) == ["place", "store"]


def test_device_and_process_verbs(g: ComposerGrounder) -> None:
    # starting a pump operates it (press); a digestion heats
    assert ("press",) in [v for _, _, v in hits("Start the pump only after the trap is charged.", VERBS)]
    assert ("press",) not in [v for _, _, v in hits("Open the cabinet before loading.", VERBS)]
    assert "heat" in tags(g, "Keep the sash below 0.4 m while the digestion is running.")
