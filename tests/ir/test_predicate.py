"""Predicate language: parsing, canonical printing, type checking, evaluation, bounds."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from ir.predicate import (
    DictEnv,
    EvaluationError,
    MissingTermError,
    PredicateSyntaxError,
    PredicateTooLargeError,
    PredicateTypeError,
    Signature,
    TermDecl,
    TermKind,
    UnknownTermError,
    evaluate,
    parse,
    to_text,
)
from ir.predicate import ast as A
from ir.predicate.signature import Quantity
from ir.predicate.strategies import predicates


@settings(max_examples=300, deadline=None)
@given(predicates())
def test_print_parse_roundtrip(expr: A.Expr) -> None:
    text = to_text(expr)
    assert parse(text) == expr
    assert to_text(parse(text)) == text


@pytest.mark.parametrize(
    "text, canonical",
    [
        ("80 < dest.temperature_c", "80 < dest.temperature_c"),
        ("(dest.temperature_c>80.0)", "dest.temperature_c > 80"),
        ("not (contains(dest,'7647-01-0') and contains(src, '7681-52-9'))",
         "not (contains(dest, '7647-01-0') and contains(src, '7681-52-9'))"),
        ("a_ok implies b" if False else "ppe.gloves implies ppe.goggles implies ppe.lab_coat",
         "ppe.gloves implies ppe.goggles implies ppe.lab_coat"),
        ("(ppe.gloves implies ppe.goggles) implies ppe.lab_coat",
         "(ppe.gloves implies ppe.goggles) implies ppe.lab_coat"),
        ("dest.volume_ml - (src.volume_ml - 3) >= -2.5", "dest.volume_ml - (src.volume_ml - 3) >= -2.5"),
        ("dest.volume_ml - src.volume_ml - 3 >= - 2.5", "dest.volume_ml - src.volume_ml - 3 >= -2.5"),
        ("dest.kind == 'waste_halogenated' or not dest.is_waste",
         "dest.kind == 'waste_halogenated' or not dest.is_waste"),
        ("done('open_fume_hood') and in_zone(ee, 'fume_hood') and air_ppm('67-64-1') < 500",
         "done('open_fume_hood') and in_zone(ee, 'fume_hood') and air_ppm('67-64-1') < 500"),
        ("1.5e3 >= action.volume_ml", "1500 >= action.volume_ml"),
        ("true", "true"),
    ],
)
def test_canonical_form(text: str, canonical: str) -> None:
    assert to_text(parse(text)) == canonical


def test_precedence() -> None:
    e = parse("not ppe.gloves and ppe.goggles or ppe.lab_coat")
    assert e == A.Or(A.And(A.Not(A.Term("ppe.gloves")), A.Term("ppe.goggles")), A.Term("ppe.lab_coat"))
    e = parse("1 + 2 * dest.volume_ml > 3")
    assert e.left == A.Arith("+", A.Num(1.0), A.Arith("*", A.Num(2.0), A.Term("dest.volume_ml")))
    assert parse("-5 < dest.temperature_c").left == A.Num(-5.0)


@pytest.mark.parametrize(
    "text, error, fragment",
    [
        ("dest.temprature_c > 3", UnknownTermError, "dest.temperature_c"),
        ("", PredicateSyntaxError, "empty"),
        ("dest.volume_ml >", PredicateSyntaxError, "ends too early"),
        ("dest.volume_ml > > 3", PredicateSyntaxError, "column"),
        ("dest.volume_ml", PredicateTypeError, "condition"),
        ("dest.lidded + 1 > 2", PredicateTypeError, "number"),
        ("dest.kind == 'teapot'", PredicateTypeError, "not a value of dest.kind"),
        ("contains(beaker, '7647-01-0')", PredicateTypeError, "container role"),
        ("contains(dest, 'bleach')", PredicateTypeError, "CAS"),
        ("contains(dest, 'class:explosive')", PredicateTypeError, "unknown substance class"),
        ("air_ppm('class:acid') > 1", PredicateTypeError, "CAS"),
        ("dest.volume_ml < dest.lidded", PredicateTypeError, "compares numbers"),
        ("1e999 > dest.volume_ml", PredicateSyntaxError, "out of range"),
        ("dest.volume_ml > 1 \x00", PredicateSyntaxError, "unexpected character"),
        ("(" * 10_000 + "true" + ")" * 10_000, PredicateTooLargeError, "limit"),
        ("(" * 100 + "true" + ")" * 100, PredicateTooLargeError, "nest"),
        ("x" * 1_000_000, PredicateTooLargeError, "limit"),
    ],
)
def test_errors_are_precise(text: str, error: type, fragment: str) -> None:
    with pytest.raises(error) as info:
        parse(text)
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_long_flat_chain_is_bounded() -> None:
    text = " and ".join(["ppe.gloves"] * 200)
    with pytest.raises(PredicateTooLargeError):
        parse(text)


def test_extended_signature() -> None:
    sig = Signature.core().extend([TermDecl("dest.ph", TermKind.NUMBER, "dest", Quantity.ACIDITY, "pH")])
    with pytest.raises(UnknownTermError) as info:
        parse("dest.ph > 2")
    assert "extra_terms" in str(info.value)
    assert to_text(parse("dest.ph > 2", sig)) == "dest.ph > 2"


def _env(**terms: object) -> DictEnv:
    return DictEnv(terms=terms, contents={"dest": {"7647-01-0"}, "src": set()},
                   steps={"open_fume_hood"}, zones={"ee": {"bench"}}, air={"67-64-1": 12.0},
                   classes_of=lambda cas: frozenset({"acid", "corrosive"}) if cas == "7647-01-0" else frozenset())


def test_evaluate() -> None:
    env = _env(**{"dest.temperature_c": 85.0, "dest.volume_ml": 100.0, "dest.capacity_ml": 250.0,
                  "action.volume_ml": 200.0, "dest.kind": "beaker"})
    assert evaluate(parse("dest.temperature_c > 80"), env) is True
    assert evaluate(parse("dest.volume_ml + action.volume_ml <= 0.9 * dest.capacity_ml"), env) is False
    assert evaluate(parse("contains(dest, 'class:acid') and not contains(src, 'class:acid')"), env) is True
    assert evaluate(parse("done('open_fume_hood') and in_zone(ee, 'bench')"), env) is True
    assert evaluate(parse("air_ppm('67-64-1') < 500 and air_ppm('64-17-5') == 0"), env) is True
    assert evaluate(parse("dest.kind != 'flask' implies dest.temperature_c >= 85"), env) is True


def test_evaluate_missing_and_undefined() -> None:
    env = _env(**{"dest.volume_ml": 0.0})
    # Kleene: a missing term blocks only where the value depends on it
    assert evaluate(parse("false and dest.temperature_c > 1"), env) is False
    assert evaluate(parse("dest.temperature_c > 1 or true"), env) is True
    assert evaluate(parse("dest.temperature_c > 1 implies true"), env) is True
    with pytest.raises(MissingTermError) as info:
        evaluate(parse("true and dest.temperature_c > 1"), env)
    assert info.value.term == "dest.temperature_c"
    with pytest.raises(MissingTermError) as info:
        evaluate(parse("not (dest.temperature_c > 1 or src.volume_ml > 1)"), env)
    assert info.value.term == "dest.temperature_c"  # the left-most missing term
    with pytest.raises(EvaluationError):  # an evaluation error is never masked
        evaluate(parse("false and 1 / dest.volume_ml > 2"), env)
    with pytest.raises(EvaluationError):
        evaluate(parse("1 / dest.volume_ml > 2"), env)
    with pytest.raises(EvaluationError):
        evaluate(parse("dest.volume_ml > 2"), _env(**{"dest.volume_ml": float("nan")}))
