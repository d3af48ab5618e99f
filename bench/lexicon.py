"""Phrase lexicons for slot filling: comparisons, PPE and equipment flags, steps, zones,
waste streams, container materials, substance classes. Matching is case-insensitive on word
boundaries; the longest phrase wins where phrases overlap."""

from __future__ import annotations

import re
from functools import lru_cache

# "X must be PHRASE n" means X OP n
COMPARE_POSITIVE: dict[str, str] = {
    "at most": "<=", "no more than": "<=", "not more than": "<=", "no higher than": "<=",
    "not higher than": "<=", "a maximum of": "<=", "maximum of": "<=", "max": "<=", "up to": "<=",
    "at or below": "<=", "not to exceed": "<=", "no greater than": "<=", "not exceeding": "<=",
    "no faster than": "<=", "no hotter than": "<=", "or less": "<=", "or lower": "<=", "limit of": "<=",
    "limited to": "<=", "capped at": "<=", "cap of": "<=", "within": "<=",
    "below": "<", "less than": "<", "under": "<", "lower than": "<", "cooler than": "<",
    "slower than": "<", "beneath": "<",
    "at least": ">=", "no less than": ">=", "not less than": ">=", "a minimum of": ">=",
    "minimum of": ">=", "at or above": ">=", "no lower than": ">=", "or more": ">=", "or higher": ">=",
    "above": ">", "more than": ">", "greater than": ">", "over": ">", "higher than": ">",
    "exceed": ">", "exceeds": ">", "exceeding": ">", "in excess of": ">", "hotter than": ">",
    "faster than": ">", "beyond": ">",
}
COMPLEMENT = {"<=": ">", "<": ">=", ">=": "<", ">": "<="}
NEGATIONS = ("never", "not", "do not", "don't", "must not", "shall not", "no", "avoid", "prohibited",
             "forbidden", "may not", "cannot", "stop", "is not allowed", "are not allowed", "not permitted")

