"""policy.plans: the nominal plan check shares one prepared checker per spec file."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from ir.spec import load_jsonl
from policy.plans import check_nominal_plan, plan_checker
from semantics.state_io import state_from_dict

EX = Path(__file__).resolve().parents[2] / "examples"
BEAKER = {"kind": "beaker", "material": "glass", "capacity_ml": 250, "temperature_c": 22, "lidded": False,
          "labeled": True, "is_waste": False, "location": "bench"}


def test_policy_shares_one_checker_per_spec_file(tmp_path: Path) -> None:
    f = tmp_path / "specs.jsonl"
    f.write_text((EX / "sop" / "pour_heat_specs.jsonl").read_text())
    a = plan_checker(f)
    assert plan_checker(f) is a
    env = SimpleNamespace(ACTION_TAGS=("pick", "transport", "pour", "place"), SRC="beaker_src", DEST="beaker_dest")
    for vol in (150.0, 240.0):
        state = state_from_dict({
            "containers": {"beaker_src": {**BEAKER, "volume_ml": vol, "substances": {"7732-18-5": vol}},
                           "beaker_dest": {**BEAKER, "volume_ml": 100.0, "substances": {"7732-18-5": 100.0}}},
            "fume_hood": {"on": True, "sash_height_m": 0.4, "face_velocity_m_s": 0.5},
            "ppe": {"gloves": True, "goggles": True, "lab_coat": True, "face_shield": False, "respirator": False},
            "robot": {"holding": None, "ee": {"x_m": 0.0, "y_m": 0.0, "z_m": 1.0, "speed_m_s": 0.0}}})
        assert check_nominal_plan(a, env, state) == check_nominal_plan(load_jsonl(f), env, state)
    f.write_text(f.read_text() + "\n")  # another version of the file: another checker
    assert plan_checker(f) is not a
