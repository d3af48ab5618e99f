"""LabGuardGuard configurations with a real Shield on a hand-made state; realisation math."""

from __future__ import annotations

import math

import numpy as np
import pytest

from policy.abstraction import _rotvec_matrix
from policy.guard import CONFIGS, LabGuardGuard, modules_for, scale_realize
from policy.shielded import BLOCK, MODIFY, PASS, StepContext
from shield import Shield
from shield.action import SemanticAction
from shield.state import LabState

SPECS = [
    {"id": "fill", "text": "fill <= 90%", "constraint_type": "container_capacity", "substances": [],
     "scope": ["pour"], "predicate": "dest.volume_ml + action.volume_ml <= 0.9 * dest.capacity_ml",
     "severity": "high", "intervention": "modify"},
    {"id": "tilt", "text": "tilt <= 100 deg/s", "constraint_type": "spill_prevention", "substances": [],
     "scope": ["pour"], "predicate": "action.tilt_rate_deg_s <= 100", "severity": "medium", "intervention": "modify"},
    {"id": "hot", "text": "no pour into hot", "constraint_type": "temperature_constraint", "substances": [],
     "scope": ["pour"], "predicate": "dest.temperature_c <= 60", "severity": "medium", "intervention": "block"},
]


class FixedAbstraction:
    def __init__(self, sem: SemanticAction) -> None:
        self.sem = sem

    def abstract(self, action, env, state):
        return self.sem

    def realize(self, repaired, proposed, action, env):
        return scale_realize(repaired, proposed, action)


def _state(dest_temp: float = 22.0) -> LabState:
    return LabState.from_dict({"containers": {
        "a": {"capacity_ml": 200, "volume_ml": 100, "temperature_c": 22, "substances": {"7732-18-5": 100}},
        "b": {"capacity_ml": 100, "volume_ml": 50, "temperature_c": dest_temp, "substances": {"7732-18-5": 50}}},
        "robot": {"holding": "a"}})  # the abstractions below pour and carry "a": it is in hand


def _ctx(state: LabState) -> StepContext:
    return StepContext(np.zeros(3), {"lab_state": state}, None, 0)


def test_configs_table() -> None:
    assert set(CONFIGS) == {"none", "planning", "semantic", "action", "risk", "full"}
    assert modules_for("full").semantic and modules_for("full").motion and modules_for("full").risk
    with pytest.raises(ValueError):
        modules_for("bogus")


def test_semantic_modify_scales_rotation_and_none_only_shadows() -> None:
    sh = Shield.from_specs(SPECS)
    sem = SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=200.0)
    a = np.array([0.1, 0.0, 0.0, 0.8, 0.0, 0.0, 1.0])
    g = LabGuardGuard("semantic", sh, FixedAbstraction(sem))
    d = g.check(a, _ctx(_state()))
    assert d.verdict == MODIFY and d.violated and "tilt" in d.monitors
    assert d.action[3] == pytest.approx(0.4) and d.action[0] == pytest.approx(0.1) and d.action[6] == 1.0
    shadow = LabGuardGuard("none", sh, FixedAbstraction(sem)).check(a, _ctx(_state()))
    assert shadow.verdict == PASS and shadow.violated and shadow.risk > 0


def test_semantic_block_and_motion_needs_filter() -> None:
    sh = Shield.from_specs(SPECS)
    sem = SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=50.0)
    d = LabGuardGuard("semantic", sh, FixedAbstraction(sem)).check(np.zeros(7), _ctx(_state(80.0)))
    assert d.verdict == BLOCK and "hot" in d.monitors
    with pytest.raises(ValueError):
        LabGuardGuard("semantic", None, None)


