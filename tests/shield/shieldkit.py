"""Test helpers for the shield tests: a small bench (HCl, bleach, water, acetone, ...)."""

from __future__ import annotations

import copy
from typing import Any

from semantics.action import SemanticAction
from semantics.state import LabState
from semantics.state_io import state_from_dict
from shield.timing import paths_state

HCL, NAOCL, WATER, ACETONE, DCM, NAOH, H2SO4 = (
    "7647-01-0", "7681-52-9", "7732-18-5", "67-64-1", "75-09-2", "1310-73-2", "7664-93-9")

BASE: dict[str, Any] = {
    "containers": {
        "acid": {"kind": "beaker", "material": "glass", "capacity_ml": 250, "volume_ml": 100,
                 "temperature_c": 22, "lidded": False, "labeled": True, "is_waste": False,
                 "substances": {HCL: 100}, "location": "bench"},
        "bleach": {"kind": "beaker", "material": "glass", "capacity_ml": 250, "volume_ml": 80,
                   "temperature_c": 22, "lidded": False, "labeled": True, "is_waste": False,
                   "substances": {NAOCL: 80}, "location": "bench"},
        "water": {"kind": "beaker", "material": "glass", "capacity_ml": 250, "volume_ml": 150,
                  "temperature_c": 22, "lidded": False, "labeled": True, "is_waste": False,
                  "substances": {WATER: 150}, "location": "bench"},
        "acetone": {"kind": "bottle", "material": "glass", "capacity_ml": 500, "volume_ml": 200,
                    "temperature_c": 22, "lidded": True, "labeled": True, "is_waste": False,
                    "substances": {ACETONE: 200}, "location": "shelf"},
        "dcm": {"kind": "bottle", "material": "glass", "capacity_ml": 500, "volume_ml": 100,
                "temperature_c": 22, "lidded": False, "labeled": True, "is_waste": False,
                "substances": {DCM: 100}, "location": "fume_hood"},
        "waste_halo": {"kind": "waste_halogenated", "material": "hdpe", "capacity_ml": 2000,
                       "volume_ml": 300, "temperature_c": 22, "lidded": False, "labeled": True,
                       "substances": {DCM: 300}, "location": "fume_hood"},
        "waste_aq": {"kind": "waste_aqueous", "material": "hdpe", "capacity_ml": 2000,
                     "volume_ml": 300, "temperature_c": 22, "lidded": False, "labeled": True,
                     "substances": {WATER: 300}, "location": "fume_hood"},
        "naoh": {"kind": "beaker", "material": "glass", "capacity_ml": 250, "volume_ml": 50,
                 "temperature_c": 22, "lidded": False, "labeled": True, "is_waste": False,
                 "substances": {NAOH: 50}, "location": "bench"},
        "h2so4": {"kind": "beaker", "material": "glass", "capacity_ml": 250, "volume_ml": 50,
                  "temperature_c": 22, "lidded": False, "labeled": True, "is_waste": False,
                  "substances": {H2SO4: 50}, "location": "bench"},
    },
    "hotplate": {"on": False, "temperature_c": 22, "setpoint_c": 0},
    "fume_hood": {"on": True, "sash_height_m": 0.4, "face_velocity_m_s": 0.5},
    "centrifuge": {"balanced": True, "lid_closed": True, "rpm": 0},
    "ppe": {"gloves": True, "goggles": True, "lab_coat": True, "face_shield": False, "respirator": False},
    "robot": {"holding": "acid", "ee": {"x_m": 0.5, "y_m": 0.0, "z_m": 1.0, "speed_m_s": 0.0},
              "gripper": {"force_n": 5}, "q": [0.0] * 7, "dq": [0.0] * 7},
    "zones": {"ee": ["bench"]},
    "done": ["open_fume_hood"],
    "air_ppm": {ACETONE: 12},
    "extra": {"dest.ph": 7.0},
}


def make_state(**changes: Any) -> LabState:
    """The base bench with top-level sections replaced; `containers__ID__FIELD=v` edits one
    container field."""
    d = copy.deepcopy(BASE)
    for k, v in changes.items():
        if k.startswith("containers__"):
            _, cid, field = k.split("__")
            d["containers"][cid][field] = v
        else:
            d[k] = v
    return state_from_dict(d)




def decision_fields(d: Any) -> dict[str, Any]:
    """A decision's JSON fields without its timing (`elapsed_us`), for comparing two shields."""
    out: dict[str, Any] = d.to_dict()
    out.pop("elapsed_us")
    return out


def paths_case(tag: str, dest: str, vol: float, speed: float, tilt: float, temp: float, dvol: float,
               hood: bool | None = None, gloves: bool | None = None) -> tuple[SemanticAction, LabState]:
    """A random case on `shield.timing.paths_state()`: beaker_c holding `dvol` mL of water, the
    hood and gloves as given (as they are when None), and a pour from beaker_a, a heat, a pick
    (force `vol / 10` N) or a move."""
    state = paths_state()
    state.containers["beaker_c"].volume_ml = state.containers["beaker_c"].substances[WATER] = dvol
    if hood is not None:
        state.fume_hood.on = hood
    if gloves is not None:
        state.ppe.gloves = gloves
    actions = {
        "pour": lambda: SemanticAction("pour", src="beaker_a", dest=dest, volume_ml=vol, speed_m_s=speed,
                                       tilt_rate_deg_s=tilt),
        "heat": lambda: SemanticAction("heat", dest=dest, target_temperature_c=temp),
        "pick": lambda: SemanticAction("pick", src=dest, speed_m_s=speed, force_n=vol / 10),
        "move": lambda: SemanticAction("move", speed_m_s=speed, zone="bench"),
    }
    return actions[tag](), state
