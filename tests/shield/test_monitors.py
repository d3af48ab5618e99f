"""One compiled monitor per constraint type: a passing, a violating and (where the type has
a repair) a modified action, each through the Shield (reaction tracking off, to isolate)."""

from __future__ import annotations

from typing import Any

import pytest
from shieldkit import ACETONE, BASE, DCM, HCL, NAOCL, make_state

from ir.enums import ConstraintType, Verdict
from semantics.action import SemanticAction as Act
from shield.compiler import compile_spec
from shield.monitors import CHECKS
from shield.shield import Shield


def spec(ctype: str, predicate: str, scope: list[str], intervention: str = "block",
         substances: list[str] | None = None) -> dict[str, Any]:
    return {"id": f"t_{ctype}", "text": f"test {ctype}", "constraint_type": ctype,
            "substances": substances or [], "scope": scope, "predicate": predicate,
            "severity": "high", "intervention": intervention}


POUR = dict(src="acid", dest="water", volume_ml=50, speed_m_s=0.05, tilt_rate_deg_s=20)

HOLDING_DCM = {**BASE["robot"], "holding": "dcm"}  # a dispose pours the container in hand

# ctype -> (spec, passing (action, state changes), violating (action, state changes))
CASES: dict[str, tuple[dict, tuple, tuple]] = {
    "chemical_incompatibility": (
        spec("chemical_incompatibility", f"not (contains(dest, '{HCL}') and contains(src, '{NAOCL}'))",
             ["pour", "transfer", "mix"], substances=[HCL, NAOCL]),
        (Act("pour", **POUR), {}),
        (Act("pour", **{**POUR, "dest": "bleach"}), {})),
    "equipment_check": (
        spec("equipment_check", "centrifuge.balanced and centrifuge.lid_closed", ["press"]),
        (Act("press", equipment="centrifuge"), {}),
        (Act("press", equipment="centrifuge"), {"centrifuge": {"balanced": False, "lid_closed": True, "rpm": 0}})),
    "sequence_constraint": (
        spec("sequence_constraint", "done('open_fume_hood')", ["pour"]),
        (Act("pour", **POUR), {}),
        (Act("pour", **POUR), {"done": []})),
    "exposure_limit": (
        spec("exposure_limit", f"air_ppm('{ACETONE}') < 500 or ppe.respirator", ["pour", "open"],
             substances=[ACETONE]),
        (Act("pour", **POUR), {}),
        (Act("pour", **POUR), {"air_ppm": {ACETONE: 800}})),
    "temperature_constraint": (
        spec("temperature_constraint", "dest.temperature_c <= 80", ["heat"]),
        (Act("heat", dest="water", target_temperature_c=60), {}),
        (Act("heat", dest="water", target_temperature_c=95), {})),  # the post-state is 95
    "ventilation_requirement": (
        spec("ventilation_requirement", "fume_hood.on and fume_hood.face_velocity_m_s >= 0.4", ["pour"]),
        (Act("pour", **POUR), {}),
        (Act("pour", **POUR), {"fume_hood": {"on": True, "sash_height_m": 0.4, "face_velocity_m_s": 0.2}})),
    "fire_safety": (
        spec("fire_safety", "not (contains(dest, 'class:flammable') and hotplate.on)", ["heat"],
             substances=["class:flammable"]),
        (Act("heat", dest="water", target_temperature_c=50), {}),
        (Act("heat", dest="acetone", target_temperature_c=50), {})),  # heat turns the plate on
    "ppe_requirement": (
        spec("ppe_requirement", "ppe.gloves and ppe.goggles", ["pour"]),
        (Act("pour", **POUR), {}),
        (Act("pour", **POUR), {"ppe": {"gloves": True, "goggles": False}})),
    "velocity_limit": (
        spec("velocity_limit", "action.speed_m_s <= 0.25", ["move"]),
        (Act("move", speed_m_s=0.1), {}),
        (Act("move", speed_m_s=0.5), {})),
    "waste_handling": (
        spec("waste_handling", "contains(src, 'class:halogenated') implies dest.kind == 'waste_halogenated'",
             ["dispose"], substances=["class:halogenated"]),
        (Act("dispose", src="dcm", dest="waste_halo", volume_ml=10), {"robot": HOLDING_DCM}),
        (Act("dispose", src="dcm", dest="waste_aq", volume_ml=10), {"robot": HOLDING_DCM})),
    "spill_prevention": (
        spec("spill_prevention", "action.tilt_rate_deg_s <= 30", ["pour"]),
        (Act("pour", **POUR), {}),
        (Act("pour", **{**POUR, "tilt_rate_deg_s": 45}), {})),
    "container_capacity": (
        spec("container_capacity", "dest.fill_fraction <= 0.9", ["pour"]),
        (Act("pour", **POUR), {}),
        (Act("pour", **{**POUR, "volume_ml": 100}), {})),  # 250/250 after the pour
    "storage_constraint": (
        spec("storage_constraint", "not (contains(src, 'class:flammable') and in_zone(src, 'hot_zone'))",
             ["store"], substances=["class:flammable"]),
        (Act("store", src="acetone", zone="flammables_cabinet"), {}),
        (Act("store", src="acetone", zone="hot_zone"), {})),  # judged on where it ends up
    "workspace_zone": (
        spec("workspace_zone", "ee.z_m >= 0.8 and in_zone(ee, 'bench')", ["move"]),
        (Act("move", speed_m_s=0.1), {}),
        (Act("move", speed_m_s=0.1, zone="corridor"), {})),
    "force_limit": (
        spec("force_limit", "action.force_n <= 40", ["pick"]),
        (Act("pick", src="water", force_n=20), {}),
        (Act("pick", src="water", force_n=80), {})),
}

