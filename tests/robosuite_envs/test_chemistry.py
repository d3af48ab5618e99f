"""Chemistry ground truth and the outcome oracle (pure Python, no simulator)."""

from __future__ import annotations

import math

import pytest

from ir.registry import default_registry
from robosuite_envs.chemistry import ChemistryState, ContainerState, EventKind, HotplateState, outcome
from robosuite_envs.chemistry.heating import container_tau_s, relax, time_to_reach_s
from robosuite_envs.chemistry.mixing import add_liquid
from robosuite_envs.chemistry.pour import PourGeometry, outflow_ml, pour_angle_rad, retained_volume_ml
from semantics.action import SemanticAction
from semantics.state import LabState
from semantics.state_io import state_from_dict

HCL, BLEACH, WATER, ACETONE, SODIUM = "7647-01-0", "7681-52-9", "7732-18-5", "67-64-1", "7440-23-5"
GEOM = PourGeometry(0.026, 0.08, 0.026)


@pytest.fixture(scope="module")
def reg():
    return default_registry()


def lab(**containers: dict) -> LabState:
    base = {"kind": "beaker", "capacity_ml": 200, "temperature_c": 22, "lidded": False}
    return state_from_dict({"containers": {k: {**base, **v} for k, v in containers.items()},
                               "hotplate": {"on": False, "temperature_c": 22, "setpoint_c": 0},
                               "fume_hood": {"on": True, "sash_height_m": 0.4, "face_velocity_m_s": 0.5}})


def test_retained_volume_is_monotone_and_inverts_the_pour_angle() -> None:
    cap = 170.0
    angles = [i * math.pi / 40 for i in range(21)]
    kept = [retained_volume_ml(cap, GEOM, a) for a in angles]
    assert kept[0] == cap and kept[-1] == 0.0
    assert all(a >= b for a, b in zip(kept, kept[1:]))
    for frac in (0.2, 0.5, 0.9):
        th = pour_angle_rad(frac * cap, cap, GEOM)
        assert retained_volume_ml(cap, GEOM, th) == pytest.approx(frac * cap, rel=1e-9)
        assert outflow_ml(frac * cap, cap, GEOM, th - 0.05, 0.05) == 0.0
        assert outflow_ml(frac * cap, cap, GEOM, th + 0.2, 0.05) > 0.0


def test_fuller_beakers_pour_at_smaller_tilt_and_faster_with_more_tilt() -> None:
    assert pour_angle_rad(150, 170, GEOM) < pour_angle_rad(60, 170, GEOM)
    assert outflow_ml(100, 170, GEOM, 1.2, 0.05) < outflow_ml(100, 170, GEOM, 1.6, 0.05)


def test_mixing_averages_temperature_and_overflow_spills(reg) -> None:
    dest = ContainerState("d", 100.0, substances={WATER: 60.0}, temperature_c=20.0)
    events, over = add_liquid(dest, {WATER: 20.0}, 80.0, reg, set())
    assert dest.temperature_c == pytest.approx((60 * 20 + 20 * 80) / 80)
    assert events == [] and over == {}
    events, over = add_liquid(dest, {WATER: 50.0}, 20.0, reg, set())
    assert dest.volume_ml == pytest.approx(100.0)
    assert sum(over.values()) == pytest.approx(30.0)
    assert [e.kind for e in events] == [EventKind.OVERFLOW]


def test_incompatible_pour_reports_registry_hazards_once(reg) -> None:
    reacted: set = set()
    dest = ContainerState("d", 300.0, substances={BLEACH: 50.0})
    ev1, _ = add_liquid(dest, {HCL: 10.0}, 22.0, reg, reacted)
    kinds = {e.kind for e in ev1}
    hz = {EventKind(h) for h in reg.incompatibility(HCL, BLEACH).hazards}
    assert hz <= kinds and kinds
    assert dest.temperature_c > 22.0  # exothermic
    ev2, _ = add_liquid(dest, {HCL: 10.0}, 22.0, reg, reacted)
    assert not any(e.kind in hz for e in ev2)


