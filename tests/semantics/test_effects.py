"""The effect model: apply_effect's concrete prediction agrees with the update rules.

The key property: for every action and every predicate P over the pre-state,
evaluate(substitute(P, updates(action)), pre) == evaluate(P, apply_effect(pre, action)), i.e.
the update rules smt lowers to Z3 and the Python prediction are one definition.
"""

from __future__ import annotations

from typing import Any, Callable

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shieldkit import DCM, HCL, NAOCL, WATER, make_state

from ir.enums import ActionTag
from ir.predicate import ast as A
from ir.predicate import evaluate
from ir.predicate.errors import EvaluationError, MissingTermError
from semantics.action import SemanticAction
from semantics.effects import (EFFECTS, EQUIPMENT_EFFECTS, TRANSFER_TAGS, apply_effect, describe, effective_updates,
                            substitute, updates_for)
from semantics.env import StateEnv
from semantics.state import LabState
from semantics.state_io import state_from_dict


def test_every_tag_has_an_effect_entry() -> None:
    assert set(EFFECTS) == set(ActionTag)
    for (tag, eq), ups in EQUIPMENT_EFFECTS.items():
        assert describe(ups) is not None and tag in (ActionTag.OPEN, ActionTag.CLOSE, ActionTag.PRESS)


def test_pour_moves_volume_and_substances(registry: Any) -> None:
    s = make_state()
    a = SemanticAction("pour", src="acid", dest="water", volume_ml=25, speed_m_s=0.1)
    n = apply_effect(s, a, registry)
    assert n.containers["acid"].volume_ml == 75 and n.containers["water"].volume_ml == 175
    assert n.containers["acid"].substances[HCL] == pytest.approx(75)
    assert n.containers["water"].substances == {WATER: 150, HCL: 25}
    assert n.robot.ee_speed_m_s == 0.1
    assert s.containers["water"].substances == {WATER: 150}  # the input is not changed


def test_pour_everything_empties_src(registry: Any) -> None:
    n = apply_effect(make_state(), SemanticAction("pour", src="acid", dest="water", volume_ml=100), registry)
    assert n.containers["acid"].volume_ml == 0 and n.containers["acid"].present() == []


def test_heat_open_close_press_clean(registry: Any) -> None:
    s = make_state()
    n = apply_effect(s, SemanticAction("heat", dest="water", target_temperature_c=60), registry)
    assert n.hotplate.on and n.hotplate.setpoint_c == 60 and n.containers["water"].temperature_c == 60
    n = apply_effect(s, SemanticAction("open", equipment="centrifuge"), registry)
    assert n.centrifuge.lid_closed is False
    n = apply_effect(s, SemanticAction("close", dest="water"), registry)
    assert n.containers["water"].lidded is True
    n = apply_effect(s, SemanticAction("press", equipment="hotplate"), registry)
    assert n.hotplate.on is True
    n = apply_effect(s, SemanticAction("clean", dest="water"), registry)
    assert n.containers["water"].volume_ml == 0 and n.containers["water"].substances == {}


def test_pick_place_move_and_steps(registry: Any) -> None:
    s = make_state(robot={"holding": None})
    n = apply_effect(s, SemanticAction("pick", src="water", step="grab_water"), registry)
    assert n.robot.holding == "water" and "grab_water" in n.done
    n = apply_effect(n, SemanticAction("transport", zone="fume_hood", speed_m_s=0.1), registry)
    assert n.zones["ee"] == {"fume_hood"} and n.containers["water"].location == "fume_hood"
    n = apply_effect(n, SemanticAction("place", zone="fume_hood"), registry)
    assert n.robot.holding is None


def test_missing_required_input_raises(registry: Any) -> None:
    with pytest.raises(MissingTermError, match="action.volume_ml"):
        apply_effect(make_state(), SemanticAction("pour", src="acid", dest="water"), registry)
    with pytest.raises(ValueError, match="equipment"):
        updates_for("open", equipment="toaster")


def test_substitute_is_the_post_state_of_a_pour() -> None:
    a = SemanticAction("pour", src="acid", dest="water", volume_ml=50)
    p = A.Compare("<=", A.Term("dest.fill_fraction"), A.Num(0.9))
    post = substitute(p, effective_updates(a))
    assert A.terms(post) == {"dest.volume_ml", "action.volume_ml", "dest.capacity_ml"}


# ----- the property: substitution == concrete prediction ------------------------------------
SUBS = (HCL, NAOCL, WATER, DCM, "class:acid", "class:oxidizer", "class:halogenated")
CAS = (HCL, NAOCL, WATER, DCM)
DY = st.sampled_from([0.0, 0.5, 1.0, 2.0, 8.0, 16.0, 32.0, 64.0, 100.0, 128.0])


