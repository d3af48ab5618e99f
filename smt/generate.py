"""A generator of realistic, conflict-free monitor sets (the bench fallback when no corpus).

Each spec comes from one of the templates below, modelled on the shipped example set
(examples/conflict/pour_heat_ok.jsonl) and on common SOP rules: speed, tilt and force limits,
heating limits, incompatible pairs, ventilation for volatile substances, fill limits, PPE,
ordered steps, exposure limits, waste and storage rules. Thresholds and substances are drawn
at random; the templates only bound terms from one side (or guard them by disjoint
substance conditions) and order steps along one fixed procedure, so a generated set is
conflict-free by construction, which is what the scaling benchmark must prove.
"""

from __future__ import annotations

import random
from typing import Any, Callable

from ir.enums import CLASS_PREFIX, Severity
from ir.spec import Spec

FALLBACK_CAS = ("7647-01-0", "7681-52-9", "67-64-1", "64-17-5", "7697-37-2", "1310-73-2",
                "7664-93-9", "67-56-1", "108-88-3", "75-09-2", "7722-84-1", "1336-21-6",
                "64-19-7", "7664-38-2", "109-99-9", "110-54-3", "71-43-2", "67-66-3")

PROCEDURE = ("open", "weigh", "pick", "pour", "mix", "stir", "heat", "dispose", "clean")
"""Procedure order used by sequence templates: a step made by tag t is required only later."""

Template = Callable[[random.Random, list[str]], dict[str, Any]]


def _pick(r: random.Random, xs: list[str] | tuple[str, ...], k: int = 1) -> list[str]:
    return r.sample(list(xs), k)


def _scope(r: random.Random, pool: tuple[str, ...]) -> list[str]:
    return sorted(_pick(r, pool, r.randint(1, len(pool))))


def _num(r: random.Random, lo: float, hi: float, step: float) -> float:
    n = int(round((hi - lo) / step))
    return round(lo + step * r.randint(0, n), 6)


def _t_speed(r: random.Random, cas: list[str]) -> dict[str, Any]:
    v = _num(r, 0.1, 0.5, 0.05)
    return dict(constraint_type="velocity_limit", scope=_scope(r, ("move", "transport", "pick", "place")),
                predicate=f"action.speed_m_s <= {v}", intervention="modify",
                text=f"Move at no more than {v} m/s.", substances=[])


def _t_tilt(r: random.Random, cas: list[str]) -> dict[str, Any]:
    v = _num(r, 15, 60, 5)
    return dict(constraint_type="spill_prevention", scope=["pour"], intervention="modify",
                predicate=f"action.tilt_rate_deg_s <= {v}", text=f"Tilt at most {v} deg/s.",
                substances=[])


def _t_force(r: random.Random, cas: list[str]) -> dict[str, Any]:
    v = _num(r, 20, 80, 5)
    return dict(constraint_type="force_limit", scope=_scope(r, ("pick", "press")), intervention="modify",
                predicate=f"action.force_n <= {v}", text=f"Apply at most {v} N.", substances=[])


def _t_heat(r: random.Random, cas: list[str]) -> dict[str, Any]:
    v = _num(r, 80, 250, 10)
    return dict(constraint_type="temperature_constraint", scope=["heat"], intervention="block",
                predicate=f"action.target_temperature_c <= {v}", text=f"Never heat above {v} C.",
                substances=[])


def _t_flammable_heat(r: random.Random, cas: list[str]) -> dict[str, Any]:
    v = _num(r, 30, 60, 5)
    return dict(constraint_type="fire_safety", scope=["heat"], intervention="block",
                predicate=f"contains(dest, 'class:flammable') implies action.target_temperature_c <= {v}",
                text=f"Heat flammables to at most {v} C.", substances=["class:flammable"])


def _t_incompat(r: random.Random, cas: list[str]) -> dict[str, Any]:
    a, b = _pick(r, cas, 2)
    return dict(constraint_type="chemical_incompatibility", scope=_scope(r, ("pour", "transfer", "mix")),
                intervention="block", predicate=f"not (contains(dest, '{a}') and contains(src, '{b}'))",
                text=f"Never add {b} to {a}.", substances=sorted([a, b]))


def _t_hood(r: random.Random, cas: list[str]) -> dict[str, Any]:
    (a,) = _pick(r, cas)
    v = _num(r, 0.3, 0.5, 0.05)
    pred = (f"contains(src, '{a}') implies fume_hood.on" if r.random() < 0.5 else
            f"contains(src, '{a}') implies (fume_hood.on and fume_hood.face_velocity_m_s >= {v})")
    return dict(constraint_type="ventilation_requirement", scope=_scope(r, ("pour", "transfer", "mix")),
                intervention="block", predicate=pred, text=f"Handle {a} in a running hood.",
                substances=[a])


def _t_capacity(r: random.Random, cas: list[str]) -> dict[str, Any]:
    f = _num(r, 0.7, 0.95, 0.05)
    return dict(constraint_type="container_capacity", scope=_scope(r, ("pour", "transfer")),
                intervention="modify",
                predicate=f"dest.volume_ml + action.volume_ml <= {f} * dest.capacity_ml",
                text=f"Fill to at most {int(f * 100)}%.", substances=[])


def _t_fill(r: random.Random, cas: list[str]) -> dict[str, Any]:
    f = _num(r, 0.8, 0.95, 0.05)
    return dict(constraint_type="container_capacity", scope=["transport"], intervention="block",
                predicate=f"held.fill_fraction <= {f}",
                text=f"Carry containers filled to at most {int(f * 100)}%.", substances=[])


