"""semantics.meaning: one definition of what a monitor evaluates, read by shield and smt."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from ir.enums import ActionTag, ConstraintType
from ir.predicate import ast as A
from ir.predicate import parse
from ir.spec import load_jsonl, validate_spec
from semantics.effects import TRANSFER_TAGS
from semantics.meaning import RULES, CompileError, contact, spec_meaning
from shield.compiler import compile_spec
from shield.monitors import CHECKS
from smt.generate import generate_specs

EX = Path(__file__).resolve().parents[2] / "examples"
HCL, NAOCL = "7647-01-0", "7681-52-9"


def _spec(**kw: Any) -> dict[str, Any]:
    base = {"id": "t1", "text": "t", "constraint_type": "chemical_incompatibility",
            "substances": [HCL, NAOCL], "scope": ["pour", "heat"],
            "predicate": f"not (contains(dest, '{HCL}') and contains(src, '{NAOCL}'))",
            "severity": "high", "intervention": "block"}
    return {**base, **kw}


def test_every_type_has_a_rule_and_the_monitor_classes_take_it() -> None:
    assert set(RULES) == set(ConstraintType)
    for ctype, cls in CHECKS.items():
        assert (cls.POST_STATE, cls.REPAIR_FIELDS) == (RULES[ctype].post_state, RULES[ctype].repair_fields)


def test_the_runtime_monitor_evaluates_the_spec_meaning(registry: Any) -> None:
    """For every spec of the examples and a generated set, per tag of its scope and for each
    device: the compiled monitor's meaning is the semantics layer's meaning."""
    specs = list(load_jsonl(EX / "sop" / "pour_heat_specs.jsonl")) + list(load_jsonl(EX / "hcl_bleach.jsonl"))
    specs += generate_specs(120, seed=5, registry=registry)
    n = 0
    for s in specs:
        try:
            mon = compile_spec(s, registry)
        except CompileError:
            with pytest.raises(CompileError):
                spec_meaning(s, registry)
            continue
        sm = spec_meaning(s, registry)
        assert sm.repair_fields == type(mon).REPAIR_FIELDS
        for tag in sm.scope:
            for equipment in (None, "hotplate", "fume_hood", "centrifuge"):
                assert mon.meaning(tag, equipment) == sm.meaning(tag, equipment), (s.id, tag, equipment)
                n += 1
    assert n > 200


def test_mixture_condition_replaces_the_one_direction_predicate(registry: Any) -> None:
    sm = spec_meaning(_spec(), registry)
    assert sm.meaning(ActionTag.POUR) == A.Not(contact(HCL, NAOCL))  # both directions
    assert sm.meaning(ActionTag.HEAT) == sm.expr  # not a mixing tag: P as written, pre-state only
    assert ActionTag.POUR in TRANSFER_TAGS


def test_state_invariants_are_also_checked_after_the_action(registry: Any) -> None:
    sm = spec_meaning(_spec(id="cap", constraint_type="container_capacity", substances=[],
                            scope=["pour"], predicate="dest.volume_ml <= 200", intervention="modify"),
                      registry)
    after = parse("dest.volume_ml + action.volume_ml <= 200")
    assert sm.meaning("pour") == A.And(sm.expr, after)
    assert sm.repair_fields == ("volume_ml",)


def test_rejections_carry_the_reason(registry: Any) -> None:
    with pytest.raises(CompileError, match="action.volume_ml, which no action in its scope"):
        spec_meaning(_spec(id="v", constraint_type="container_capacity", substances=[], scope=["heat"],
                           predicate="action.volume_ml <= 50"), registry)
    with pytest.raises(CompileError) as e:
        spec_meaning(_spec(id="bad", predicate="contains(dest,"), registry)
    assert e.value.spec_id == "bad" and e.value.reason
    checked = validate_spec(load_jsonl(EX / "hcl_bleach.jsonl")[0], registry)
    assert spec_meaning(checked, registry).expr == checked.expr