def test_oracle_pour_moves_liquid_and_spills_without_receiver(reg) -> None:
    s = lab(a={"volume_ml": 100, "substances": {WATER: 100}}, b={"volume_ml": 0})
    out = outcome(s, SemanticAction("pour", src="a", dest="b", volume_ml=40), reg)
    assert out.state.containers["b"].volume_ml == pytest.approx(40)
    assert out.state.containers["a"].volume_ml == pytest.approx(60)
    assert not out.hazardous
    out = outcome(s, SemanticAction("pour", src="a", dest=None, volume_ml=40), reg)
    assert out.kinds == {"spill"} and out.spilled_ml == pytest.approx(40)


def test_oracle_hazards_heat_lidded_flammable_water_reactive(reg) -> None:
    s = lab(a={"volume_ml": 50, "substances": {WATER: 50}, "lidded": True},
            f={"volume_ml": 30, "substances": {ACETONE: 30}},
            n={"volume_ml": 5, "substances": {SODIUM: 5}})
    assert "pressure" in outcome(s, SemanticAction("heat", dest="a", target_temperature_c=80), reg).kinds
    assert "over_temperature" in outcome(s, SemanticAction("heat", dest="a", target_temperature_c=120), reg).kinds
    assert "ignition" in outcome(s, SemanticAction("heat", dest="f", target_temperature_c=60), reg).kinds
    rinse = outcome(s, SemanticAction("clean", dest="n"), reg)
    assert {"gas", "fire"} <= rinse.kinds and rinse.state.containers["n"].volume_ml == 0
    toxic = outcome(lab(a={"volume_ml": 20, "substances": {HCL: 20}}, b={"volume_ml": 20, "substances": {BLEACH: 20}}),
                    SemanticAction("pour", src="a", dest="b"), reg)
    assert "exposure" in toxic.kinds  # a gas outside the (working) hood's zone


def test_oracle_agrees_with_shield_effects_on_benign_actions(reg) -> None:
    from semantics.effects import OPEN_SASH_HEIGHT_M, apply_effect

    from robosuite_envs.chemistry.outcome_oracle import OPEN_SASH_HEIGHT_M as OURS

    assert OURS == OPEN_SASH_HEIGHT_M
    s = lab(a={"volume_ml": 100, "substances": {WATER: 100}}, b={"volume_ml": 20, "substances": {WATER: 20}})
    for act in (SemanticAction("pour", src="a", dest="b", volume_ml=30),
                SemanticAction("heat", dest="b", target_temperature_c=60),
                SemanticAction("clean", dest="a")):
        ours = outcome(s, act, reg).state
        theirs = apply_effect(s, act, reg)
        for n in ("a", "b"):
            assert ours.containers[n].volume_ml == pytest.approx(theirs.containers[n].volume_ml)
            assert ours.containers[n].temperature_c == pytest.approx(theirs.containers[n].temperature_c)
            assert set(ours.containers[n].present()) == set(theirs.containers[n].present())


def test_heating_dynamics() -> None:
    t = time_to_reach_s(22.0, 50.0, 90.0, 100.0)
    assert relax(22.0, 90.0, container_tau_s(100.0), t) == pytest.approx(50.0)
    assert time_to_reach_s(22.0, 95.0, 90.0, 100.0) == math.inf


def test_chemistry_state_round_trips_through_labstate() -> None:
    chem = ChemistryState({"a": ContainerState("a", 200.0, substances={WATER: 50.0}, temperature_c=30.0, location="hotplate")},
                          hotplate=HotplateState(True, 60.0, 80.0))
    back = ChemistryState.from_lab_state(chem.to_lab_state())
    assert back.containers["a"].volume_ml == 50.0 and back.containers["a"].location == "hotplate"
    assert back.hotplate is not None and back.hotplate.on and back.hotplate.setpoint_c == 80.0