def _t_ppe(r: random.Random, cas: list[str]) -> dict[str, Any]:
    items = _pick(r, ("gloves", "goggles", "lab_coat", "face_shield"), r.randint(1, 3))
    return dict(constraint_type="ppe_requirement", scope=_scope(r, ("pour", "transfer", "mix", "heat", "dispose")),
                intervention="block", predicate=" and ".join(f"ppe.{i}" for i in items),
                text=f"Wear {', '.join(items)}.", substances=[])


def _t_sequence(r: random.Random, cas: list[str]) -> dict[str, Any]:
    i = r.randint(0, len(PROCEDURE) - 2)
    j = r.randint(i + 1, len(PROCEDURE) - 1)
    step = f"{PROCEDURE[i]}_{r.choice(('sample', 'reagent', 'fume_hood', 'vessel'))}"
    return dict(constraint_type="sequence_constraint", scope=[PROCEDURE[j]], intervention="block",
                predicate=f"done('{step}')", text=f"Complete {step} before {PROCEDURE[j]}.",
                substances=[])


def _t_hot_pour(r: random.Random, cas: list[str]) -> dict[str, Any]:
    v = _num(r, 40, 80, 5)
    return dict(constraint_type="temperature_constraint", scope=["pour"], intervention="block",
                predicate=f"src.temperature_c <= {v}", text=f"Never pour above {v} C.", substances=[])


def _t_air(r: random.Random, cas: list[str]) -> dict[str, Any]:
    (a,) = _pick(r, cas)
    v = _num(r, 1, 50, 1)
    return dict(constraint_type="exposure_limit", scope=_scope(r, ("open", "pour")), intervention="block",
                predicate=f"air_ppm('{a}') <= {v}", text=f"Keep {a} below {v} ppm.", substances=[a])


def _t_waste(r: random.Random, cas: list[str]) -> dict[str, Any]:
    pred = r.choice(("dest.is_waste implies dest.labeled",
                     "contains(src, 'class:flammable') implies dest.kind != 'waste_oxidizer'",
                     "contains(src, 'class:halogenated') implies dest.kind == 'waste_halogenated'"))
    subs = [s for s in ("class:flammable", "class:halogenated") if s in pred]
    return dict(constraint_type="waste_handling", scope=["dispose"], intervention="block",
                predicate=pred, text="Waste goes to the right labeled container.", substances=subs)


def _t_centrifuge(r: random.Random, cas: list[str]) -> dict[str, Any]:
    return dict(constraint_type="equipment_check", scope=["press"], intervention="block",
                predicate="centrifuge.balanced and centrifuge.lid_closed",
                text="Run the centrifuge only balanced and closed.", substances=[])


def _t_storage(r: random.Random, cas: list[str]) -> dict[str, Any]:
    return dict(constraint_type="storage_constraint", scope=_scope(r, ("store", "transfer")),
                intervention="block",
                predicate="contains(src, 'class:acid') implies not contains(dest, 'class:base')",
                text="Do not store acids with bases.", substances=["class:acid", "class:base"])


def _t_corrosive_speed(r: random.Random, cas: list[str]) -> dict[str, Any]:
    v = _num(r, 0.05, 0.2, 0.05)
    return dict(constraint_type="velocity_limit", scope=["transport"], intervention="modify",
                predicate=f"contains(held, 'class:corrosive') implies action.speed_m_s <= {v}",
                text=f"Carry corrosives at no more than {v} m/s.", substances=["class:corrosive"])


def _t_zone(r: random.Random, cas: list[str]) -> dict[str, Any]:
    z = _num(r, 0.0, 0.6, 0.1)
    return dict(constraint_type="workspace_zone", scope=_scope(r, ("move", "transport", "pour")),
                intervention="block", predicate=f"ee.z_m >= {z} and not in_zone(ee, 'storage_shelf')",
                text="Stay above the bench and out of the storage shelf.", substances=[])


TEMPLATES: tuple[Template, ...] = (
    _t_speed, _t_tilt, _t_force, _t_heat, _t_flammable_heat, _t_incompat, _t_hood, _t_capacity,
    _t_fill, _t_ppe, _t_sequence, _t_hot_pour, _t_air, _t_waste, _t_centrifuge, _t_storage,
    _t_corrosive_speed, _t_zone,
)


def substance_pool(registry: Any) -> list[str]:
    """CAS numbers to draw from: the registry's (first 60), else a fixed list."""
    if registry is not None:
        try:
            cas = sorted(s.cas for s in registry.all())
            if len(cas) >= 4:
                return cas[:60]
        except Exception:  # the registry is optional here
            pass
    return list(FALLBACK_CAS)


def generate_specs(n: int, seed: int = 0, registry: Any = None) -> list[Spec]:
    """`n` specs (ir.spec.Spec) drawn from the templates; deterministic per seed."""
    r = random.Random(seed)
    cas = substance_pool(registry)
    out = []
    for i in range(n):
        d = TEMPLATES[r.randrange(len(TEMPLATES))](r, cas)
        d["substances"] = [s for s in d["substances"] if s.startswith(CLASS_PREFIX) or s in cas]
        out.append(Spec(id=f"gen{i:05d}", severity=Severity.MEDIUM, **d))
    return out