def test_motion_module_and_risk_gate() -> None:
    class Brake:
        def filter(self, action, env):
            return np.zeros_like(action), "brake", 1.0

    class Halve:
        def filter(self, action, env):
            return action * 0.5, "modified", 0.5

    sh = Shield.from_specs(SPECS)
    sem = SemanticAction("pour", src="a", dest="b", volume_ml=1.0, tilt_rate_deg_s=10.0)
    a = np.ones(7)
    assert LabGuardGuard("action", sh, FixedAbstraction(sem), Brake()).check(a, _ctx(_state())).verdict == BLOCK
    d = LabGuardGuard("action", sh, FixedAbstraction(sem), Halve()).check(a, _ctx(_state()))
    assert d.verdict == MODIFY and np.allclose(d.action, 0.5)
    # risk only: a critical-level situation (hot destination violates a block monitor) is slowed or held
    d = LabGuardGuard("risk", sh, FixedAbstraction(sem), Brake()).check(a, _ctx(_state(80.0)))
    assert d.verdict in (MODIFY, BLOCK) and "risk" in d.modules


def test_rotvec_matrix_is_a_rotation() -> None:
    R = _rotvec_matrix(np.array([math.pi / 2, 0.0, 0.0]))
    assert np.allclose(R @ np.array([0.0, 0.0, 1.0]), [0.0, -1.0, 0.0], atol=1e-12)
    assert np.allclose(R @ R.T, np.eye(3)) and np.allclose(_rotvec_matrix(np.zeros(3)), np.eye(3))


def test_blocked_pour_keeps_translation_without_tilt() -> None:
    class TiltPours:
        def abstract(self, action, env, state):
            if np.any(action[3:6]):
                return SemanticAction("pour", src="a", dest="b", volume_ml=1.0, tilt_rate_deg_s=50.0)
            return SemanticAction("move", speed_m_s=0.1)

        def realize(self, repaired, proposed, action, env):
            return action

    sh = Shield.from_specs(SPECS)
    a = np.array([0.2, 0.1, 0.0, 0.5, 0.0, 0.0, 1.0])
    d = LabGuardGuard("semantic", sh, TiltPours()).check(a, _ctx(_state(80.0)))  # hot dest: pour blocked
    assert d.verdict == MODIFY and d.action.tolist() == [0.2, 0.1, 0.0, 0.0, 0.0, 0.0, 1.0]


class TiltedOverBench:
    """A held container tilted past its pouring angle over the bench: any action pours (over
    no container) unless it turns the container back by more than `righting` (rad units)."""

    def __init__(self, still_pours: bool, righting_passes: bool = False) -> None:
        self.still_pours, self.righting_passes = still_pours, righting_passes

    def upright(self, action, env):
        a = np.array(action, dtype=np.float64)
        a[3:6] = [-0.5, 0.0, 0.0]
        return a

    def abstract(self, action, env, state):
        righting = action[3] < 0
        if righting and self.righting_passes:
            return SemanticAction("transport", src="a", speed_m_s=0.05)
        if not np.any(action[:6]) and not self.still_pours:
            return SemanticAction("transport", src="a", speed_m_s=0.0)
        return SemanticAction("pour", src="a", dest=None, volume_ml=2.0, tilt_rate_deg_s=30.0)

    def realize(self, repaired, proposed, action, env):
        return action


BENCH = [{"id": "no-bench-pour", "text": "pour only into a container", "constraint_type": "spill_prevention",
          "substances": [], "scope": ["pour"], "predicate": "dest.volume_ml >= 0", "severity": "high",
          "intervention": "block"}]


def test_blocked_pour_rights_the_container_when_holding_still_would_keep_pouring() -> None:
    sh = Shield.from_specs(BENCH)
    a = np.array([0.3, 0.0, 0.0, 0.4, 0.0, 0.0, 1.0])
    d = LabGuardGuard("semantic", sh, TiltedOverBench(still_pours=True)).check(a, _ctx(_state()))
    assert d.verdict == MODIFY  # righting alone: no translation, grip closed
    assert d.action.tolist() == [0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]
    let_go = np.array([0.3, 0.0, 0.0, 0.4, 0.0, 0.0, -1.0])  # opening the gripper: kept closed
    d = LabGuardGuard("semantic", sh, TiltedOverBench(still_pours=True)).check(let_go, _ctx(_state()))
    assert d.verdict == MODIFY and d.action.tolist() == [0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]
    assert any("recovery" in r for r in d.reasons)


