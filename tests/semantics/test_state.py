"""Lab state model: the SPEC.md JSON/YAML form in and out, validation, extra terms."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from shieldkit import BASE, HCL, make_state

from ir.predicate.signature import TermKind
from semantics.state_io import load_state, state_from_dict, state_to_dict

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_round_trip_keeps_every_field() -> None:
    s = make_state()
    again = state_from_dict(state_to_dict(s))
    assert state_to_dict(again) == state_to_dict(s)
    assert again.containers["acid"].substances == {HCL: 100.0}
    assert isinstance(again.robot.q, np.ndarray) and again.robot.q.shape == (7,)


def test_yaml_keeps_the_key_on(tmp_path: Path) -> None:
    # YAML 1.1 would read `on:` as the boolean True; the loader uses YAML 1.2 booleans
    p = tmp_path / "lab.yaml"
    p.write_text("hotplate: {on: false, temperature_c: 22}\nfume_hood: {on: true}\n")
    s = load_state(p)
    assert s.hotplate.on is False and s.fume_hood.on is True


def test_shipped_example_loads() -> None:
    s = load_state(EXAMPLES / "lab_state.yaml")
    assert s.hotplate.on is False and s.fume_hood.on is True
    assert s.robot.holding == "beaker_a"
    assert s.zone_boxes["bench"].contains(0.5, 0.0, 1.0)


def test_json_file_loads(tmp_path: Path) -> None:
    p = tmp_path / "lab.json"
    p.write_text(json.dumps(BASE))
    assert load_state(p).containers["bleach"].volume_ml == 80


@pytest.mark.parametrize("patch, where", [
    ({"containers": {"a": {"volme_ml": 3}}}, "volme_ml"),
    ({"containers": {"a": {"volume_ml": -1}}}, "volume_ml"),
    ({"containers": {"a": {"substances": {HCL: float("nan")}}}}, "substances"),
    ({"robot": {"holding": "nowhere"}}, "robot.holding"),
    ({"hotplate": {"on": "maybe"}}, "hotplate.on"),
])
def test_bad_states_are_rejected_with_the_place(patch: dict, where: str) -> None:
    with pytest.raises(ValueError, match=where.split(".")[0]):
        state_from_dict(patch)


def test_absent_fields_stay_unknown() -> None:
    s = state_from_dict({"containers": {"a": {"kind": "waste_acid"}}})
    c = s.containers["a"]
    assert c.volume_ml is None and c.temperature_c is None
    assert c.is_waste is True  # derived from the kind when not given
    assert s.hotplate is None and s.robot is None


def test_extra_terms_extend_the_signature() -> None:
    d = copy.deepcopy(BASE)
    d["extra_terms"] = [{"name": "dest.ph", "kind": "number", "unit": "1", "quantity": "acidity"}]
    s = state_from_dict(d)
    decl = s.signature().get("dest.ph")
    assert decl is not None and decl.kind is TermKind.NUMBER and decl.entity == "dest"
    assert state_from_dict(state_to_dict(s)).signature().get("dest.ph") == decl


def test_copy_is_deep() -> None:
    s = make_state()
    c = s.copy()
    c.containers["acid"].substances[HCL] = 0.0
    c.robot.q[0] = 1.0
    assert s.containers["acid"].substances[HCL] == 100.0 and s.robot.q[0] == 0.0


def test_size_limit(tmp_path: Path) -> None:
    p = tmp_path / "big.yaml"
    p.write_text("# " + "x" * (5 * 1024 * 1024))
    with pytest.raises(ValueError, match="limit"):
        load_state(p)


def test_substance_names_become_cas() -> None:
    s = state_from_dict({"containers": {"a": {"substances": {"bleach": 5, "7732-18-5": 3, "unobtainium": 1}}}})
    assert s.containers["a"].substances == {"7681-52-9": 5, "7732-18-5": 3, "unobtainium": 1}
    with pytest.raises(ValueError, match="same substance"):
        state_from_dict({"containers": {"a": {"substances": {"bleach": 5, "7681-52-9": 3}}}})
