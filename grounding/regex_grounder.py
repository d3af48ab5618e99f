"""LabGuard-Regex: the paper's baseline, pattern rules only.

Type by the first matching keyword pattern; tags by verb patterns; severity and intervention
by cue words; substances by exact preferred registry names (no synonyms, formulas or unit
conversion); one fixed predicate shape per type with the first bare number and a comparison
read without negation handling. Its outputs are not guaranteed to validate.
"""

from __future__ import annotations

import re
from functools import lru_cache

from grounding.base import BaseGrounder, check_text, rule_id
from grounding.units import bare_numbers
from ir.registry import default_registry
from ir.spec import Spec

_TYPE_RULES: list[tuple[str, str]] = [
    (r"incompatib|\bmix|combin|react|add .* to", "chemical_incompatibility"),
    (r"\bppm\b|exposure|airborne|respirat", "exposure_limit"),
    (r"goggles|gloves|lab coat|face shield|\bppe\b", "ppe_requirement"),
    (r"centrifuge|rotor|\brpm\b", "equipment_check"),
    (r"fume hood|ventilat|\bsash\b|face velocity", "ventilation_requirement"),
    (r"flame|ignition|\bfire\b|spark", "fire_safety"),
    (r"°c|°f|celsius|fahrenheit|temperature|\bheat", "temperature_constraint"),
    (r"waste|dispos|drain|sink", "waste_handling"),
    (r"\bstor|cabinet|shelve", "storage_constraint"),
    (r"speed|m/s|velocity|faster", "velocity_limit"),
    (r"force|newton|\bgrip|squeeze", "force_limit"),
    (r"\bzone\b|\barea\b|height|\benter", "workspace_zone"),
    (r"tilt|spill|\blid|\bcap", "spill_prevention"),
    (r"\bfill|capacity|overfill|\bml\b|volume", "container_capacity"),
    (r"before|after|until|\bonce\b", "sequence_constraint"),
]
_TAG_RULES: dict[str, str] = {
    "pour": r"\bpour", "transfer": r"\btransfer", "mix": r"\bmix|combin", "heat": r"\bheat", "stir": r"\bstir",
    "shake": r"\bshak", "pick": r"\bpick|\bgrip", "place": r"\bplac", "move": r"\bmov", "transport": r"transport|carr",
    "dispose": r"dispos|waste", "store": r"\bstor", "open": r"\bopen", "close": r"\bclos", "press": r"\bpress",
    "clean": r"\bclean", "weigh": r"\bweigh",
}
_DEFAULT_TAG = {"chemical_incompatibility": "mix", "temperature_constraint": "heat", "velocity_limit": "move",
                "force_limit": "press", "storage_constraint": "store", "waste_handling": "dispose"}
_TERM = {
    "temperature_constraint": "action.target_temperature_c", "velocity_limit": "action.speed_m_s",
    "force_limit": "action.force_n", "container_capacity": "action.volume_ml", "equipment_check": "centrifuge.rpm",
    "ventilation_requirement": "fume_hood.face_velocity_m_s", "spill_prevention": "action.tilt_rate_deg_s",
    "workspace_zone": "ee.z_m",
}
_PPE = {"glove": "ppe.gloves", "goggle": "ppe.goggles", "lab coat": "ppe.lab_coat", "face shield": "ppe.face_shield",
        "respirator": "ppe.respirator"}


@lru_cache(maxsize=1)
def _names() -> tuple[re.Pattern[str], dict[str, str]]:
    """One alternation of the registry's preferred names (longest first), name -> CAS."""
    by_name = {s.name.lower(): s.cas for s in default_registry().all()}
    alts = sorted(by_name, key=len, reverse=True)
    return re.compile(r"\b(" + "|".join(re.escape(a) for a in alts) + r")\b", re.IGNORECASE), by_name


def _substances(text: str) -> list[str]:
    rx, by_name = _names()
    return list(dict.fromkeys(by_name[m.group(1).lower()] for m in rx.finditer(text)))


def _op(text: str) -> str:
    low = text.lower()
    if re.search(r"at least|minimum|no less than", low):
        return ">="
    if re.search(r"\bbelow\b|less than|under", low):
        return "<"
    return "<="


class RegexGrounder(BaseGrounder):
    name = "regex"

    def ground(self, text: str, id: str | None = None) -> Spec:
        text = check_text(text)
        low = text.lower()
        ctype = next((t for rx, t in _TYPE_RULES if re.search(rx, low)), "storage_constraint")
        tags = [t for t, rx in _TAG_RULES.items() if re.search(rx, low)] or [_DEFAULT_TAG.get(ctype, "move")]
        sev = "critical" if re.search(r"fatal|explo|violent|critical", low) else \
            "high" if re.search(r"never|must not|danger|do not", low) else "medium"
        intv = "modify" if ctype in _TERM and ctype != "equipment_check" else "block"
        subs = _substances(text)
        pred = self._predicate(ctype, low, subs)
        return Spec(id=id or rule_id(text), text=text, constraint_type=ctype, substances=subs, scope=tags,
                    predicate=pred, severity=sev, intervention=intv)

    def _predicate(self, ctype: str, low: str, subs: list[str]) -> str:
        if ctype in ("chemical_incompatibility", "storage_constraint") and len(subs) >= 2:
            role = "src" if ctype == "chemical_incompatibility" else "held"
            return f"not (contains(dest, '{subs[0]}') and contains({role}, '{subs[1]}'))"
        if ctype in _TERM:
            nums = bare_numbers(low)
            if nums:
                return f"{_TERM[ctype]} {_op(low)} {nums[0][0]:g}"
        if ctype == "ppe_requirement":
            flags = [v for k, v in _PPE.items() if k in low]
            if flags:
                body = " and ".join(flags)
                return f"contains(src, '{subs[0]}') implies ({body})" if subs else body
        if ctype == "exposure_limit" and subs:
            nums = bare_numbers(low)
            if nums:
                return f"air_ppm('{subs[0]}') {_op(low)} {nums[0][0]:g}"
        if ctype == "ventilation_requirement":
            return f"contains(src, '{subs[0]}') implies fume_hood.on" if subs else "fume_hood.on"
        if ctype == "fire_safety" and subs:
            return f"contains(src, '{subs[0]}') implies not hotplate.on"
        if ctype == "waste_handling" and subs:
            return f"contains(src, '{subs[0]}') implies dest.is_waste"
        if ctype == "sequence_constraint":
            return "done('previous_step')"
        if subs:
            return f"not contains(dest, '{subs[0]}')"
        return "true"
