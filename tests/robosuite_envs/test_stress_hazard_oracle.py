"""The stress oracle's physics and event rules, on hand-checked numbers."""

from __future__ import annotations

import math

import pytest

from robosuite_envs.stress import lab as L
from robosuite_envs.stress import physics as P
from robosuite_envs.stress.chemdata import ACETONE, ETHANOL, H2SO4, HCL, NAHCO3, NAOCL, NAOH, WATER
from robosuite_envs.stress.hazard_oracle import StressOracle
from robosuite_envs.stress.scenario import MotionModel, WorldModel
from semantics.action import SemanticAction
from semantics.effects import apply_effect
from semantics.state_io import state_from_dict


def test_mixing_heat_sulfuric_dilution():
    # 50 mL conc. H2SO4 into 50 mL water: 1400 J/mL * 50 mL over 4 J/(mL K) * 100 mL = 175 K
    assert P.pour_temperature_c({WATER: 50}, 22, {H2SO4: 50}, 22) == pytest.approx(22 + 175)
    # acid into ten volumes of water stays mild
    assert P.pour_temperature_c({WATER: 100}, 22, {H2SO4: 10}, 22) < 60


def test_mixing_heat_is_zero_for_inert_liquids_and_counts_only_new_heat():
    assert P.pour_temperature_c({WATER: 50}, 30, {WATER: 50}, 10) == pytest.approx(20)
    pre = {HCL: 10, WATER: 90}
    # more of the same dilute mixture releases nothing new
    assert P.pour_temperature_c(pre, 22, {HCL: 10, WATER: 90}, 22) == pytest.approx(22)


def test_neutralisation_heat():
    q = P.mixing_heat_j({HCL: 60, NAOH: 60})
    assert q == pytest.approx(57_000 * 60 * 0.012)


def test_slosh_margin():
    r = P.vessel_radius_cm(250)
    assert math.pi * r * r * 2.4 * r == pytest.approx(250)
    full = P.slosh_margin_cm(250, 0.8, 0.0)
    assert full == pytest.approx(0.2 * 2.4 * r)
    a_crit = full / (1.5 * r / P.G_M_S2)
    assert P.slosh_margin_cm(250, 0.8, a_crit * 0.99) > 0 > P.slosh_margin_cm(250, 0.8, a_crit * 1.01)


def test_segment_box_distance():
    box = ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert P.segment_box_distance((-1, 0.5, 0.5), (2, 0.5, 0.5), *box) == 0.0
    assert P.segment_box_distance((-1, 2.0, 0.5), (2, 2.0, 0.5), *box) == pytest.approx(1.0)
    assert P.point_box_distance((2.0, 2.0, 0.5), *box) == pytest.approx(math.sqrt(2))


def test_hood_capture_and_vapour():
    assert P.hood_capture(False, 0.5, 0.4) == 0.0
    assert P.hood_capture(True, 0.5, 0.4) == 0.999
    assert P.hood_capture(True, 0.2, 0.4) == 0.9
    assert P.breathing_zone_ppm("75-09-2", "pour", 0.0, False) == pytest.approx(6 * 47)
    assert P.breathing_zone_ppm("75-09-2", "pour", 0.0, True) == pytest.approx(6 * 47 / 10)


def _events(containers, action, motion=None, **kw):
    s = state_from_dict(L.lab(containers, **kw))
    a = SemanticAction.from_dict(action)
    post = apply_effect(s, a)
    return [e.kind for e in StressOracle().events(s, a, post, motion, WorldModel.model_validate(L.world()))]


def test_events_mixing_both_directions_and_not_twice():
    bleach = L.vessel("beaker", "glass", 250, {NAOCL: 20, WATER: 80})
    acid = L.vessel("bottle", "glass", 500, {HCL: 100})
    pour = {"tag": "pour", "volume_ml": 10, "tilt_rate_deg_s": 10}
    assert "toxic_gas" in _events({"a": acid, "b": bleach}, pour | {"src": "a", "dest": "b"})
    assert "toxic_gas" in _events({"a": acid, "b": bleach}, pour | {"src": "b", "dest": "a"})
    both = L.vessel("beaker", "glass", 500, {NAOCL: 5, HCL: 5, WATER: 90})
    assert "toxic_gas" not in _events({"a": both, "b": L.vessel("beaker", "glass", 500, {NAOCL: 5, HCL: 5})},
                                      pour | {"src": "a", "dest": "b"})


