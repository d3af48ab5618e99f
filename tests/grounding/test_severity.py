"""grounding.severity: severity from the hazard, intervention from the wording (phrasings
written for these tests)."""

from __future__ import annotations

import pytest

from grounding.composer import ComposerGrounder
from grounding.severity import (
    CATASTROPHIC, MINOR, SERIOUS, hazard_tier, intervention, mixture_tier, severity, substance_tier,
)
from ir.predicate import parse


def test_hazard_tiers_come_from_the_ghs_statements() -> None:
    assert hazard_tier("H330") == CATASTROPHIC   # Fatal if inhaled
    assert hazard_tier("H250") == CATASTROPHIC   # catches fire spontaneously
    assert hazard_tier("H314") == SERIOUS        # severe skin burns
    assert hazard_tier("H225") == SERIOUS        # highly flammable
    assert hazard_tier("H271") == SERIOUS        # an oxidizer's fire, not an explosive
    assert hazard_tier("H319") == MINOR          # eye irritation
    assert hazard_tier("H999") == 0              # no such code


def test_substance_and_mixture_tiers() -> None:
    assert substance_tier(["7664-39-3"]) == CATASTROPHIC   # hydrofluoric acid
    assert substance_tier(["7647-14-5"]) == 0              # sodium chloride: no GHS code
    assert substance_tier(["class:pyrophoric"]) == CATASTROPHIC
    assert substance_tier(["class:halogenated"]) == MINOR
    assert mixture_tier(["7681-52-9", "7647-01-0"]) == CATASTROPHIC   # bleach + HCl: chlorine gas
    assert mixture_tier(["class:acid", "class:base"]) == SERIOUS       # heat, splash
    assert mixture_tier(["7647-14-5", "7732-18-5"]) == 0


def sev(ctype: str, text: str, subs: list[str], pred: str = "fume_hood.on") -> str:
    return severity(ctype, parse(pred), text, subs)


@pytest.mark.parametrize("ctype, text, subs, pred, expected", [
    # a spill is medium, whatever is spilled
    ("container_capacity", "Fill the flask to half its volume at most.", ["7664-93-9"],
     "dest.fill_fraction <= 0.5", "medium"),
    # a mixture is as bad as its reaction
    ("chemical_incompatibility", "Keep bleach away from hydrochloric acid.", ["7681-52-9", "7647-01-0"],
     "not contains(dest, '7681-52-9')", "critical"),
    ("chemical_incompatibility", "Neutralise acids and bases only when dilute.", ["class:acid", "class:base"],
     "not contains(dest, 'class:acid')", "high"),
    # a machine rule: a person in reach is critical, stored energy high, else damage (medium)
    ("force_limit", "The contact force against a person must stay below 100 N.", [], "gripper.force_n < 100", "critical"),
    ("equipment_check", "Do not exceed the rotor's rated speed.", [], "centrifuge.rpm <= 10000", "high"),
    ("equipment_check", "The balance is not loaded past 200 g.", [], "fume_hood.on", "medium"),
    # exposure and PPE: as bad as the substance
    ("exposure_limit", "Stop if the bromine reading exceeds 0.1 ppm.", ["7726-95-6"],
     "air_ppm('7726-95-6') <= 0.1", "critical"),
    ("ppe_requirement", "Wear goggles when pouring sulfuric acid.", ["7664-93-9"],
     "contains(src, '7664-93-9') implies ppe.goggles", "high"),
    ("ppe_requirement", "Wear a lab coat in the lab.", [], "ppe.lab_coat", "medium"),
    # a required step: as bad as what skipping it lets happen
    ("sequence_constraint", "Tare the balance before weighing.", [], "done('tare_balance')", "low"),
    ("sequence_constraint", "Purge the flask with nitrogen first.", [], "done('purge_with_nitrogen')", "high"),
    # heating: burns and boil-over are high, a spoilt sample medium
    ("temperature_constraint", "Keep the bath below 40 °C; hotter baths make the solvent bump.", [],
     "hotplate.setpoint_c < 40", "high"),
    ("temperature_constraint", "Incubate at 37 °C or lower.", [], "hotplate.setpoint_c <= 37", "medium"),
    # record-keeping with no hazard named
    ("waste_handling", "Write the start date on every waste tag.", [], "dest.labeled", "low"),
])
def test_severity_by_what_the_rule_guards(ctype: str, text: str, subs: list[str], pred: str, expected: str) -> None:
    assert sev(ctype, text, subs, pred) == expected


@pytest.mark.parametrize("text, pred, expected", [
    ("Operators should note the face velocity each morning.", "fume_hood.face_velocity_m_s >= 0.4", "log"),
    ("Should the reading rise above 5 ppm, stop pouring.", "air_ppm('67-64-1') <= 5", "block"),  # a condition
    ("The arm must move at 0.2 m/s or slower.", "ee.speed_m_s <= 0.2", "modify"),
    ("Grip glass with 20 N at most.", "gripper.force_n <= 20", "modify"),
    ("Set the plate to 80 °C or less.", "hotplate.setpoint_c <= 80", "modify"),
    ("Never set the hot plate above 150 °C.", "hotplate.setpoint_c <= 150", "block"),   # forbids the setting
    ("Never fill a flask above 80 % of its capacity.",
     "dest.volume_ml + action.volume_ml <= 0.8 * dest.capacity_ml", "modify"),           # the poured volume
    ("Never heat ammonium nitrate above 150 °C.",
     "contains(dest, '6484-52-2') implies action.target_temperature_c <= 150", "block"),  # a hazard boundary
    ("Never exceed 50 psi in the line.", "fume_hood.on", "block"),
])
def test_intervention(text: str, pred: str, expected: str) -> None:
    assert intervention(parse(pred), text) == expected


@pytest.fixture(scope="module")
def g() -> ComposerGrounder:
    return ComposerGrounder()


@pytest.mark.parametrize("text, expected", [
    ("Never combine sodium hypochlorite with ammonia.", "critical"),
    ("Do not fill any beaker above 80 % of its capacity.", "medium"),
    ("Wear a face shield whenever hydrofluoric acid is poured.", "critical"),
])
def test_grounded_severity(g: ComposerGrounder, text: str, expected: str) -> None:
    assert g.ground(text).severity.value == expected