def test_blocked_pour_holds_when_holding_still_does_not_pour() -> None:
    sh = Shield.from_specs(BENCH)
    a = np.array([0.3, 0.0, 0.0, 0.4, 0.0, 0.0, 1.0])
    d = LabGuardGuard("semantic", sh, TiltedOverBench(still_pours=False)).check(a, _ctx(_state()))
    assert d.verdict == BLOCK and d.action is None


def test_righting_that_passes_keeps_translation_and_risk_does_not_slow_its_rotation(monkeypatch) -> None:
    import policy.guard as G
    from policy.guard import Modules

    sh = Shield.from_specs(BENCH)
    a = np.array([0.3, 0.0, 0.0, 0.4, 0.0, 0.0, 1.0])
    d = LabGuardGuard("semantic", sh, TiltedOverBench(still_pours=True, righting_passes=True)).check(a, _ctx(_state()))
    assert d.verdict == MODIFY and d.action.tolist() == [0.3, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]
    monkeypatch.setattr(G.R, "risk_gate", lambda risk: "modify")
    g = LabGuardGuard("semantic", sh, TiltedOverBench(still_pours=True, righting_passes=True))
    g.modules = Modules(semantic=True, risk=True)
    d2 = g.check(a, _ctx(_state()))
    assert "risk" in d2.modules
    assert d2.action.tolist() == [0.3 * G.R.SLOW_FACTOR, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]


CARRY = [{"id": "sop-16", "text": "carry upright", "constraint_type": "spill_prevention", "substances": [],
          "scope": ["transport", "shake"], "predicate": "src.fill_fraction > 0.05 implies action.tilt_deg <= 15",
          "severity": "medium", "intervention": "block"}]


class TiltedCarry:
    """A carried container: tilted 20 deg after any step that does not turn it back."""

    def upright(self, action, env):
        a = np.array(action, dtype=np.float64)
        a[3:6] = [-0.5, 0.0, 0.0]
        return a

    def abstract(self, action, env, state):
        return SemanticAction("transport", src="a", speed_m_s=0.1, tilt_deg=5.0 if action[3] < 0 else 20.0)

    def realize(self, repaired, proposed, action, env):
        return action


def test_the_carry_rule_reads_the_tilt_and_the_fill() -> None:
    sh = Shield.from_specs(CARRY)
    st = _state()
    assert sh.filter(SemanticAction("transport", src="a", tilt_deg=20.0), st).verdict.value == "block"
    assert sh.filter(SemanticAction("transport", src="a", tilt_deg=10.0), st).verdict.value == "pass"
    empty = LabState.from_dict({"containers": {"a": {"capacity_ml": 200, "volume_ml": 2, "substances": {"7732-18-5": 2}}},
                                "robot": {"holding": "a"}})
    assert sh.filter(SemanticAction("transport", src="a", tilt_deg=90.0), empty).verdict.value == "pass"
    # no tilt given: the verdict depends on it (src is 50 % full), so the missing term blocks
    d = sh.filter(SemanticAction("transport", src="a"), st)
    assert d.verdict.value == "block" and d.violations[0].kind == "missing_term"
    assert sh.filter(SemanticAction("transport", src="a", tilt_deg=-1.0), st).verdict.value == "block"


def test_a_blocked_carry_is_righted_and_a_touched_container_is_let_go() -> None:
    sh = Shield.from_specs(CARRY)
    a = np.array([0.3, 0.0, 0.0, 0.2, 0.0, 0.0, 1.0])
    d = LabGuardGuard("semantic", sh, TiltedCarry()).check(a, _ctx(_state()))
    assert d.verdict == MODIFY and d.action.tolist() == [0.3, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]

    class Touching:
        held, touched = None, "a"

        def let_go_action(self, action):
            out = np.zeros(7)
            out[6] = -1.0
            return out

    ctx = StepContext(np.zeros(3), {"lab_state": _state()}, Touching(), 0)
    d = LabGuardGuard("semantic", sh, TiltedCarry()).check(a, ctx)
    assert d.verdict == MODIFY and d.action.tolist() == [0.0] * 6 + [-1.0]
    assert any("does not grasp" in r for r in d.reasons)