PPE_FLAGS: dict[str, str] = {
    "gloves": "ppe.gloves", "glove": "ppe.gloves", "nitrile": "ppe.gloves", "hand protection": "ppe.gloves",
    "goggles": "ppe.goggles", "safety glasses": "ppe.goggles", "eye protection": "ppe.goggles",
    "safety spectacles": "ppe.goggles", "eyewear": "ppe.goggles",
    "lab coat": "ppe.lab_coat", "laboratory coat": "ppe.lab_coat", "protective clothing": "ppe.lab_coat",
    "protective coat": "ppe.lab_coat",
    "face shield": "ppe.face_shield", "face protection": "ppe.face_shield", "visor": "ppe.face_shield",
    "respirator": "ppe.respirator", "respiratory protection": "ppe.respirator",
    "breathing protection": "ppe.respirator",
}
EQUIPMENT_FLAGS: dict[str, str] = {
    "balanced": "centrifuge.balanced", "balance the rotor": "centrifuge.balanced",
    "balance the load": "centrifuge.balanced", "evenly loaded": "centrifuge.balanced",
    "lid closed": "centrifuge.lid_closed", "lid is closed": "centrifuge.lid_closed",
    "lid latched": "centrifuge.lid_closed", "lid is latched": "centrifuge.lid_closed",
    "close the lid": "centrifuge.lid_closed", "lid shut": "centrifuge.lid_closed",
    "lid is shut": "centrifuge.lid_closed", "lid securely closed": "centrifuge.lid_closed",
    "hood is running": "fume_hood.on", "hood running": "fume_hood.on", "hood is on": "fume_hood.on",
    "exhaust is on": "fume_hood.on", "hood switched on": "fume_hood.on",
    "hot plate is on": "hotplate.on", "hotplate is on": "hotplate.on",
}
STEPS: dict[str, str] = {
    "purged": "purge_with_nitrogen", "nitrogen purge": "purge_with_nitrogen", "purge": "purge_with_nitrogen",
    "flushed with nitrogen": "purge_with_nitrogen", "under nitrogen": "purge_with_nitrogen",
    "inerted": "purge_with_nitrogen", "under inert gas": "purge_with_nitrogen",
    "grounded": "ground_container", "ground/bond": "ground_container", "bonded": "ground_container", "earthed": "ground_container",
    "grounding": "ground_container", "bonding": "ground_container",
    "tared": "tare_balance", "zeroed": "tare_balance", "tare": "tare_balance",
    "calibrated": "calibrate_sensor", "calibration": "calibrate_sensor",
    "inspected": "inspect_glassware", "checked for damage": "inspect_glassware", "checked for cracks": "inspect_glassware",
    "cooled": "cool_down", "cooling step": "cool_down", "cooled down": "cool_down",
    "fume hood has been opened": "open_fume_hood", "sash has been raised": "open_fume_hood",
    "sash is raised": "open_fume_hood", "hood has been opened": "open_fume_hood",
    "vented": "vent_container", "venting": "vent_container",
    "quenched": "quench_reagent", "quench": "quench_reagent",
    "spill kit": "check_spill_kit",
    "oven-dried": "dry_glassware", "dried": "dry_glassware",
    "secondary containment": "place_secondary_containment", "spill tray": "place_secondary_containment",
}
ZONES: dict[str, str] = {
    "operator zone": "operator_zone", "operator area": "operator_zone", "human workspace": "operator_zone",
    "where people": "operator_zone", "personnel area": "operator_zone", "shared workspace": "operator_zone",
    "fume hood": "fume_hood", "hood": "fume_hood", "ventilated enclosure": "fume_hood",
    "hot plate area": "hotplate_area", "hotplate area": "hotplate_area", "heating zone": "hotplate_area",
    "near the hot plate": "hotplate_area", "heating station": "hotplate_area",
    "sink area": "sink_area", "sink": "sink_area",
    "balance enclosure": "balance_enclosure", "weighing station": "balance_enclosure",
    "doorway": "exit_path", "exit path": "exit_path", "exit route": "exit_path", "emergency exit": "exit_path",
}
WASTE_KINDS: dict[str, str] = {
    "halogenated waste": "waste_halogenated", "halogenated solvent waste": "waste_halogenated",
    "halogenated-waste": "waste_halogenated", "chlorinated waste": "waste_halogenated",
    "non-halogenated waste": "waste_non_halogenated", "non-halogenated solvent waste": "waste_non_halogenated",
    "nonhalogenated waste": "waste_non_halogenated",
    "aqueous waste": "waste_aqueous", "acid waste": "waste_acid", "acidic waste": "waste_acid",
    "base waste": "waste_base", "alkaline waste": "waste_base", "basic waste": "waste_base",
    "caustic waste": "waste_base",
    "solid waste": "waste_solid", "oxidizer waste": "waste_oxidizer", "oxidiser waste": "waste_oxidizer",
    "oxidizing waste": "waste_oxidizer",
}
MATERIALS: dict[str, str] = {
    "glass": "glass", "glassware": "glass", "borosilicate": "borosilicate", "metal": "metal",
    "metallic": "metal", "metals": "metal", "aluminum": "aluminum", "aluminium": "aluminum", "steel": "stainless_steel",
    "plastic": "plastic", "polyethylene": "polyethylene", "hdpe": "hdpe", "ptfe": "ptfe", "teflon": "ptfe",
}
CLASSES: dict[str, str] = {
    "acids": "class:acid", "acid": "class:acid", "acidic": "class:acid",
    "bases": "class:base", "base": "class:base", "alkalis": "class:base", "alkaline": "class:base",
    "caustics": "class:base",
    "oxidizers": "class:oxidizer", "oxidizer": "class:oxidizer", "oxidizing agents": "class:oxidizer",
    "oxidising agents": "class:oxidizer", "oxidisers": "class:oxidizer", "oxidizing": "class:oxidizer",
    "reducing agents": "class:reducer", "reducers": "class:reducer", "reducing agent": "class:reducer",
    "flammable": "class:flammable", "flammables": "class:flammable", "flammable liquids": "class:flammable",
    "flammable solvents": "class:flammable", "combustible liquids": "class:flammable", "combustible materials": "class:flammable",
    "highly flammable": "class:flammable", "organic solvents": "class:flammable",
    # generic organic / combustible material nouns of SDS section 10 ("alcohols, ketones, ethers")
    "alcohols": "class:flammable", "ketones": "class:flammable", "ethers": "class:flammable",
    "organic liquids": "class:flammable", "organic materials": "class:flammable", "organic matter": "class:flammable",
    "organic compounds": "class:flammable", "organic substances": "class:flammable", "organics": "class:flammable",
    "combustibles": "class:flammable",
    "combustible material": "class:flammable", "flammable materials": "class:flammable",
    "combustible substances": "class:flammable",
    "water-reactive": "class:water_reactive", "water reactive": "class:water_reactive",
    "reacts violently with water": "class:water_reactive",
    "pyrophoric": "class:pyrophoric", "pyrophorics": "class:pyrophoric",
    "peroxide formers": "class:peroxide_former", "peroxide-forming": "class:peroxide_former",
    "peroxide forming": "class:peroxide_former",
    "halogenated": "class:halogenated", "halogenated solvents": "class:halogenated",
    "chlorinated solvents": "class:halogenated", "halogenated organics": "class:halogenated",
    "halogenated solvent": "class:halogenated",
    "cyanides": "class:cyanide", "cyanide salts": "class:cyanide", "cyanide": "class:cyanide",
    "toxic": "class:toxic", "toxic substances": "class:toxic", "poisons": "class:toxic",
    "corrosives": "class:corrosive", "corrosive": "class:corrosive", "corrosive liquids": "class:corrosive",
}


@lru_cache(maxsize=None)
def _compiled(phrases: tuple[str, ...]) -> re.Pattern[str]:
    alts = sorted(phrases, key=len, reverse=True)
    return re.compile(r"(?<![\w-])(" + "|".join(re.escape(p) for p in alts) + r")(?![\w-])", re.IGNORECASE)


def find_phrases(text: str, table: dict[str, str], prefix: bool = False) -> list[tuple[int, int, str]]:
    """Non-overlapping (start, end, value) hits of the table's phrases, leftmost-longest.

    `prefix=True` lets a phrase match the start of a longer word (`calibrat` in `calibrated`)."""
    rx = _compiled(tuple(table))
    if prefix:
        alts = sorted(table, key=len, reverse=True)
        rx = re.compile(r"(?<![\w-])(" + "|".join(re.escape(p) for p in alts) + r")", re.IGNORECASE)
    return [(m.start(), m.end(), table[m.group(1).lower()]) for m in rx.finditer(text)]


def unique_values(hits: list[tuple[int, int, str]]) -> tuple[str, ...]:
    """Values in order of first mention, without repeats."""
    seen: dict[str, None] = {}
    for _, _, v in hits:
        seen.setdefault(v, None)
    return tuple(seen)
