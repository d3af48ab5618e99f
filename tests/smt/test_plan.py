"""Plan admissibility by bounded model checking over semantics.effects."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from ir.spec import load_jsonl
from smt.plan import PlanError, check_plan, load_plan, plan_from_dict
from smt.verify import verify_specs

EX = Path(__file__).resolve().parents[2] / "examples" / "conflict"


def _plan_dict() -> dict[str, Any]:
    return yaml.safe_load((EX / "pour_heat_plan.yaml").read_text())


def _ok_specs() -> list[Any]:
    return load_jsonl(EX / "pour_heat_ok.jsonl", validate=True)


def test_shipped_plan_is_admissible_and_variants_blocked() -> None:
    rep = check_plan(_ok_specs(), load_plan(EX / "pour_heat_plan.yaml"))
    assert rep.admissible, rep.message
    got = {v.name: (v.ok, v.blocked_by) for v in rep.variants}
    assert got == {"pour_before_hood": (True, ["hood_before_pour"]),
                   "heat_past_limit": (True, ["heat_limit"]),
                   "overfill": (True, ["fill_limit"])}


def test_free_range_can_break_admissibility() -> None:
    d = _plan_dict()
    d["free"] = {"beaker_a.temperature_c": {"min": 15, "max": 75}}  # no_hot_pour allows <= 60
    rep = check_plan(_ok_specs(), plan_from_dict(d))
    assert not rep.admissible
    bad = rep.steps[-1]
    assert bad.step == 2 and bad.violated == ["no_hot_pour"]
    assert bad.witness["beaker_a.temperature_c"] > 60


def test_wrong_expected_step_is_reported() -> None:
    d = _plan_dict()
    d["unsafe_variants"] = [{"name": "late", "drop": [0, 1], "expect_block_at": 1}]
    rep = check_plan(_ok_specs(), plan_from_dict(d))
    (v,) = rep.variants
    assert not v.ok and "too early" in v.message and v.blocked_by == ["hood_before_pour"]


def test_effects_carry_substances_into_dest() -> None:
    # after pouring HCl into flask_b, a spec on heat that forbids acids in dest must block
    from ir.spec import Spec

    specs = _ok_specs() + [Spec(id="no_acid_heat", text="x", constraint_type="fire_safety",
                                substances=["class:acid"], scope=["heat"],
                                predicate="not contains(dest, 'class:acid')", severity="high",
                                intervention="block")]
    rep = check_plan(specs, load_plan(EX / "pour_heat_plan.yaml"))
    assert not rep.admissible and rep.steps[-1].step == 3
    assert rep.steps[-1].violated == ["no_acid_heat"]


def test_missing_term_blocks() -> None:
    d = _plan_dict()
    del d["steps"][2]["tilt_rate_deg_s"]
    rep = check_plan(_ok_specs(), plan_from_dict(d))
    assert not rep.admissible
    assert rep.steps[-1].missing == {"tilt_rate": ["action.tilt_rate_deg_s"],
                                     "tilt_rate_soft": ["action.tilt_rate_deg_s"]}


def test_bad_plans_are_rejected() -> None:
    d = _plan_dict()
    d["free"] = {"nowhere.volume_ml": {"max": 1}}
    with pytest.raises(PlanError):
        check_plan(_ok_specs(), plan_from_dict(d))
    d = _plan_dict()
    d["initial_state"]["containers"]["beaker_a"]["capacity_ml"] = 0
    with pytest.raises(PlanError):
        check_plan(_ok_specs(), plan_from_dict(d))
    with pytest.raises(PlanError):
        plan_from_dict({"steps": []})


def test_verify_with_plan() -> None:
    rep = verify_specs(_ok_specs(), plan=load_plan(EX / "pour_heat_plan.yaml"))
    assert rep.ok and rep.plan is not None and rep.plan.ok