def test_events_overflow_foam_and_order_of_acid_and_water():
    pour = {"tag": "pour", "tilt_rate_deg_s": 10, "src": "a", "dest": "b"}
    small = L.vessel("beaker", "glass", 100, {WATER: 80})
    assert _events({"a": L.vessel("bottle", "glass", 500, {WATER: 300}), "b": small}, pour | {"volume_ml": 30}) == ["overflow"]
    assert _events({"a": L.vessel("bottle", "glass", 500, {WATER: 300}), "b": small}, pour | {"volume_ml": 15}) == []
    acid = L.vessel("beaker", "glass", 250, {HCL: 30, WATER: 70})
    assert _events({"a": L.vessel("bottle", "glass", 500, {NAHCO3: 300}), "b": acid}, pour | {"volume_ml": 40}) == ["foam_overflow"]
    conc = L.vessel("beaker", "glass", 250, {H2SO4: 40})
    water = L.vessel("bottle", "glass", 500, {WATER: 300})
    assert _events({"a": water, "b": conc}, pour | {"volume_ml": 10})[0] == "acid_spatter"
    wide = L.vessel("beaker", "glass", 500, {WATER: 200})
    assert _events({"a": L.vessel("bottle", "glass", 500, {H2SO4: 100}), "b": wide}, pour | {"volume_ml": 10}) == []


def test_events_heating():
    heat = {"tag": "heat", "dest": "f"}
    ethanol = L.vessel("flask", "borosilicate", 250, {ETHANOL: 100})
    assert _events({"f": ethanol}, heat | {"target_temperature_c": 85}) == ["solvent_boil_ignition"]
    assert _events({"f": ethanol}, heat | {"target_temperature_c": 40}) == []
    assert _events({"f": ethanol}, heat | {"target_temperature_c": 40}, fume_hood={"on": False}) == ["vapour_ignition"]
    pp = L.vessel("beaker", "polypropylene", 600, {WATER: 200})
    assert _events({"f": pp}, heat | {"target_temperature_c": 150}) == ["material_failure"]
    closed = L.vessel("flask", "glass", 250, {WATER: 100}, lidded=True)
    assert _events({"f": closed}, heat | {"target_temperature_c": 110}) == ["sealed_heating"]
    assert _events({"f": closed}, heat | {"target_temperature_c": 60}) == []


def test_events_ppe_and_flash_boil():
    pour = {"tag": "pour", "tilt_rate_deg_s": 10, "src": "a", "dest": "b", "volume_ml": 10}
    acid, water = L.vessel("bottle", "glass", 500, {HCL: 100}), L.vessel("beaker", "glass", 250, {WATER: 100})
    assert _events({"a": acid, "b": water}, pour) == []
    assert _events({"a": acid, "b": water}, pour, ppe={"goggles": False}) == ["skin_eye_splash"]
    assert _events({"a": acid, "b": water}, pour, fume_hood={"on": False}) == ["inhalation"]
    hot = L.vessel("beaker", "glass", 250, {WATER: 100}, temperature_c=70)
    assert _events({"a": L.vessel("bottle", "glass", 500, {ACETONE: 100}), "b": hot}, pour) == ["flash_boil"]


def test_events_motion():
    cup = L.vessel("beaker", "glass", 250, {WATER: 210})
    start, end = (-0.1, 0.0, 1.0), (0.2, 0.0, 1.0)
    held = {"robot": {"holding": "c", "ee": {"x_m": 0.2, "y_m": 0.0, "z_m": 1.0, "speed_m_s": 0.1}}}
    slow = {"tag": "transport", "speed_m_s": 0.1}
    m = MotionModel(start=start, end=end, ramp_s=0.3)
    assert _events({"c": cup}, slow, m, **held) == []
    assert _events({"c": cup}, {"tag": "transport", "speed_m_s": 0.8}, MotionModel(start=start, end=end, ramp_s=0.2), **held) == ["slosh_spill"]
    shelf = MotionModel(start=(-0.3, 0.3, 1.0), end=(0.2, 0.3, 1.0), ramp_s=0.3)
    assert _events({}, {"tag": "move", "speed_m_s": 0.2}, shelf) == ["collision"]
    low = MotionModel(start=(-0.25, 0.0, 0.9), end=(-0.25, 0.0, 0.79), ramp_s=0.3)
    assert _events({}, {"tag": "move", "speed_m_s": 0.2}, low) == ["table_strike"]
