"""Severity and intervention of a grounded rule, from the hazard and the wording
(SPEC.md "Labelling conventions"; docs/grounding.md "Severity and intervention").

Severity is the worst credible outcome of breaking the rule, on four levels
(0 low, 1 medium, 2 high, 3 critical). Three kinds of evidence meet:

- the **hazard of the substances** the predicate names: each registry entry's GHS H codes,
  read through their Rev. 10 statements (`hazard_tier`: "Fatal ...", spontaneous ignition
  and explosives are *catastrophic*; toxic, corrosive, carcinogenic, flammable, oxidising
  and water-reactive statements are *serious*; any other code is *minor*), and each class
  by what it is (pyrophoric, cyanide: catastrophic; halogenated: minor; the rest serious);
- the **hazard of the mixture** (the registry's incompatibility of every pair: toxic gas,
  fire or explosion are catastrophic, heat / splash / gas serious);
- the **outcome the text names** ("can explode", "rotor failure", "splashes out"), and
  whether a **person** is at risk (a force on a hand, a person detected near the arm).

How they combine depends on what the rule guards (its constraint type; one level function
per type in `_LEVEL_BY_TYPE`, the table in docs/grounding.md): an overfill or a tilt limit
spills (medium); a mixing rule is as bad as the reaction; exposure, ventilation, PPE and
storage rules are as bad as the substance; a machine rule damages the machine (medium)
unless it names stored energy, serious harm or a person. Record-keeping and housekeeping
are low.

Intervention is the modal strength and the repair: advisory or record-keeping wording
(should, recommended, record, log) with no binding word (never, must, shall, do not) is
`log`; a bound on a parameter the shield can repair (volume, speed, force, temperature,
tilt rate) is `modify`; every other rule `block`s.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations
from typing import Callable, Iterable

from ir.predicate import ast as A
from ir.registry import default_registry
from ir.registry.ghs import ghs_statements

LOW, MEDIUM, HIGH, CRITICAL = 0, 1, 2, 3
LEVELS = ("low", "medium", "high", "critical")

# tiers of a hazard: what the worst exposure to it does
MINOR, SERIOUS, CATASTROPHIC = 1, 2, 3

_CATASTROPHIC_STATEMENT = re.compile(
    r"^fatal|catches\s+fire\s+spontaneously|\bexplosive\b|mass\s+explosion|may\s+explode|"
    r"heating\s+may\s+cause\s+(?:an\s+explosion|a\s+fire\s+or\s+explosion)|react\s+explosively", re.I)
_SERIOUS_STATEMENT = re.compile(
    r"^toxic|severe\s+skin\s+burns|serious\s+eye\s+damage|cancer|genetic\s+defects|fertility|unborn\s+child|"
    r"damage\s+to\s+organs|flammable|oxidi[sz]er|fire|allergy\s+or\s+asthma|self-heating|"
    r"releases\s+flammable\s+gas|may\s+be\s+fatal", re.I)
CLASS_TIER: dict[str, int] = {
    "pyrophoric": CATASTROPHIC, "cyanide": CATASTROPHIC,
    "toxic": SERIOUS, "corrosive": SERIOUS, "acid": SERIOUS, "base": SERIOUS, "oxidizer": SERIOUS,
    "water_reactive": SERIOUS, "peroxide_former": SERIOUS, "flammable": SERIOUS, "reducer": SERIOUS,
    "halogenated": MINOR,
}
PAIR_TIER: dict[str, int] = {"toxic_gas": CATASTROPHIC, "fire": CATASTROPHIC, "explosion": CATASTROPHIC,
                             "heat": SERIOUS, "splash": SERIOUS, "gas": SERIOUS}

# outcomes the text names
_CATASTROPHIC_TEXT = re.compile(
    r"\b(?:explo(?:de|des|ded|sion|sions|sive)|detonat\w*|fatal|death|deadly|lethal|kill\w*|"
    r"toxic\s+gas|poisonous\s+gas|asphyxia\w*|runaway)\b", re.I)
_SERIOUS_TEXT = re.compile(
    r"\b(?:burns?|injur\w*|severe|serious\w*|blind\w*|crush\w*|collision|collide\w*|shatter\w*|implo\w*|"
    r"ruptur\w*|burst\w*|rotor\s+failure|fail(?:s|ure)\b|ignit\w*|fire|flammable|fumes?|toxic\w*|corrosive|"
    r"hot\s+(?:solvent|liquid|acid|oil|glass)|eye\s+damage|penetrat\w*\s+skin)\b", re.I)
_RECORD_TEXT = re.compile(
    r"\b(?:record\w*|log(?:ged|s|book|\s+sheet)?|writ(?:e|es|ten)|document\w*|report\w*|"
    r"inventor\w*|pickup|request\w*|housekeeping|good\s+practice|tidy|neat\w*)\b", re.I)
_PERSON_TEXT = re.compile(
    r"\b(?:person|people|someone|somebody|anyone|operator'?s?\s+(?:hand|body|arm|head)|human\s+(?:body|contact)|"
    r"personnel\s+(?:inside|in\s+the\s+cell)|(?:hand|body|finger)s?\s+(?:of|in)\s+the|against\s+(?:an?\s+)?(?:operator|person))\b",
    re.I)
_STORED_ENERGY_TEXT = re.compile(
    r"\b(?:rotors?|(?:micro|ultra)?centrifug\w*|rpm|cylinders?|pressur\w*|psi|kpa|bar|vacuum|autoclave|superheat\w*|"
    r"interlock\w*|guard\s+door|light\s+curtain|e-?stop|emergency\s+stop|implo\w*|rated|"
    r"(?:sealed|closed|stoppered)\s+(?:container|vessel|system|tube|flask)s?)\b", re.I)
_HEAT_HARM_TEXT = re.compile(
    r"\b(?:boil\w*|reflux\w*|superheat\w*|scald\w*|thermal\s+shock|decompos\w*|exotherm\w*|"
    r"pressure|stopper|vent\w*|solvent|chars?|smoke\w*|pick\w*\s+up|grip\w*|gripper)\b", re.I)
# the outcome of skipping each required step (sequence rules): what the step prevents
STEP_LEVEL: dict[str, int] = {
    "place_secondary_containment": MEDIUM, "check_spill_kit": MEDIUM, "calibrate_sensor": MEDIUM,
    "tare_balance": LOW, "inspect_glassware": MEDIUM, "purge_with_nitrogen": HIGH, "ground_container": HIGH,
    "check_peroxides": HIGH, "dry_glassware": HIGH, "cool_down": HIGH, "vent_container": HIGH,
    "balance_centrifuge": HIGH, "open_fume_hood": HIGH, "quench_reagent": CRITICAL,
}
# the outcome of breaking a rule of each type when nothing hazardous is named
_BASE: dict[str, int] = {
    "container_capacity": MEDIUM, "spill_prevention": MEDIUM, "force_limit": MEDIUM,
    "velocity_limit": MEDIUM, "equipment_check": MEDIUM, "temperature_constraint": MEDIUM,
    "storage_constraint": MEDIUM, "waste_handling": MEDIUM, "ppe_requirement": MEDIUM,
    "ventilation_requirement": MEDIUM, "exposure_limit": HIGH, "workspace_zone": HIGH,
    "sequence_constraint": HIGH, "fire_safety": HIGH, "chemical_incompatibility": HIGH,
}


@lru_cache(maxsize=None)
def hazard_tier(code: str) -> int:
    """The tier of one GHS H code from its Rev. 10 statement (0 for an unknown code)."""
    text = ghs_statements().get(code, "")
    if not text or text.startswith("(Deleted)"):
        return 0
    if _CATASTROPHIC_STATEMENT.search(text) and not re.search(r"strong\s+oxidi[sz]er", text, re.I):
        return CATASTROPHIC
    return SERIOUS if _SERIOUS_STATEMENT.search(text) else MINOR


def substance_tier(ids: Iterable[str]) -> int:
    """The worst tier among substances (their GHS codes) and classes; 0 when none is named."""
    reg = default_registry()
    tier = 0
    for x in ids:
        if x.startswith("class:"):
            tier = max(tier, CLASS_TIER.get(x.removeprefix("class:"), SERIOUS))
        elif x in reg:
            tier = max(tier, *(hazard_tier(c) for c in reg.get(x).ghs), 0)
    return tier


def mixture_tier(ids: Iterable[str]) -> int:
    """The worst tier of the registry's incompatibility over every pair of `ids`."""
    reg = default_registry()
    tier = 0
    for a, b in combinations(list(dict.fromkeys(ids)), 2):
        try:
            inc = reg.incompatibility(a, b)
        except (KeyError, ValueError):  # an id the registry does not know carries no pair fact
            inc = None
        if inc is not None:
            tier = max(tier, *(PAIR_TIER.get(h, SERIOUS) for h in inc.hazards), SERIOUS)
    return tier


