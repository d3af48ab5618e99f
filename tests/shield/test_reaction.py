"""Reaction-hazard tracking from the registry, on the resulting mixture."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shieldkit import ACETONE, BASE, H2SO4, HCL, NAOCL, NAOH, WATER, make_state

from ir.enums import Verdict
from ir.predicate import evaluate
from ir.predicate.errors import MissingTermError
from semantics.action import SemanticAction as Act
from semantics.env import StateEnv
from shield.monitors.reaction import ReactionHazardCheck
from shield.shield import Shield

NITRIC, ETHANOL, NH3, ACETIC, BICARB = "7697-37-2", "64-17-5", "1336-21-6", "64-19-7", "144-55-8"


@pytest.fixture(scope="module")
def mon(registry: Any) -> ReactionHazardCheck:
    return ReactionHazardCheck.from_registry(registry)


def pour(src: str, dest: str, v: float = 10) -> Act:
    return Act("pour", src=src, dest=dest, volume_ml=v)


def bench(**contents: dict[str, float]) -> Any:
    changes: dict[str, Any] = {}
    for cid, subs in contents.items():  # amounts scaled to account for the beaker's volume
        changes[f"containers__{cid}__substances"] = accounted(subs, BASE["containers"][cid]["volume_ml"])
        if not subs:
            changes[f"containers__{cid}__volume_ml"] = 0.0  # nothing listed: an empty beaker
    return make_state(**changes)


def accounted(subs: dict[str, float], vol: float) -> dict[str, float]:
    """The amounts scaled so that they account for `vol` mL (a fully known content)."""
    total = sum(subs.values())
    return {k: v * vol / total for k, v in subs.items()} if total else dict(subs)


@pytest.mark.parametrize("src, dest, hazard", [
    ({HCL: 10}, {NAOCL: 10}, "toxic_gas"),         # acid + bleach: chlorine
    ({NAOCL: 10}, {HCL: 10}, "toxic_gas"),         # either direction
    ({HCL: 10}, {NAOH: 10}, "heat"),               # strong acid + strong base
    ({WATER: 10}, {H2SO4: 10}, "splash"),          # water into concentrated acid
    ({NITRIC: 10}, {ETHANOL: 10}, "fire"),          # oxidizer with an organic
    ({NAOCL: 10}, {NH3: 10}, "toxic_gas"),         # bleach + ammonia: chloramine
    ({ACETIC: 10}, {BICARB: 10}, "gas"),            # weak acid on carbonate: CO2 foaming
    ({NAOCL: 5}, {WATER: 50, HCL: 5}, "toxic_gas"),  # the mixture in dest, not a named pair
    ({NAOH: 5, WATER: 5}, {H2SO4: 10}, "heat"),      # a base solution into undiluted acid
])
def test_hazardous_mixtures_block(mon: ReactionHazardCheck, registry: Any, src: dict, dest: dict,
                                  hazard: str) -> None:
    st = bench(acid=src, water=dest)
    a = pour("acid", "water")
    assert not mon.check(st, a, registry)
    assert any(hazard in e.hazards for e in mon.fired(StateEnv(st, a, registry)))
    d = Shield([mon], registry=registry).filter(a, st)
    assert d.verdict is Verdict.BLOCK and "hazardous mixture" in d.reason


@pytest.mark.parametrize("src, dest", [
    ({HCL: 10}, {WATER: 10}),       # acid into water: the safe order
    ({H2SO4: 10}, {WATER: 10}),
    ({ACETIC: 10}, {WATER: 10}),
    ({HCL: 1, WATER: 99}, {NAOH: 2, WATER: 48}),     # titration: two dilute solutions
    ({WATER: 10}, {H2SO4: 5, WATER: 95}),            # water into an already diluted acid
    ({ETHANOL: 10}, {WATER: 10}),
    ({ACETONE: 10}, {ETHANOL: 10}),
])
def test_benign_mixtures_pass(mon: ReactionHazardCheck, registry: Any, src: dict, dest: dict) -> None:
    st = bench(acid=src, water=dest)
    assert mon.check(st, pour("acid", "water"), registry)


def test_python_check_equals_its_predicate(mon: ReactionHazardCheck, registry: Any) -> None:
    pool = [HCL, NAOCL, NAOH, WATER, H2SO4, NITRIC, ETHANOL, ACETONE, NH3, ACETIC, BICARB]
    for i, a in enumerate(pool):
        for b in pool[i:]:
            for src, dest in (({a: 1}, {b: 1}), ({b: 1}, {a: 1}), ({a: 1, b: 1}, {}),
                              ({a: 1, WATER: 1}, {b: 1, WATER: 1})):
                for vol in (10.0, 140.0):
                    st = bench(acid=src, water=dest)
                    st.containers["water"].volume_ml = vol  # {}: 10 or 140 mL of unknown contents
                    st.containers["water"].substances = accounted(dest, vol)
                    want = _kind(lambda: evaluate(mon.expr, StateEnv(st, pour("acid", "water"), registry)))
                    assert _kind(lambda: mon._check(StateEnv(st, pour("acid", "water"), registry))) == want


def test_foaming_needs_a_nearly_full_vessel(mon: ReactionHazardCheck, registry: Any) -> None:
    roomy = make_state(containers__acid__substances={BICARB: 100},
                       containers__water__substances={HCL: 5, WATER: 95}, containers__water__volume_ml=100,
                       containers__water__capacity_ml=1000)
    assert mon.check(roomy, pour("acid", "water", 6), registry)
    full = make_state(containers__acid__substances={BICARB: 100},
                      containers__water__substances={HCL: 5, WATER: 95}, containers__water__volume_ml=200)
    assert not mon.check(full, pour("acid", "water", 6), registry)  # (200 + 6) / 250 > 0.5


def test_unknown_substance_is_missing(mon: ReactionHazardCheck, registry: Any) -> None:
    st = bench(water={"1111-11-1": 1.0})
    with pytest.raises(MissingTermError):
        mon.check(st, pour("acid", "water"), registry)


def test_reaction_tracking_is_on_by_default_and_can_be_off(registry: Any) -> None:
    st = bench(acid={HCL: 10}, water={NAOH: 10})
    assert Shield.from_specs([]).filter(pour("acid", "water"), st).verdict is Verdict.BLOCK
    assert Shield.from_specs([], reaction_tracking=False).filter(pour("acid", "water"), st).verdict is Verdict.PASS


POOL = (HCL, NAOCL, WATER, NAOH, H2SO4, ACETONE, NITRIC, ETHANOL, NH3, ACETIC, BICARB)


@st.composite
def unbound_cases(draw: Any) -> tuple[Any, Act]:
    """States and transfers where src or dest may be unbound (and fills may be unknown)."""
    subs = st.dictionaries(st.sampled_from(POOL), st.sampled_from([1.0, 10.0, 40.0]), max_size=3)
    state = bench(acid=draw(subs), bleach=draw(subs))
    src = draw(st.sampled_from(["acid", None]))
    dest = draw(st.sampled_from(["bleach", None]))
    vol = draw(st.sampled_from([None, 1.0, 200.0]))
    return state, Act(draw(st.sampled_from(["pour", "transfer", "mix"])), src=src, dest=dest, volume_ml=vol)


def _kind(run: Any) -> str:
    try:
        return "true" if run() else "false"
    except MissingTermError:
        return "missing"


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(case=unbound_cases())
def test_three_valued_check_equals_its_predicate_with_unbound_roles(mon: ReactionHazardCheck,
                                                                    registry: Any, case: Any) -> None:
    """With src or dest unbound, the indexed check's Kleene fallback (reduced meaning, cached
    per unbound roles) gives what evaluating the meaning gives: pass, violation or missing."""
    state, action = case
    want = _kind(lambda: evaluate(mon.expr, StateEnv(state, action, registry)))
    got = _kind(lambda: mon._check(StateEnv(state, action, registry)))
    assert got == want, (action, want, got)


@st.composite
def partial_cases(draw: Any) -> tuple[Any, Act]:
    """Transfers between containers whose listings may not account for their volumes (no
    substances, amounts short or over, an unresolvable key): contents partly unknown."""
    subs = st.dictionaries(st.sampled_from(POOL + ("unresolvable-key",)), st.sampled_from([0.0, 1.0, 10.0]),
                           max_size=3)
    state = make_state(containers__acid__substances=draw(subs), containers__bleach__substances=draw(subs),
                       containers__acid__volume_ml=draw(st.sampled_from([0.0, 10.0, 20.0])),
                       containers__bleach__volume_ml=draw(st.sampled_from([0.0, 10.0, 200.0])))
    return state, Act(draw(st.sampled_from(["pour", "transfer", "mix"])), src="acid", dest="bleach",
                      volume_ml=draw(st.sampled_from([1.0, 200.0])))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(case=partial_cases())
def test_three_valued_check_equals_its_predicate_on_unknown_contents(mon: ReactionHazardCheck,
                                                                    registry: Any, case: Any) -> None:
    """Unknown contents (issue 13): the indexed check falls back to Kleene evaluation and
    gives what evaluating the meaning gives; a hazard among the listed substances still fires."""
    state, action = case
    want = _kind(lambda: evaluate(mon.expr, StateEnv(state, action, registry)))
    got = _kind(lambda: mon._check(StateEnv(state, action, registry)))
    assert got == want, (action, want, got)