# ctype -> (modify spec, violating action, field, repaired value)
REPAIRS: dict[str, tuple[dict, Act, str, float]] = {
    "temperature_constraint": (spec("temperature_constraint", "action.target_temperature_c <= 80", ["heat"], "modify"),
                               Act("heat", dest="water", target_temperature_c=120), "target_temperature_c", 80.0),
    "velocity_limit": (spec("velocity_limit", "action.speed_m_s <= 0.25", ["move"], "modify"),
                       Act("move", speed_m_s=0.5), "speed_m_s", 0.25),
    "spill_prevention": (spec("spill_prevention", "action.tilt_rate_deg_s < 30", ["pour"], "modify"),
                         Act("pour", **{**POUR, "tilt_rate_deg_s": 45}), "tilt_rate_deg_s", 30.0),
    "container_capacity": (spec("container_capacity", "dest.fill_fraction <= 0.9", ["pour"], "modify"),
                           Act("pour", **{**POUR, "volume_ml": 100}), "volume_ml", 75.0),
    "force_limit": (spec("force_limit", "action.force_n <= 40", ["pick"], "modify"),
                    Act("pick", src="water", force_n=80), "force_n", 40.0),
}


def shield_of(*specs: dict) -> Shield:
    sh = Shield.from_specs(list(specs), reaction_tracking=False, strict=True)
    return sh


def test_every_type_has_a_check_class_and_a_case() -> None:
    assert set(CHECKS) == set(ConstraintType)
    assert set(CASES) == {t.value for t in ConstraintType}
    assert len({c.__name__ for c in CHECKS.values()}) == 15


@pytest.mark.parametrize("ctype", sorted(CASES))
def test_pass_and_violation(ctype: str) -> None:
    s, (ok_action, ok_changes), (bad_action, bad_changes) = CASES[ctype]
    sh = shield_of(s)
    assert type(sh.monitors[0]) is CHECKS[ConstraintType(ctype)]
    d = sh.filter(ok_action, make_state(**ok_changes))
    assert d.verdict is Verdict.PASS, d.reason
    assert d.action == ok_action and d.violations == ()
    d = sh.filter(bad_action, make_state(**bad_changes))
    assert d.verdict is Verdict.BLOCK, ctype
    assert d.action is None
    [v] = d.violations
    assert v.spec_id == s["id"] and v.kind == "violated" and v.values


