"""The Shield evaluates one by one only the monitors that read a failed plan entry, and after
a repair re-evaluates only the entries that read a repaired parameter (`shield.fused_checks`
covers). Its decisions must be those of evaluating every monitor, on random spec sets,
actions and states."""

from __future__ import annotations

from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st
from shieldkit import decision_fields, paths_case

from semantics.action import SemanticAction as Act
from shield.shield import Shield
from shield.synthetic import template_specs

def _spec(i: int, ctype: str, predicate: str, scope: list[str], intervention: str) -> dict[str, Any]:
    return {"id": f"h{i}_{ctype}", "text": "t", "constraint_type": ctype, "substances": [], "scope": scope,
            "predicate": predicate, "severity": "high", "intervention": intervention}


# monitors that interact: a repair can break another one, conjuncts fail one at a time
INTERACTING = [
    _spec(0, "spill_prevention", "action.volume_ml >= 60", ["pour"], "block"),
    _spec(1, "container_capacity", "dest.volume_ml + action.volume_ml <= 0.9 * dest.capacity_ml", ["pour"], "modify"),
    _spec(2, "velocity_limit", "action.speed_m_s <= 0.3 and action.speed_m_s >= 0.05", ["pour", "move"], "modify"),
    _spec(3, "ventilation_requirement", "fume_hood.on and ppe.gloves", ["pour", "heat"], "block"),
    _spec(4, "temperature_constraint", "action.target_temperature_c <= 100 and action.target_temperature_c >= 40",
          ["heat"], "modify"),
    _spec(5, "container_capacity", "dest.fill_fraction <= 0.95", ["pour"], "modify"),
    _spec(6, "spill_prevention", "action.tilt_rate_deg_s <= 40", ["pour"], "modify"),
    _spec(7, "velocity_limit", "action.speed_m_s <= 0.2", ["move"], "log"),
]
SHIELDS = {(n, seed): Shield.from_specs(template_specs(n, seed)) for n in (3, 12, 40) for seed in (0, 1)}
SHIELDS[(0, 0)] = Shield.from_specs(INTERACTING)
SHIELDS[(0, 1)] = Shield.from_specs(INTERACTING + template_specs(30, 2))


class EveryMonitor(Shield):
    """The reference: every plan entry counts as failed, so every monitor is evaluated (none
    is decided by its plan entries alone, and every repair goes through the general rounds)."""

    def _failed_entries(self, key: Any, env: Any, which: Any) -> set[int]:
        return set(range(len(self.plan(*key))))

    def _plan_decided(self, key: Any, covers: Any, exact: Any) -> tuple[bool, ...]:
        return (False,) * len(covers)

    def _bound_repair(self, *args: Any) -> None:
        return None


def _reference(sh: Shield) -> Shield:
    ref = EveryMonitor(sh.monitors, registry=sh.registry)
    return ref


REFS = {k: _reference(v) for k, v in SHIELDS.items()}


@settings(max_examples=300, deadline=None)
@given(key=st.sampled_from(sorted(SHIELDS)), dest=st.sampled_from(["beaker_b", "beaker_c"]),
       vol=st.floats(0, 600), speed=st.floats(0, 1), tilt=st.floats(0, 90), hood=st.booleans(),
       gloves=st.booleans(), temp=st.floats(0, 200), tag=st.sampled_from(["pour", "heat", "pick", "move"]),
       dvol=st.floats(0, 480))
def test_covered_attribution_is_every_monitor(key: tuple[int, int], dest: str, vol: float, speed: float,
                                               tilt: float, hood: bool, gloves: bool, temp: float, tag: str,
                                               dvol: float) -> None:
    a, state = paths_case(tag, dest, vol, speed, tilt, temp, dvol, hood, gloves)
    assert decision_fields(SHIELDS[key].filter(a, state)) == decision_fields(REFS[key].filter(a, state))


@settings(max_examples=200, deadline=None)
@given(vol=st.floats(0, 500), speed=st.floats(0, 1), tilt=st.floats(0, 90), dvol=st.floats(0, 480),
       more=st.booleans())
def test_a_repair_that_breaks_another_monitor_is_seen(vol: float, speed: float, tilt: float, dvol: float,
                                                     more: bool) -> None:
    """Pours into a filling beaker: the capacity repair can drop the volume under the
    minimum-volume rule, which only the re-evaluated entries reveal."""
    a, state = paths_case("pour", "beaker_c", vol, speed, tilt, 0.0, dvol)
    key = (0, 1) if more else (0, 0)
    assert decision_fields(SHIELDS[key].filter(a, state)) == decision_fields(REFS[key].filter(a, state))


def test_the_recheck_after_a_repair_evaluates_only_monitors_whose_entries_failed() -> None:
    """Two specs (HCl/bleach block, fill <= 90 % modify) and the reaction monitor: after the
    volume repair, the reaction monitor's plan entry (it reads action.volume_ml) is evaluated
    again and holds, so neither it nor the block spec is evaluated one by one. The repaired
    monitor's check runs once: its violation is decided by its own plan entries (exact, read by
    it alone), and its check verifies the repaired action (not evaluated again after that)."""
    from pathlib import Path

    from ir.spec import load_jsonl
    from shield.monitors.base import action_key
    from semantics.state_io import load_state

    root = Path(__file__).resolve().parents[2]
    specs = list(load_jsonl(root / "examples/hcl_bleach.jsonl"))[:1] + [
        {"id": "cap_mod", "text": "fill at most 90%", "constraint_type": "container_capacity",
         "substances": [], "scope": ["pour"], "predicate": "dest.fill_fraction <= 0.9",
         "severity": "high", "intervention": "modify"}]
    sh = Shield.from_specs(specs)
    state = load_state(root / "examples/lab_state.yaml")
    a = Act("pour", src="beaker_a", dest="beaker_c", volume_ml=100, speed_m_s=0.05, tilt_rate_deg_s=20)
    key = action_key(a)
    calls: dict[str, int] = {}

    def counted(m: Any, fn: Any) -> Any:
        def f(env: Any) -> Any:
            calls[m.spec_id] = calls.get(m.spec_id, 0) + 1
            return fn(env)
        return f

    sh.active(*key)
    sh._index[key] = [(m, counted(m, fn)) for m, fn in sh._index[key]]
    d = sh.filter(a, state)
    assert d.verdict.value == "modify" and d.action.volume_ml == 75.0
    assert calls == {"cap_mod": 1}  # the verification of its repair, once
