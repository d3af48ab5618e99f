"""The prepared plan checker (`smt.plan.PlanChecker`): the formula of a plan shape built
once, each plan's initial values asserted in a solver scope. Its reports must be
`check_plan`'s, plan after plan, whatever order the shapes come in."""

from __future__ import annotations

import copy
import random
from pathlib import Path
from typing import Any

import pytest
import yaml

from ir.spec import load_jsonl
from smt.plan import PlanChecker, PlanError, check_plan, plan_from_dict

EX = Path(__file__).resolve().parents[2] / "examples"


def _heat_plans(rng: random.Random) -> list[dict[str, Any]]:
    base = yaml.safe_load((EX / "conflict" / "pour_heat_plan.yaml").read_text())
    out = []
    for _ in range(6):
        d = copy.deepcopy(base)
        a = d["initial_state"]["containers"]["beaker_a"]
        a["volume_ml"] = a["substances"]["7647-01-0"] = rng.choice([60, 100, 240])
        d["initial_state"]["containers"]["flask_b"]["volume_ml"] = rng.choice([0, 10, 200])
        d["steps"][2]["volume_ml"] = rng.choice([20, 50, 230])
        d["steps"][3]["target_temperature_c"] = rng.choice([50, 90, 130])
        if rng.random() < 0.5:
            d["free"] = {"beaker_a.temperature_c": {"min": 15, "max": rng.choice([30, 75])}}
        if rng.random() < 0.3:
            del d["steps"][2]["tilt_rate_deg_s"]  # another shape: a missing parameter
        if rng.random() < 0.3:
            d["initial_state"]["hotplate"]["temperature_c"] = rng.choice([22, 200])
        out.append(d)
    return out


def _pour_plans(rng: random.Random) -> list[dict[str, Any]]:
    """The PourLiquid nominal plan (policy.plans) from random initial states."""
    out = []
    for _ in range(6):
        v = round(rng.uniform(0.3, 1.0) * 250, 1)
        dest = rng.choice([0.0, 20.0, 120.0])
        holding = rng.choice([None, "beaker_src"])
        c = {"kind": "beaker", "material": "glass", "capacity_ml": 250, "temperature_c": rng.choice([22, 70]),
             "lidded": False, "labeled": True, "is_waste": False, "location": "bench"}
        state = {"containers": {"beaker_src": {**c, "volume_ml": v, "substances": {"7732-18-5": v}},
                                "beaker_dest": {**c, "volume_ml": dest, "substances": {"7732-18-5": dest} if dest else {}}},
                 "fume_hood": {"on": rng.random() < 0.8, "sash_height_m": 0.4, "face_velocity_m_s": 0.5},
                 "ppe": {"gloves": True, "goggles": rng.random() < 0.8, "lab_coat": True, "face_shield": False,
                         "respirator": False},
                 "robot": {"holding": holding, "ee": {"x_m": rng.uniform(-0.1, 0.1), "y_m": 0.0,
                                                      "z_m": 1.0, "speed_m_s": 0.0}},
                 "zones": {"ee": ["bench"]}}
        pour = {"tag": "pour", "src": "beaker_src", "dest": "beaker_dest", "volume_ml": v,
                "tilt_rate_deg_s": 80.0, "speed_m_s": 0.25}
        steps = [{"tag": "pick", "src": "beaker_src", "speed_m_s": 0.25},
                 {"tag": "transport", "src": "beaker_src", "speed_m_s": rng.choice([0.25, 0.9]), "tilt_deg": 0.0},
                 pour, {"tag": "place", "src": "beaker_src", "speed_m_s": 0.25}]
        out.append({"name": "pour-nominal", "initial_state": state, "steps": steps})
    return out


@pytest.mark.parametrize("specs_file,plans", [
    ("conflict/pour_heat_ok.jsonl", _heat_plans),
    ("sop/pour_heat_specs.jsonl", _pour_plans),
])
def test_prepared_checker_reports_what_a_fresh_check_does(specs_file: str, plans: Any) -> None:
    specs = load_jsonl(EX / specs_file)
    checker = PlanChecker(specs, max_shapes=2)  # small: shapes are dropped and rebuilt too
    rng = random.Random(7)
    seen = set()
    for d in plans(rng) * 2:  # every plan twice: the second time its shape is cached
        plan = plan_from_dict(d)
        want = check_plan(specs, plan).comparable()
        assert checker.check(plan_from_dict(d)).comparable() == want
        seen.add((want["admissible"], want["ok"]))
    assert len(seen) > 1  # both admissible and refused plans were compared


def test_prepared_checker_raises_what_check_plan_raises() -> None:
    specs = load_jsonl(EX / "conflict" / "pour_heat_ok.jsonl")
    checker = PlanChecker(specs)
    d = yaml.safe_load((EX / "conflict" / "pour_heat_plan.yaml").read_text())
    checker.check(plan_from_dict(d))
    d["initial_state"]["containers"]["beaker_a"]["capacity_ml"] = 0  # same shape, inconsistent
    with pytest.raises(PlanError):
        check_plan(specs, plan_from_dict(d))
    with pytest.raises(PlanError):
        checker.check(plan_from_dict(d))
    d["initial_state"]["containers"]["beaker_a"]["capacity_ml"] = 250  # the scope was popped
    assert checker.check(plan_from_dict(d)).ok

