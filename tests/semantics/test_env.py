"""StateEnv: how every kind of term resolves on a concrete state, and what is missing."""

from __future__ import annotations

import pytest
from shieldkit import ACETONE, HCL, make_state

from ir.predicate import evaluate, parse
from ir.predicate.errors import EvaluationError, MissingTermError
from ir.predicate.signature import Signature, TermDecl, TermKind, Quantity
from semantics.action import SemanticAction
from semantics.env import StateEnv

POUR = SemanticAction("pour", src="acid", dest="water", volume_ml=50, speed_m_s=0.05, tilt_rate_deg_s=20)


def ev(text: str, state=None, action=POUR, sig=None):
    return evaluate(parse(text, sig), StateEnv(state or make_state(), action))


def test_roles_and_fields() -> None:
    assert ev("dest.volume_ml == 150 and src.volume_ml == 100 and held.volume_ml == 100")
    assert ev("dest.fill_fraction == 0.6")
    assert ev("dest.kind == 'beaker' and not dest.lidded and dest.labeled and not dest.is_waste")
    assert ev("action.volume_ml + dest.volume_ml <= dest.capacity_ml")
    assert ev("ee.z_m == 1 and gripper.force_n == 5 and fume_hood.on and not hotplate.on")
    assert ev("ppe.gloves and not ppe.respirator and centrifuge.balanced")


def test_contains_cas_and_class() -> None:
    assert ev(f"contains(src, '{HCL}') and contains(src, 'class:acid') and not contains(dest, 'class:acid')")
    s = make_state(containers__acid__substances={HCL: 0.0}, containers__acid__volume_ml=0.0)
    assert ev(f"not contains(src, '{HCL}')", s)  # amount zero is absent (in an empty beaker)


def test_unknown_substance_makes_class_queries_missing() -> None:
    s = make_state(containers__water__substances={"50-00-0": 1.0, "1111-11-1": 2.0},
                   containers__water__volume_ml=3.0)
    with pytest.raises(MissingTermError, match="class:acid"):
        ev("contains(dest, 'class:acid')", s)
    assert ev("not contains(dest, '7647-01-0')", s)  # a CAS query needs no classes


def test_done_zone_air() -> None:
    assert ev("done('open_fume_hood') and not done('weigh')")
    assert ev("in_zone(ee, 'bench') and not in_zone(ee, 'hood')")
    assert ev("in_zone(src, 'bench')")  # from the container's location
    assert ev(f"air_ppm('{ACETONE}') == 12")
    with pytest.raises(MissingTermError, match="air_ppm"):
        ev("air_ppm('64-17-5') < 10")


def test_zone_boxes_for_the_end_effector() -> None:
    s = make_state(zones={}, zone_boxes={"bench": {"min": [0, -1, 0.5], "max": [1, 1, 1.5]},
                                         "hood": {"min": [2, 2, 2], "max": [3, 3, 3]}})
    assert ev("in_zone(ee, 'bench') and not in_zone(ee, 'hood')", s)
    with pytest.raises(MissingTermError):
        ev("in_zone(ee, 'shelf')", s)


@pytest.mark.parametrize("text, action, term", [
    ("action.force_n < 3", POUR, "action.force_n"),
    ("dest.volume_ml < 3", SemanticAction("pour", src="acid"), "dest.volume_ml"),
    ("dest.volume_ml < 3", SemanticAction("pour", dest="nope"), "dest.volume_ml"),
])
def test_missing_terms_name_the_term(text: str, action: SemanticAction, term: str) -> None:
    with pytest.raises(MissingTermError) as e:
        ev(text, action=action)
    assert e.value.term == term


def test_missing_sections_and_none_fields() -> None:
    with pytest.raises(MissingTermError, match="hotplate.on"):
        ev("hotplate.on", make_state(hotplate=None))
    with pytest.raises(MissingTermError, match="dest.temperature_c"):
        ev("dest.temperature_c < 3", make_state(containers__water__temperature_c=None))
    with pytest.raises(MissingTermError, match="held"):
        ev("held.lidded", make_state(robot={"holding": None}))


def test_non_finite_state_values_are_evaluation_errors() -> None:
    s = make_state()
    s.containers["water"].temperature_c = float("nan")
    with pytest.raises(EvaluationError):
        ev("dest.temperature_c < 80", s)
    s = make_state(containers__water__capacity_ml=0)
    with pytest.raises(EvaluationError):
        ev("dest.fill_fraction < 0.9", s)


def test_extra_terms_resolve_role_relative_then_global() -> None:
    sig = Signature.core().extend([TermDecl("dest.ph", TermKind.NUMBER, "dest", Quantity.ACIDITY)])
    assert ev("dest.ph == 7", sig=sig)  # the state's extra["dest.ph"]
    s = make_state(containers__water__extra={"ph": 5.5})
    assert ev("dest.ph == 5.5", s, sig=sig)  # the dest container's own extra wins
    with pytest.raises(MissingTermError, match="dest.ph"):
        ev("dest.ph == 7", make_state(extra={}), sig=sig)


def test_bad_amounts_in_a_direct_state_are_evaluation_errors() -> None:
    s = make_state()
    s.containers["water"].substances[HCL] = float("nan")  # bypasses the loader's validation
    with pytest.raises(EvaluationError, match="amount"):
        ev(f"not contains(dest, '{HCL}')", s)
