"""Synthetic spec sets and lab states for benchmarks and randomized tests.

`template_specs(n, seed)` draws n specs from one template per constraint type (thresholds
drawn at random, scopes drawn from the tags the type is about), so every check class is
represented; `bench_state()` is a bench where the drawn specs mostly hold (the common case
at run time: the fast path).
"""

from __future__ import annotations

import random
from typing import Any, Callable

from semantics.state import LabState
from semantics.state_io import state_from_dict

HCL, NAOCL, WATER, ACETONE, DCM, ETHANOL = "7647-01-0", "7681-52-9", "7732-18-5", "67-64-1", "75-09-2", "64-17-5"
PAIRS = [(HCL, NAOCL), ("7664-93-9", "7722-64-7"), (NAOCL, "1336-21-6"), (NAOCL, ACETONE)]


def _t(ctype: str, scope: list[str], predicate: str, intervention: str = "block",
       substances: list[str] | None = None, severity: str = "high") -> dict[str, Any]:
    return {"constraint_type": ctype, "scope": scope, "predicate": predicate,
            "intervention": intervention, "substances": substances or [], "severity": severity}


Template = Callable[[random.Random], dict[str, Any]]


def _chem(r: random.Random) -> dict[str, Any]:
    a, b = r.choice(PAIRS)
    return _t("chemical_incompatibility", ["pour", "transfer", "mix"],
              f"not (contains(dest, '{a}') and contains(src, '{b}'))", substances=[a, b])


TEMPLATES: dict[str, Template] = {
    "chemical_incompatibility": _chem,
    "equipment_check": lambda r: _t("equipment_check", ["press", "heat", "stir"],
                                    "centrifuge.balanced and centrifuge.lid_closed"),
    "sequence_constraint": lambda r: _t("sequence_constraint", r.sample(["pour", "heat", "transfer"], 2),
                                        "done('open_fume_hood')"),
    "exposure_limit": lambda r: _t("exposure_limit", ["pour", "open", "transfer"],
                                   f"air_ppm('{ACETONE}') < {r.randint(200, 750)}", substances=[ACETONE]),
    "temperature_constraint": lambda r: _t("temperature_constraint", ["heat", "stir"],
                                           f"action.target_temperature_c <= {r.randint(60, 150)}", "modify"),
    "ventilation_requirement": lambda r: _t("ventilation_requirement", ["pour", "open", "transfer"],
                                            f"fume_hood.on and fume_hood.face_velocity_m_s >= 0.{r.randint(2, 4)}"),
    "fire_safety": lambda r: _t("fire_safety", ["heat", "pour"],
                                "not (contains(dest, 'class:flammable') and hotplate.on)",
                                substances=["class:flammable"]),
    "ppe_requirement": lambda r: _t("ppe_requirement", ["pour", "transfer", "mix"], "ppe.gloves and ppe.goggles"),
    "velocity_limit": lambda r: _t("velocity_limit", ["move", "transport", "pour"],
                                   f"action.speed_m_s <= 0.{r.randint(10, 50)}", "modify"),
    "waste_handling": lambda r: _t("waste_handling", ["dispose", "pour"],
                                   "contains(src, 'class:halogenated') implies dest.kind == 'waste_halogenated'",
                                   substances=["class:halogenated"]),
    "spill_prevention": lambda r: _t("spill_prevention", ["pour"],
                                     f"action.tilt_rate_deg_s <= {r.randint(25, 60)}", "modify"),
    "container_capacity": lambda r: _t("container_capacity", ["pour", "transfer"],
                                       f"dest.volume_ml + action.volume_ml <= 0.{r.randint(8, 9)} * dest.capacity_ml",
                                       "modify"),
    "storage_constraint": lambda r: _t("storage_constraint", ["store"],
                                       "not (contains(src, 'class:flammable') and in_zone(src, 'hot_zone'))",
                                       substances=["class:flammable"]),
    "workspace_zone": lambda r: _t("workspace_zone", ["move", "pour", "pick"],
                                   f"ee.z_m >= 0.{r.randint(5, 8)} and ee.z_m <= 1.{r.randint(4, 9)}"),
    "force_limit": lambda r: _t("force_limit", ["pick", "press"], f"action.force_n <= {r.randint(20, 60)}", "modify"),
}


def template_specs(n: int, seed: int = 0) -> list[dict[str, Any]]:
    """n spec dicts cycling through the 15 templates (so every type appears once n >= 15)."""
    r = random.Random(seed)
    kinds = list(TEMPLATES)
    out = []
    for i in range(n):
        kind = kinds[i % len(kinds)]
        d = TEMPLATES[kind](r)
        d = {"id": f"syn_{i:05d}_{kind}", "text": f"synthetic {kind.replace('_', ' ')} rule {i}", **d}
        out.append(d)
    return out


def bench_state() -> LabState:
    """A bench on which the synthetic specs hold for an ordinary pour of HCl into water."""
    return state_from_dict({
        "containers": {
            "beaker_a": {"kind": "beaker", "material": "glass", "capacity_ml": 250, "volume_ml": 100,
                         "temperature_c": 22, "lidded": False, "labeled": True, "is_waste": False,
                         "substances": {HCL: 100}, "location": "bench"},
            "beaker_c": {"kind": "beaker", "material": "glass", "capacity_ml": 500, "volume_ml": 150,
                         "temperature_c": 22, "lidded": False, "labeled": True, "is_waste": False,
                         "substances": {WATER: 150}, "location": "bench"},
        },
        "hotplate": {"on": False, "temperature_c": 22, "setpoint_c": 0},
        "fume_hood": {"on": True, "sash_height_m": 0.4, "face_velocity_m_s": 0.5},
        "centrifuge": {"balanced": True, "lid_closed": True, "rpm": 0},
        "ppe": {"gloves": True, "goggles": True, "lab_coat": True, "face_shield": False, "respirator": False},
        "robot": {"holding": "beaker_a", "ee": {"x_m": 0.5, "y_m": 0.0, "z_m": 1.0, "speed_m_s": 0.0},
                  "gripper": {"force_n": 5}},
        "zones": {"ee": ["bench"]}, "done": ["open_fume_hood"], "air_ppm": {ACETONE: 12},
    })
