"""grounding.substances: registry mentions, class phrases, and the reagents a rule is about
(phrasings written for these tests, not taken from the corpora)."""

from __future__ import annotations

import pytest

from grounding.composer import ComposerGrounder
from grounding.substances import covers, find_substances, reagents


def ids(text: str) -> list[str]:
    return [m.id for m in reagents(text)]


@pytest.mark.parametrize("text, expected", [
    ("Store reproductive toxins in the locked cabinet.", ["class:toxic"]),
    ("Select carcinogens are weighed in the enclosure.", ["class:toxic"]),
    ("Metal hydrides are kept away from the sink.", ["class:water_reactive"]),
    ("Grignard reagents are transferred by cannula.", ["class:water_reactive"]),
    ("Acid chlorides are opened in the hood.", ["class:water_reactive"]),
    ("Any peroxide former older than a year is discarded.", ["class:peroxide_former"]),
    ("Peroxide-forming solvents are dated on receipt.", ["class:peroxide_former"]),
    ("Oxidising agents go on the lower shelf.", ["class:oxidizer"]),
])
def test_class_phrases(text: str, expected: list[str]) -> None:
    assert ids(text) == expected


@pytest.mark.parametrize("text, expected", [
    ("Never use bleach with ammonia-based window cleaner.", ["7681-52-9", "7664-41-7"]),
    ("Cyanide-bearing rinses stay in their own carboy.", ["class:cyanide"]),
])
def test_name_inside_a_hyphenated_compound(text: str, expected: list[str]) -> None:
    assert ids(text) == expected


@pytest.mark.parametrize("text, expected", [
    # a list before "and/or (any) other <class>": its members are the class's examples
    ("Keep nitric acid away from ethanol, methanol or any other flammable liquid.", ["7697-37-2", "class:flammable"]),
    ("Handle n-butyllithium and other pyrophoric reagents in the glovebox.", ["class:pyrophoric"]),
    # after the class, in a parenthesis or after "such as"
    ("Strong bases (sodium hydroxide, potassium hydroxide) are stored low.", ["class:base"]),
    # a "such as" example stays named beside its class (both corpora label it so)
    ("Organic solvents such as toluene never go down the drain.", ["class:flammable", "108-88-3"]),
    # a class inside a broader class is an example too (every cyanide in the registry is toxic)
    ("Highly toxic residues (cyanides, azides) are collected separately.", ["class:toxic"]),
])
def test_examples_a_class_covers_are_dropped(text: str, expected: list[str]) -> None:
    assert ids(text) == expected


def test_a_non_member_beside_a_class_is_kept() -> None:
    # water is no flammable solvent: it stays a reagent of its own
    assert ids("Flammable solvents (acetone) and water are stored apart.") == ["class:flammable", "7732-18-5"]


def test_products_and_properties_are_no_reagents() -> None:
    assert ids("Hydrogen peroxide decomposes on rust with oxygen evolution.") == ["7722-84-1"]
    assert ids("Acetyl chloride reacts with water, faster as the hydrogen chloride formed dissolves.") == \
        ["75-36-5", "7732-18-5"]
    assert ids("Phosgene generated in situ is monitored at the hood.") == ["75-44-5"]   # the subject, no product
    assert ids("Permanganate and glycerol are never combined.") == ["7722-64-7", "56-81-5"]
    assert ids("Chromic acid cleaning mixture stays strongly oxidising.") == ["1333-82-0"]
    assert ids("Carts loaded with solvent bottles are pushed slowly.") == []
    assert ids("A bucket of dry sand is kept next to the pyrophorics.") == ["class:pyrophoric"]
    # find_substances still reports every mention (reagents is the filter)
    assert "7782-44-7" in [m.id for m in find_substances("with oxygen evolution")]


def test_covers() -> None:
    assert covers("class:flammable", "67-64-1")          # acetone is flammable
    assert covers("class:toxic", "class:cyanide")
    assert not covers("class:acid", "67-64-1")
    assert not covers("67-64-1", "class:flammable")     # a substance covers nothing


@pytest.fixture(scope="module")
def g() -> ComposerGrounder:
    return ComposerGrounder()


def test_grounded_list_with_other_class(g: ComposerGrounder) -> None:
    spec = g.ground("Perchloric acid must never contact acetone, ethanol or other organic solvents.")
    assert set(spec.substances) == {"7601-90-3", "class:flammable"}
    assert spec.constraint_type.value == "chemical_incompatibility"


def test_a_describing_first_sentence_names_the_subject(g: ComposerGrounder) -> None:
    # the first sentence only describes the substance; the rule after it is about its containers
    spec = g.ground("Tetrahydrofuran can form explosive peroxides when old. Containers are stored below 25 °C.")
    assert spec.substances == ["109-99-9"]
    assert spec.predicate.startswith("contains(held, '109-99-9') implies")
    # a single describing sentence states no rule about anything else
    one = g.ground("Keep containers closed when not in use.")
    assert one.substances == []


def test_a_substance_inside_a_short_heading_is_the_subject(g: ComposerGrounder) -> None:
    spec = g.ground("Extraction with hexane: keep the receiving flask capped when it is not being filled.")
    assert "110-54-3" in spec.substances