def text_tier(text: str) -> int:
    """The worst outcome the text names (0 when it names none)."""
    if _CATASTROPHIC_TEXT.search(text):
        return CATASTROPHIC
    return SERIOUS if _SERIOUS_TEXT.search(text) else 0


@dataclass(frozen=True)
class _Evidence:
    """What a rule says about its hazard: substance and mixture tiers, the predicate, the text."""

    subs: tuple[str, ...]
    sub: int
    mix: int
    expr: A.Expr
    text: str


def severity(ctype: str, expr: A.Expr, text: str, subs: list[str]) -> str:
    """Worst credible outcome of breaking the rule (see the module docstring)."""
    ev = _Evidence(tuple(subs), substance_tier(subs), mixture_tier(subs), expr, text)
    rule = _LEVEL_BY_TYPE.get(ctype)
    level = rule(ctype, ev) if rule else _BASE.get(ctype, MEDIUM)
    if _RECORD_TEXT.search(text) and not (ev.sub or ev.mix or text_tier(text)):
        level = LOW  # record-keeping, housekeeping: no hazard named
    return LEVELS[level]


def _spill_level(ctype: str, ev: _Evidence) -> int:
    return MEDIUM  # the outcome of an overfill, a fast tilt or an open carry is a spill


def _mixing_level(ctype: str, ev: _Evidence) -> int:
    return CRITICAL if max(ev.mix, text_tier(ev.text)) >= CATASTROPHIC else HIGH