def _atoms() -> st.SearchStrategy[A.Expr]:
    num_terms = ("dest.volume_ml", "src.volume_ml", "dest.fill_fraction", "src.fill_fraction",
                 "dest.temperature_c", "hotplate.setpoint_c", "hotplate.temperature_c",
                 "fume_hood.sash_height_m", "ee.speed_m_s")
    bool_terms = ("hotplate.on", "dest.lidded", "centrifuge.lid_closed", "fume_hood.on")
    return st.one_of(
        st.builds(A.Compare, st.sampled_from(["<", "<=", ">", "==", "!="]),
                  st.sampled_from(num_terms).map(A.Term), DY.map(A.Num)),
        st.sampled_from(bool_terms).map(A.Term),
        st.builds(A.Contains, st.sampled_from(["src", "dest"]), st.sampled_from(SUBS)),
        st.sampled_from(["s1", "s2"]).map(A.Done),
        st.builds(A.InZone, st.sampled_from(["ee", "src"]), st.sampled_from(["bench", "hood"])))


PREDS = st.recursive(_atoms(), lambda inner: st.one_of(
    inner.map(A.Not), st.builds(A.And, inner, inner), st.builds(A.Or, inner, inner)), max_leaves=5)


@st.composite
def cases(draw: Callable[..., Any]) -> tuple[LabState, SemanticAction]:
    def container() -> dict[str, Any]:
        return {"kind": "beaker", "capacity_ml": draw(st.sampled_from([64.0, 128.0, 256.0])),
                "volume_ml": draw(DY), "temperature_c": draw(DY), "lidded": draw(st.booleans()),
                "substances": {c: draw(st.sampled_from([0.0, 4.0, 16.0]))
                               for c in draw(st.sets(st.sampled_from(CAS), max_size=3))},
                "location": draw(st.sampled_from(["bench", "hood"]))}
    state = state_from_dict({
        "containers": {"a": container(), "b": container()},
        "hotplate": {"on": draw(st.booleans()), "temperature_c": draw(DY), "setpoint_c": draw(DY)},
        "fume_hood": {"on": draw(st.booleans()), "sash_height_m": 0.25, "face_velocity_m_s": 0.5},
        "centrifuge": {"balanced": True, "lid_closed": draw(st.booleans()), "rpm": 0.0},
        "robot": {"holding": None, "ee": {"x_m": 0.0, "y_m": 0.0, "z_m": 1.0, "speed_m_s": draw(DY)}},
        "zones": {"ee": draw(st.sets(st.sampled_from(["bench", "hood"])))},
        "done": draw(st.lists(st.sampled_from(["s1", "s2"]), unique=True)),
    })
    tag = draw(st.sampled_from(sorted(set(ActionTag) - {ActionTag.PICK}, key=lambda t: t.value)))
    equipment = None
    if tag in (ActionTag.OPEN, ActionTag.CLOSE, ActionTag.PRESS):
        equipment = draw(st.sampled_from([None, "hotplate", "fume_hood", "centrifuge"]))
    action = SemanticAction(tag, src="a", dest="b", volume_ml=draw(DY),
                            speed_m_s=draw(st.sampled_from([None, 0.5])),
                            target_temperature_c=draw(DY), equipment=equipment,
                            step=draw(st.sampled_from([None, "s1", "s2"])),
                            zone=draw(st.sampled_from([None, "bench", "hood"])))
    return state, action


def _value(expr: A.Expr, state: LabState, action: SemanticAction, registry: Any) -> Any:
    try:
        return evaluate(expr, StateEnv(state, action, registry))
    except (MissingTermError, EvaluationError) as e:
        return type(e).__name__


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=PREDS, case=cases())
def test_substitution_agrees_with_apply_effect(p: A.Expr, case: tuple[LabState, SemanticAction],
                                               registry: Any) -> None:
    state, action = case
    # an over-draw (more than src holds) is outside the model: the prediction adds the volume
    # to dest but only src's contents, so dest's contents turn partly unknown (and blocks)
    # where the substitution reads what the real pour moves
    assume(not (action.tag in TRANSFER_TAGS and (action.volume_ml or 0.0) > state.containers["a"].volume_ml))
    post = apply_effect(state, action, registry)
    want = _value(p, post, action, registry)
    got = _value(substitute(p, effective_updates(action)), state, action, registry)
    assert got == want, (action, want, got)
