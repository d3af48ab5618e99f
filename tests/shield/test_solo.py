"""The precompiled one-bound modify path (`shield.solo`, `Shield._solo_modify`): which monitors
get one, that it answers where it applies with the general path's decision, that the
monitor's plan entries it reads in place of the monitor's check are that check, and that every
way it can fail (a kernel value the entries do not allow, a monitor of another moved entry that
raises or returns NaN on the repaired action, a kernel that raises) ends in the general path's
decision or a block, never in an unverified modify."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shieldkit import decision_fields, paths_case

from ir.enums import Verdict
from semantics.action import SemanticAction as Act
from semantics.env import StateEnv
from shield.keys import action_key
from shield.monitors.reaction import ReactionHazardCheck
from shield.repair import with_field
from shield.shield import Shield
from shield.solo import SoloRepair
from shield.timing import paths_state
from test_modify_path import SETS, General


def _pour(volume: float = 400.0, dest: str = "beaker_c") -> Act:
    return Act("pour", src="beaker_a", dest=dest, volume_ml=volume, speed_m_s=0.05, tilt_rate_deg_s=20)


def _solo_of(sh: Shield, a: Act) -> dict[int, SoloRepair]:
    sh.plan(*action_key(a))  # a device's key is planned on first use
    return sh._solo[action_key(a)]


class Spied(Shield):
    """Records whether a decision went through the general attribution."""

    general = 0

    def _attribute(self, *args: Any) -> Any:
        self.general += 1
        return super()._attribute(*args)


def test_the_table_holds_the_one_bound_modify_monitor() -> None:
    sh = Shield.from_specs(SETS["fill"])
    a = _pour()
    solo = _solo_of(sh, a)
    qs = set(map(id, solo.values()))
    assert len(qs) == 1
    q = next(iter(solo.values()))
    assert q.monitor.spec_id == "cap" and q.field == "volume_ml" and q.reduce
    plan, (covers, reads) = sh._plans[action_key(a)], sh._covers[action_key(a)]
    assert set(solo) == {i for i in covers[q.position] if "volume_ml" in reads[i]}
    assert set(q.moved) == {i for i, r in enumerate(reads) if "volume_ml" in r}
    assert any(isinstance(getattr(plan[i], "__self__", None), ReactionHazardCheck) for i in q.moved)


@pytest.mark.parametrize("which", ["scaled", "two"])
def test_no_entry_without_a_bound_kernel_or_read_by_another_monitor(which: str) -> None:
    """`scaled`: its right side is not a literal (no kernel); in `two` the tilt bound is its
    own; a General shield (no monitor decided by its entries) has none."""
    a = _pour()
    solo = _solo_of(Shield.from_specs(SETS[which]), a)
    assert all(q.monitor.spec_id in ("cap", "tilt") for q in solo.values())
    if which == "scaled":
        assert not solo
    assert not _solo_of(General.from_specs(SETS[which]), a)


def test_the_solo_path_answers_the_two_spec_modify() -> None:
    sh, ref = Spied.from_specs(SETS["fill"]), General.from_specs(SETS["fill"])
    a, state = _pour(), paths_state()
    d = sh.filter(a, state)
    assert d.verdict is Verdict.MODIFY and sh.general == 0
    assert decision_fields(d) == decision_fields(ref.filter(a, state))
    assert d.violations[0].repair == {"volume_ml": [400.0, d.action.volume_ml]}


@settings(max_examples=300, deadline=None)
@given(vol=st.one_of(st.floats(0, 600), st.integers(0, 600)), dvol=st.floats(0, 500),
       cap=st.sampled_from([0.0, 1e-300, 100.0, 500.0, None]))
def test_a_decided_monitors_check_is_its_entries_on_any_repair(registry: Any, vol: float, dvol: float,
                                                                cap: float | None) -> None:
    """What `_solo_modify` reads in place of the monitor's check: on the proposal and on any
    value of its field, the check returns a real True iff every one of its plan entries
    does (raising where one raises counts as not holding)."""
    sh = Shield.from_specs(SETS["fill"])
    a, state = paths_case("pour", "beaker_c", 100.0, 0.05, 20.0, 0.0, dvol)
    state.containers["beaker_c"].capacity_ml = cap
    key = action_key(a)
    q = next(iter(_solo_of(sh, a).values()))
    plan, cover = sh._plans[key], sh._covers[key][0][q.position]

    def holds(f: Any, env: StateEnv) -> bool:
        try:
            r = f(env)
        except Exception:
            return False
        return r is True

    env = StateEnv(state, with_field(a, "volume_ml", vol), registry)
    assert holds(sh._pairs(key)[q.position][1], env) == all(holds(plan[i], env) for i in cover)


class _Raising(ReactionHazardCheck):
    """The reaction monitor, raising (or returning `value`) once the volume is repaired."""

    value: Any = None

    def _check(self, env: StateEnv) -> Any:
        if env.action.volume_ml != 400.0:
            if self.value is None:
                raise RuntimeError("monitor bug")
            return self.value
        return super()._check(env)


@pytest.mark.parametrize("value", [None, float("nan"), 1, "yes"])
def test_another_moved_monitor_that_fails_on_the_repair_blocks(registry: Any, value: Any) -> None:
    """The reaction monitor reads `action.volume_ml` (its headroom gate): raising, NaN or a
    non-bool there on the repaired action is not a pass, so the solo path does not modify,
    and the general path blocks."""
    from shield.compiler import compile_specs

    monitors = list(compile_specs(SETS["fill"], registry).monitors)
    m = _Raising.from_registry(registry)
    m.value = value
    sh, ref = Spied(monitors + [m], registry=registry), General(monitors + [m], registry=registry)
    a, state = _pour(), paths_state()
    d = sh.filter(a, state)
    assert d.verdict is Verdict.BLOCK and sh.general == 1
    assert decision_fields(d) == decision_fields(ref.filter(a, state))


@pytest.mark.parametrize("bad", [lambda env, x0, r: x0, lambda env, x0, r: math.nan, lambda env, x0, r: 1e9])
def test_a_kernel_value_the_entries_do_not_allow_is_never_a_modify(bad: Any) -> None:
    """A solo kernel gone wrong (the proposal itself, NaN, a value over the bound): the entries
    on the repaired action do not hold, so the general path decides (its own kernel repairs)."""
    sh, ref = Spied.from_specs(SETS["fill"]), General.from_specs(SETS["fill"])
    a, state = _pour(), paths_state()
    key = action_key(a)
    sh._solo[key] = {i: dataclasses.replace(q, kernel=bad) for i, q in sh._solo[key].items()}
    d = sh.filter(a, state)
    assert sh.general == 1 and decision_fields(d) == decision_fields(ref.filter(a, state))
    assert d.action is None or d.action.volume_ml not in (400.0, 1e9) and not math.isnan(d.action.volume_ml)


def test_a_kernel_that_raises_blocks() -> None:
    def boom(env: Any, x0: float, reduce: bool) -> float:
        raise RuntimeError("kernel bug")

    sh = Shield.from_specs(SETS["fill"])
    a = _pour()
    key = action_key(a)
    sh._solo[key] = {i: dataclasses.replace(q, kernel=boom) for i, q in sh._solo[key].items()}
    d = sh.filter(a, paths_state())
    assert d.verdict is Verdict.BLOCK and "shield error" in d.reason


def test_replaced_pairs_or_repair_plan_go_to_the_general_path() -> None:
    """The table is tied to the pairs and repair plan it was built from."""
    a, state = _pour(), paths_state()
    for replace in ("pairs", "plan"):
        sh = Spied.from_specs(SETS["fill"])
        key = action_key(a)
        q = next(iter(sh._solo[key].values()))
        if replace == "pairs":
            sh._index[key] = list(sh._index[key])
        else:
            q.monitor._repairs[key] = dataclasses.replace(q.plan)
        try:
            assert sh.filter(a, state).verdict is Verdict.MODIFY and sh.general == 1
        finally:
            q.monitor._repairs[key] = q.plan


def test_a_later_entry_of_another_monitor_failing_goes_to_the_general_path() -> None:
    """Pouring into the bleach beaker: the cap bound and the HCl-bleach contact both fail."""
    sh, ref = Spied.from_specs(SETS["fill"]), General.from_specs(SETS["fill"])
    a, state = _pour(dest="beaker_b"), paths_state()
    state.containers["beaker_b"].capacity_ml = 100.0
    d = sh.filter(a, state)
    assert d.verdict is Verdict.BLOCK and sh.general == 1
    assert decision_fields(d) == decision_fields(ref.filter(a, state))


def _heat_spec(sid: str, predicate: str, intervention: str) -> dict[str, Any]:
    return {"id": sid, "text": sid, "constraint_type": "temperature_constraint", "substances": [],
            "scope": ["heat"], "predicate": predicate, "severity": "high", "intervention": intervention}


SHARED = {  # a modify bound fused with a block monitor's bound on the same term (one plan entry)
    "looser_block": [_heat_spec("cap80", "action.target_temperature_c <= 80", "modify"),
                     _heat_spec("max150", "hotplate.setpoint_c <= 150 and action.target_temperature_c <= 150", "block")],
    "tighter_block": [_heat_spec("cap80", "action.target_temperature_c <= 80", "modify"),
                      _heat_spec("max60", "action.target_temperature_c <= 60", "block")],
    "two_modify": [_heat_spec("cap80", "action.target_temperature_c <= 80", "modify"),
                   _heat_spec("cap70", "action.target_temperature_c <= 70 and action.target_temperature_c >= 20",
                              "modify")],
}
SHARED_SHIELDS = {k: (Spied.from_specs(v), General.from_specs(v)) for k, v in SHARED.items()}


def _heat(t: float) -> Act:
    return Act("heat", dest="beaker_c", equipment="hotplate", target_temperature_c=t)


def test_a_bound_shared_with_a_block_monitor_is_in_the_table() -> None:
    sh = Shield.from_specs(SHARED["looser_block"])
    solo = _solo_of(sh, _heat(90.0))
    (i, q), = solo.items()
    assert q.monitor.spec_id == "cap80" and not q.decided and len(q.others[i]) == 1


@settings(max_examples=300, deadline=None)
@given(which=st.sampled_from(sorted(SHARED)), t=st.one_of(st.floats(0, 300), st.sampled_from([90.0, 70.0, 80.0, 65.0])),
       setpoint=st.sampled_from([0.0, 100.0, 200.0]))
def test_a_shared_bound_decides_as_the_general_path(which: str, t: float, setpoint: float) -> None:
    sh, ref = SHARED_SHIELDS[which]
    state = paths_state()
    state.hotplate.setpoint_c = setpoint
    assert decision_fields(sh.filter(_heat(t), state)) == decision_fields(ref.filter(_heat(t), state))


@pytest.mark.parametrize("which, t, solo, verdict", [
    ("looser_block", 90.0, True, Verdict.MODIFY),  # the modify bound alone is violated: repaired to 80
    ("tighter_block", 90.0, False, Verdict.BLOCK),  # both violated: the block monitor blocks
    ("tighter_block", 70.0, False, Verdict.BLOCK),  # only the block monitor's (tighter) bound fails
    ("two_modify", 75.0, False, Verdict.MODIFY),  # only the other modify monitor is violated
])
def test_who_fails_a_shared_bound(which: str, t: float, solo: bool, verdict: Verdict) -> None:
    sh = Spied.from_specs(SHARED[which])
    d = sh.filter(_heat(t), paths_state())
    assert d.verdict is verdict and (sh.general == 0) == solo


def test_a_sharing_monitor_that_raises_blocks() -> None:
    """The block monitor that shares the bound raises on the proposal: never the solo modify."""
    sh = Spied.from_specs(SHARED["looser_block"])
    a = _heat(90.0)
    key = action_key(a)
    q = next(iter(_solo_of(sh, a).values()))
    (j,) = q.others[next(iter(q.others))]

    def boom(env: Any) -> bool:
        raise RuntimeError("monitor bug")

    pairs = sh._pairs(key)
    pairs[j] = (pairs[j][0], boom)  # in place: the table still applies to these pairs
    d = sh.filter(a, paths_state())
    assert d.verdict is Verdict.BLOCK and sh.general == 1