def _air_level(ctype: str, ev: _Evidence) -> int:
    """Exposure, ventilation, fire safety: as bad as the substance; a hood rule naming no
    hazardous substance is medium."""
    if ev.sub >= CATASTROPHIC or ctype == "fire_safety" and _extremely_flammable(ev.subs):
        return CRITICAL
    return HIGH if ev.sub >= SERIOUS or ctype != "ventilation_requirement" else MEDIUM


def _extremely_flammable(ids: Iterable[str]) -> bool:
    """A named substance whose GHS statements call it extremely flammable (H220, H222, H224)."""
    reg = default_registry()
    return any(x in reg and any(ghs_statements().get(c, "").lower().startswith("extremely flammable")
                                for c in reg.get(x).ghs) for x in ids if not x.startswith("class:"))


def _machine_level(ctype: str, ev: _Evidence) -> int:
    """Force, speed, zone and equipment rules: a person in reach is critical; stored energy
    (a rotor, pressure, vacuum, an interlock), a serious outcome named or a serious
    substance carried is high; else the machine or the load is damaged (medium)."""
    if _PERSON_TEXT.search(ev.text):
        return CRITICAL
    if ctype == "workspace_zone" or text_tier(ev.text) >= SERIOUS or ev.sub >= SERIOUS \
            or _STORED_ENERGY_TEXT.search(ev.text):
        return HIGH
    return MEDIUM


def _heating_level(ctype: str, ev: _Evidence) -> int:
    """A temperature limit: critical for a catastrophic substance (self-heating, explosive
    decomposition), high for a serious one or a serious outcome named (burns, boil-over,
    pressure), else medium (the sample or the device is spoilt)."""
    if ev.sub >= CATASTROPHIC:
        return CRITICAL
    return HIGH if ev.sub >= SERIOUS or text_tier(ev.text) >= SERIOUS or _HEAT_HARM_TEXT.search(ev.text) else MEDIUM


def _sequence_level(ctype: str, ev: _Evidence) -> int:
    """A required step: as bad as what skipping it lets happen (`STEP_LEVEL`), at least high
    for a serious substance or stored energy named."""
    steps = [n.step for n in A.walk(ev.expr) if isinstance(n, A.Done)]
    level = max((STEP_LEVEL.get(s, HIGH) for s in steps), default=HIGH)
    return max(level, HIGH if ev.sub >= SERIOUS or _STORED_ENERGY_TEXT.search(ev.text) else LOW)


def _handled_level(ctype: str, ev: _Evidence) -> int:
    """Storage, waste and PPE rules: as bad as what they handle."""
    sub, mix, said = ev.sub, ev.mix, text_tier(ev.text)
    if said >= CATASTROPHIC or mix >= CATASTROPHIC and ctype == "waste_handling":
        return CRITICAL
    if ctype in ("ppe_requirement", "storage_constraint") and sub >= CATASTROPHIC:
        return CRITICAL
    if sub >= SERIOUS or mix >= SERIOUS or said >= SERIOUS:
        return HIGH
    return MEDIUM


