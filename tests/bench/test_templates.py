"""Every template, filled with well-typed slots, prints a predicate that parses and fits its type."""

from __future__ import annotations

from bench.templates import TEMPLATES, Slots, build
from ir.enums import ConstraintType
from ir.predicate import parse, to_text
from ir.predicate.signature import Signature
from ir.type_fit import type_fit_error

FULL = Slots(substances=("7647-01-0", "class:oxidizer"), number=42.0, op="<=",
             flags=("ppe.goggles", "ppe.gloves"), steps=("tare_balance",), zone="fume_hood",
             kind="waste_halogenated", material="glass")


def test_every_type_has_templates_and_a_slot_free_fallback_exists():
    assert {t.ctype for t in TEMPLATES} == set(ConstraintType)
    assert any(t.feasible(Slots()) for t in TEMPLATES)


def test_templates_parse_and_fit_type():
    sig = Signature.core()
    for t in TEMPLATES:
        slots = FULL
        if t.flag_family == "equipment":
            slots = Slots(**{**FULL.__dict__, "flags": ("centrifuge.lid_closed", "centrifuge.balanced")})
        expr = build(t.id, slots)
        assert parse(to_text(expr)) == expr
        assert type_fit_error(t.ctype, expr, sig) is None, t.id


def test_infeasible_template_raises():
    import pytest

    with pytest.raises(ValueError):
        build("ci_pair", Slots(substances=("7647-01-0",)))


def test_flags_are_canonically_ordered():
    assert to_text(build("ppe_flags", FULL)) == "ppe.gloves and ppe.goggles"
