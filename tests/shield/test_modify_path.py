"""The modify path's shortcuts decide exactly as the general repair rounds do: a monitor decided
by its own exact plan entries (not evaluated), a one-field bound repair run by its precompiled
kernel (`Shield._bound_repair`), and a verifying repair searched without first evaluating the
conjuncts that do not read its field (its own check then decides). And they fail closed: a
repair counts only where the monitor's check returns a real True on the repaired action."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shieldkit import decision_fields, paths_case

from ir.enums import Verdict
from semantics.action import SemanticAction as Act
from semantics.env import StateEnv
from semantics.state import Container
from shield.keys import action_key
from shield.repair import env_like
from shield.shield import Shield, _holds_safely, _no_repair
from shield.timing import paths_state


def _spec(sid: str, ctype: str, predicate: str, intervention: str = "modify",
          substances: tuple[str, ...] = ()) -> dict[str, Any]:
    return {"id": sid, "text": sid, "constraint_type": ctype, "substances": list(substances), "scope": ["pour"],
            "predicate": predicate, "severity": "high", "intervention": intervention}


HCL_BLEACH = _spec("hcl_bleach", "chemical_incompatibility",
                   "not (contains(src, '7647-01-0') and contains(dest, '7681-52-9'))", "block",
                   ("7647-01-0", "7681-52-9"))
SETS = {
    "fill": [HCL_BLEACH, _spec("cap", "container_capacity", "dest.fill_fraction <= 0.9")],
    "ratio": [HCL_BLEACH, _spec("cap", "container_capacity",
                                "(dest.volume_ml + action.volume_ml) / dest.capacity_ml < 0.8")],
    "scaled": [HCL_BLEACH, _spec("cap", "container_capacity",  # right side not a literal: no kernel
                                 "dest.volume_ml + action.volume_ml <= 0.9 * dest.capacity_ml")],
    "two": [HCL_BLEACH, _spec("cap", "container_capacity", "dest.fill_fraction <= 0.9"),
            _spec("tilt", "spill_prevention", "action.tilt_rate_deg_s <= 30"),
            _spec("min", "spill_prevention", "action.volume_ml >= 60", "block")],
}


class General(Shield):
    """The reference: every suspect monitor evaluated, every repair through the general
    rounds, each search evaluating the conjuncts without its field first (`Monitor.repair`)."""

    def _plan_decided(self, key: Any, covers: Any, exact: Any) -> tuple[bool, ...]:
        return (False,) * len(covers)

    def _bound_repair(self, *args: Any) -> None:
        return None

    def _repair_one(self, m: Any, fn: Any, current: Act, state: Any, renv: Any, key: Any) -> Any:
        r = m.repair(current, state, self.registry, renv, key)
        if r is None:
            return _no_repair(m)
        renv = env_like(renv, state, r[0], self.registry)
        if m.repair_verifies and not _holds_safely(fn, renv):
            return _no_repair(m)
        return r[0], r[1], renv


SHIELDS = {k: (Shield.from_specs(v), General.from_specs(v)) for k, v in SETS.items()}


@settings(max_examples=400, deadline=None)
@given(which=st.sampled_from(sorted(SETS)), dest=st.sampled_from(["beaker_b", "beaker_c"]),
       vol=st.one_of(st.floats(0, 600), st.sampled_from([100.0, 350.0, 1e308])),
       tilt=st.floats(0, 90), dvol=st.one_of(st.floats(0, 500), st.sampled_from([150.0, 449.0, 460.0])))
@example(which="fill", dest="beaker_c", vol=400.0, tilt=20.0, dvol=150.0)
@example(which="fill", dest="beaker_c", vol=300.0, tilt=20.0, dvol=460.0)  # the fixed conjunct fails
@example(which="ratio", dest="beaker_c", vol=300.0, tilt=20.0, dvol=137.3)  # bound not a short decimal
@example(which="two", dest="beaker_c", vol=400.0, tilt=45.0, dvol=430.0)  # repaired under the minimum
def test_the_modify_shortcuts_decide_as_the_general_rounds(which: str, dest: str, vol: float, tilt: float,
                                                            dvol: float) -> None:
    a, state = paths_case("pour", dest, vol, 0.05, tilt, 0.0, dvol)
    fast, ref = SHIELDS[which]
    assert decision_fields(fast.filter(a, state)) == decision_fields(ref.filter(a, state))


def _case(volume: float = 400.0) -> tuple[Shield, Act, Any]:
    sh = Shield.from_specs(SETS["fill"])
    return sh, Act("pour", src="beaker_a", dest="beaker_c", volume_ml=volume, speed_m_s=0.05,
                   tilt_rate_deg_s=20), paths_state()


def test_the_bound_path_repairs_and_evaluates_the_monitor_once() -> None:
    sh, a, state = _case()
    key = action_key(a)
    calls = []
    pairs = sh._pairs(key)
    sh._index[key] = [(m, (lambda f: lambda env: calls.append(1) or f(env))(fn)) for m, fn in pairs]
    d = sh.filter(a, state)
    cap = state.containers["beaker_c"]
    assert d.verdict is Verdict.MODIFY and d.action is not None
    assert (cap.volume_ml + d.action.volume_ml) / cap.capacity_ml <= 0.9
    assert len(calls) == 1  # the cap monitor's check, on the repaired action (verification)


def test_a_kernel_value_the_check_does_not_allow_blocks() -> None:
    """A kernel that returned the proposal itself (a bug) must not become a modify."""
    sh, a, state = _case()
    key = action_key(a)
    m = next(m for m, _ in sh._pairs(key) if m.spec_id == "cap")
    plan = m.repair_plan(key)
    fr = plan.fields[0]
    assert fr.kernel is not None
    m._repairs[key] = dataclasses.replace(plan, fields=(dataclasses.replace(fr, kernel=lambda env, x0, r: x0),))
    d = sh.filter(a, state)
    assert d.verdict is Verdict.BLOCK and "found no repair" in d.reason


@pytest.mark.parametrize("value", [float("nan"), 1, "yes", None, False])
@pytest.mark.parametrize("cls", [Shield, General])
def test_a_repair_counts_only_where_the_check_returns_true(value: Any, cls: type[Shield]) -> None:
    sh = cls.from_specs(SETS["fill"])
    a = Act("pour", src="beaker_a", dest="beaker_c", volume_ml=400.0, speed_m_s=0.05, tilt_rate_deg_s=20)
    key = action_key(a)
    assert sh.filter(a, paths_state()).verdict is Verdict.MODIFY
    sh._index[key] = [(m, (lambda env: value) if m.spec_id == "cap" else fn) for m, fn in sh._pairs(key)]
    d = sh.filter(a, paths_state())
    assert d.verdict is Verdict.BLOCK


def test_a_raising_check_blocks_the_repair() -> None:
    sh, a, state = _case()
    key = action_key(a)

    def boom(env: Any) -> bool:
        raise RuntimeError("monitor bug")

    sh._index[key] = [(m, boom if m.spec_id == "cap" else fn) for m, fn in sh._pairs(key)]
    assert sh.filter(a, state).verdict is Verdict.BLOCK


def test_env_like_shares_what_the_env_noted_about_its_roles() -> None:
    state = paths_state()
    state.containers["beaker_d"] = Container("beaker_d", kind="beaker", material="glass", capacity_ml=250,
                                             volume_ml=100, temperature_c=22, lidded=False, labeled=True,
                                             is_waste=False, substances={"7732-18-5": 10}, location="bench")
    a = Act("pour", src="beaker_a", dest="beaker_d", volume_ml=100.0)
    env = StateEnv(state, a, None)
    env.container("dest", "dest.volume_ml")
    assert "dest" in env._partial  # 10 of 100 mL listed: contents not fully known
    out = env_like(env, state, dataclasses.replace(a, volume_ml=50.0), None)
    assert out._partial == env._partial and out._roles["dest"] is env._roles["dest"]
    assert out.action.volume_ml == 50.0 and math.isclose(out.action.volume_ml, 50.0)
    other = env_like(env, state, dataclasses.replace(a, dest="beaker_c"), None)
    assert other._roles == {} and other._partial == {}  # another container: nothing shared