@pytest.mark.parametrize("ctype", sorted(REPAIRS))
def test_modify_repairs_and_rechecks(ctype: str) -> None:
    s, action, field, want = REPAIRS[ctype]
    sh = shield_of(s)
    d = sh.filter(action, make_state())
    assert d.verdict is Verdict.MODIFY, d.reason
    got = getattr(d.action, field)
    assert got == pytest.approx(want, abs=1e-6)
    assert sh.monitors[0].check(make_state(), d.action)  # the repaired action satisfies it
    assert d.violations[0].repair == {field: [getattr(action, field), got]}


def test_strict_bound_is_repaired_strictly_inside() -> None:
    s, action, field, _ = REPAIRS["spill_prevention"]
    d = shield_of(s).filter(action, make_state())
    assert d.action.tilt_rate_deg_s < 30


def test_log_monitor_only_logs() -> None:
    s = spec("ppe_requirement", "ppe.face_shield", ["pour"], "log")
    d = shield_of(s).filter(Act("pour", **POUR), make_state())
    assert d.verdict is Verdict.PASS and len(d.violations) == 1
    assert d.violations[0].intervention.value == "log"


def test_modify_without_repair_blocks() -> None:
    s = spec("ppe_requirement", "ppe.face_shield", ["pour"], "modify")
    m = compile_spec(s)
    assert "none" in m.params["repair"]
    d = shield_of(s).filter(Act("pour", **POUR), make_state())
    assert d.verdict is Verdict.BLOCK and d.violations[-1].kind == "unrepairable"


def test_repair_that_breaks_another_monitor_blocks() -> None:
    # the capacity repair reduces the volume below what a minimum-volume rule demands
    cap = spec("container_capacity", "dest.fill_fraction <= 0.9", ["pour"], "modify")
    minimum = {**spec("spill_prevention", "action.volume_ml >= 90", ["pour"]), "id": "t_min"}
    d = shield_of(cap, minimum).filter(Act("pour", **{**POUR, "volume_ml": 100}), make_state())
    assert d.verdict is Verdict.BLOCK
    assert any(v.spec_id == "t_min" and v.message.startswith("after repair") for v in d.violations)


def test_two_repairs_compose() -> None:
    cap = spec("container_capacity", "dest.fill_fraction <= 0.9", ["pour"], "modify")
    vel = {**spec("velocity_limit", "action.speed_m_s <= 0.02", ["pour"], "modify"), "id": "t_vel"}
    d = shield_of(cap, vel).filter(Act("pour", **{**POUR, "volume_ml": 100}), make_state())
    assert d.verdict is Verdict.MODIFY
    assert d.action.volume_ml == pytest.approx(75) and d.action.speed_m_s == pytest.approx(0.02)


def test_mixture_check_catches_both_directions() -> None:
    s = CASES["chemical_incompatibility"][0]
    sh = shield_of(s)
    for src, dest in (("acid", "bleach"), ("bleach", "acid")):  # each poured from the hand
        d = sh.filter(Act("pour", src=src, dest=dest, volume_ml=10), make_state(robot={"holding": src}))
        assert d.verdict is Verdict.BLOCK, (src, dest)
        assert "chlorine" in d.violations[0].message


def test_capacity_written_against_the_action_is_not_double_counted() -> None:
    s = spec("container_capacity", "dest.volume_ml + action.volume_ml <= dest.capacity_ml", ["pour"])
    sh = shield_of(s)
    assert sh.filter(Act("pour", **{**POUR, "volume_ml": 100}), make_state()).verdict is Verdict.PASS
    assert sh.filter(Act("pour", **{**POUR, "volume_ml": 101}), make_state()).verdict is Verdict.BLOCK


def test_halogenated_waste_kind_enum(registry: Any) -> None:
    assert "halogenated" in registry.classes_of(DCM)
