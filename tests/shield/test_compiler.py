"""compile(spec) -> Monitor: whole or rejected with the reason, never half-compiled."""

from __future__ import annotations


import pytest
from shieldkit import HCL, NAOCL

from ir.enums import ActionTag
from semantics.meaning import CompileError
from shield.compiler import compile_spec, compile_specs
from shield.monitors import ContainerCapacityCheck, MaterialCompatibilityCheck
from shield.synthetic import template_specs

GOOD = {"id": "hcl_bleach_01", "text": "Do not mix HCl with bleach.", "constraint_type": "chemical_incompatibility",
        "substances": [HCL, NAOCL], "scope": ["pour", "transfer", "mix"],
        "predicate": f"not (contains(dest, '{HCL}') and contains(src, '{NAOCL}'))",
        "severity": "high", "intervention": "block"}


def test_compiles_with_parameters() -> None:
    m = compile_spec(GOOD)
    assert isinstance(m, MaterialCompatibilityCheck)
    assert m.scope == {ActionTag.POUR, ActionTag.TRANSFER, ActionTag.MIX}
    assert m.params["substances"] == {HCL: "hydrochloric acid", NAOCL: "sodium hypochlorite"}
    d = m.to_dict()
    assert d["check"] == "MaterialCompatibilityCheck" and d["predicate"].startswith("not")


def test_thresholds_are_recorded() -> None:
    m = compile_spec({**GOOD, "constraint_type": "container_capacity", "substances": [],
                      "predicate": "dest.fill_fraction <= 0.9", "intervention": "modify"})
    assert isinstance(m, ContainerCapacityCheck)
    assert m.params["thresholds"] == {"dest.fill_fraction <=": 0.9}
    assert m.params["repair"] == ["volume_ml"] and m.repairable


@pytest.mark.parametrize("patch, reason", [
    ({"predicate": "not (contains(dest, '7647-01-0') and"}, "predicate"),
    ({"predicate": "dest.volumeml < 3"}, "unknown term"),
    ({"substances": ["hydrochloric acid", NAOCL]}, "CAS"),
    ({"substances": ["class:acids", NAOCL]}, "class"),
    ({"constraint_type": "ppe_requirement"}, "ppe"),  # type fit: a PPE rule must read PPE
    ({"constraint_type": "velocity_limit", "substances": [], "predicate": "action.tilt_rate_deg_s <= 3",
      "scope": ["heat"]}, "no action in its scope"),
    ({"scope": []}, "scope"),
    ({"severity": "catastrophic"}, "severity"),
])
def test_rejections_carry_the_reason(patch: dict, reason: str) -> None:
    with pytest.raises(CompileError) as e:
        compile_spec({**GOOD, **patch})
    assert e.value.spec_id == "hcl_bleach_01"
    assert reason.lower() in e.value.reason.lower()


def test_compile_specs_keeps_going_and_summarises() -> None:
    specs = template_specs(30) + [{**GOOD, "id": "bad", "predicate": "nonsense ("}]
    report = compile_specs(specs)
    s = report.summary()
    assert s["compiled"] == 30 and s["rejected"] == 1 and len(s["by_type"]) == 15
    assert s["rejections"][0]["spec_id"] == "bad"


def test_each_monitor_exposes_expr_and_scope() -> None:
    for m in compile_specs(template_specs(15)).monitors:
        assert m.scope and m.expr is not None
        for tag in m.scope:
            assert m.meaning(tag) is not None