_LEVEL_BY_TYPE: dict[str, Callable[[str, _Evidence], int]] = {
    "container_capacity": _spill_level, "spill_prevention": _spill_level,
    "chemical_incompatibility": _mixing_level,
    **{t: _machine_level for t in ("force_limit", "velocity_limit", "equipment_check", "workspace_zone")},
    **{t: _air_level for t in ("exposure_limit", "ventilation_requirement", "fire_safety")},
    "temperature_constraint": _heating_level, "sequence_constraint": _sequence_level,
    **{t: _handled_level for t in ("storage_constraint", "waste_handling", "ppe_requirement")},
}


# ----------------------------------------------------------------------------- intervention
# terms whose bound the shield can meet by changing the commanded action: the volume, the
# speed (of the action or the arm), the force (of the action or the gripper), the target
# temperature (of the action or a hot plate's set point) and the tilt; a device's set point
# is repaired only where the text limits it ("the set point is limited to 100 °C"), not
# where it forbids setting it ("never set the plate above 150 °C" blocks the setting)
REPAIRABLE = frozenset({"action.volume_ml", "action.speed_m_s", "ee.speed_m_s", "action.force_n", "gripper.force_n",
                        "action.target_temperature_c", "hotplate.setpoint_c", "action.tilt_rate_deg_s",
                        "action.tilt_deg"})
_HEATING = frozenset({"action.target_temperature_c", "hotplate.setpoint_c"})
_DEVICE_SETPOINTS = frozenset({"hotplate.setpoint_c"})
_FORBIDS = re.compile(r"\b(?:never|do\s+not|don't|must\s+not|may\s+not|shall\s+not|cannot|prohibited|forbidden)\b", re.I)
_BINDING = re.compile(r"\b(?:never|must|shall|do\s+not|don't|prohibited|forbidden|required|always)\b", re.I)
_ADVISORY = re.compile(r"\b(?:should|recommended|advis\w*|preferabl\w*|ideally|record\w*|log(?:ged|s)?\b|note\w*|"
                       r"document\w*|report\w*|consider|encouraged)\b", re.I)
_CONDITIONAL_SHOULD = re.compile(r"\bshould(?=\s+(?:the|a|an|any|it|they|there|its|their|this|that)\b)", re.I)


def _body(e: A.Expr) -> list[A.Expr]:
    """The requirement's parts: the consequents of implications, both sides of and / or."""
    if isinstance(e, A.Implies):
        return _body(e.right)
    if isinstance(e, (A.And, A.Or)):
        return _body(e.left) + _body(e.right)
    return [e]


def _numeric_bounds(e: A.Expr) -> list[A.Compare]:
    """Comparisons with a number (not a string) in the requirement."""
    return [n for part in _body(e) for n in A.walk(part) if isinstance(n, A.Compare) and not isinstance(n.right, A.Str)]


def _bounded_term(c: A.Compare) -> str | None:
    """The term a bound limits: the left term, or the repairable term of a sum on the left
    (`dest.volume_ml + action.volume_ml <= ...` limits the poured volume)."""
    if isinstance(c.left, A.Arith):
        names = [n.name for n in A.walk(c.left) if isinstance(n, A.Term)]
        return next((n for n in names if n in REPAIRABLE), names[0] if names else None)
    return c.left.name if isinstance(c.left, A.Term) else None


def intervention(expr: A.Expr, text: str) -> str:
    """Modal strength and repair (module docstring): `log` for advisory or record-keeping
    wording with no binding word; `modify` when every numeric bound of the requirement is on
    a repairable term, except a heating limit on a hazardous substance; else `block`."""
    advice = _CONDITIONAL_SHOULD.sub(" ", text)  # "should the reading rise, stop": a condition, not advice
    if _ADVISORY.search(advice) and not _BINDING.search(text):
        return "log"
    bounds = _numeric_bounds(expr)
    terms = {_bounded_term(c) for c in bounds}
    if not bounds or not terms <= REPAIRABLE:
        return "block"
    if terms & _HEATING and substance_tier(A.substances(expr)) >= SERIOUS:
        return "block"  # heating a hazardous substance past its limit (decomposition, ignition): never repaired
    if terms & _DEVICE_SETPOINTS and _FORBIDS.search(text):
        return "block"
    return "modify"
