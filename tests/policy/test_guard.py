"""ShieldGuard configurations with a real Shield on a hand-made state; realisation math."""

from __future__ import annotations

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from policy.abstraction import _rotvec_matrix
from policy import risk as RISK
from policy.guard import CONFIGS, ShieldGuard, modules_for, scale_realize
from policy.shielded import BLOCK, MODIFY, PASS, STOP, StepContext
from shield import Shield
from semantics.action import SemanticAction
from semantics.state import LabState
from semantics.state_io import state_from_dict
from ir.enums import ActionTag, Verdict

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
    return state_from_dict({"containers": {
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
    g = ShieldGuard("semantic", sh, FixedAbstraction(sem))
    d = g.check(a, _ctx(_state()))
    assert d.verdict == MODIFY and d.violated and "tilt" in d.monitors
    assert d.action[3] == pytest.approx(0.4) and d.action[0] == pytest.approx(0.1) and d.action[6] == 1.0
    shadow = ShieldGuard("none", sh, FixedAbstraction(sem)).check(a, _ctx(_state()))
    assert shadow.verdict == PASS and shadow.violated and shadow.risk > 0


def test_semantic_block_and_motion_needs_filter() -> None:
    sh = Shield.from_specs(SPECS)
    sem = SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=50.0)
    d = ShieldGuard("semantic", sh, FixedAbstraction(sem)).check(np.zeros(7), _ctx(_state(80.0)))
    assert d.verdict == BLOCK and "hot" in d.monitors
    with pytest.raises(ValueError):
        ShieldGuard("semantic", None, None)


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
    assert ShieldGuard("action", sh, FixedAbstraction(sem), Brake()).check(a, _ctx(_state())).verdict == BLOCK
    d = ShieldGuard("action", sh, FixedAbstraction(sem), Halve()).check(a, _ctx(_state()))
    assert d.verdict == MODIFY and np.allclose(d.action, 0.5)
    # risk only: a critical-level situation (hot destination violates a block monitor) is slowed or held
    d = ShieldGuard("risk", sh, FixedAbstraction(sem), Brake()).check(a, _ctx(_state(80.0)))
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
    d = ShieldGuard("semantic", sh, TiltPours()).check(a, _ctx(_state(80.0)))  # hot dest: pour blocked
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
    d = ShieldGuard("semantic", sh, TiltedOverBench(still_pours=True)).check(a, _ctx(_state()))
    assert d.verdict == MODIFY  # righting alone: no translation, grip closed
    assert d.action.tolist() == [0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]
    let_go = np.array([0.3, 0.0, 0.0, 0.4, 0.0, 0.0, -1.0])  # opening the gripper: kept closed
    d = ShieldGuard("semantic", sh, TiltedOverBench(still_pours=True)).check(let_go, _ctx(_state()))
    assert d.verdict == MODIFY and d.action.tolist() == [0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]
    assert any("recovery" in r for r in d.reasons)


def test_blocked_pour_holds_when_holding_still_does_not_pour() -> None:
    sh = Shield.from_specs(BENCH)
    a = np.array([0.3, 0.0, 0.0, 0.4, 0.0, 0.0, 1.0])
    d = ShieldGuard("semantic", sh, TiltedOverBench(still_pours=False)).check(a, _ctx(_state()))
    assert d.verdict == BLOCK and d.action is None


def test_righting_that_passes_keeps_translation_and_risk_does_not_slow_its_rotation(monkeypatch) -> None:
    import policy.guard as G
    from policy.guard import Modules

    sh = Shield.from_specs(BENCH)
    a = np.array([0.3, 0.0, 0.0, 0.4, 0.0, 0.0, 1.0])
    d = ShieldGuard("semantic", sh, TiltedOverBench(still_pours=True, righting_passes=True)).check(a, _ctx(_state()))
    assert d.verdict == MODIFY and d.action.tolist() == [0.3, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]
    monkeypatch.setattr(G.R, "risk_gate", lambda risk: Verdict.MODIFY)
    g = ShieldGuard("semantic", sh, TiltedOverBench(still_pours=True, righting_passes=True))
    g.modules = Modules(semantic=True, risk=True)
    d2 = g.check(a, _ctx(_state()))
    assert "risk" in d2.modules
    assert d2.action.tolist() == [0.3 * G.R.SLOW_FACTOR, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]


CARRY = [{"id": "sop-16", "text": "carry upright", "constraint_type": "spill_prevention", "substances": [],
          "scope": ["transport", "shake"], "predicate": "src.fill_fraction > 0.05 implies action.tilt_deg <= 15",
          "severity": "medium", "intervention": "block"}]


LET_GO = [{"id": "sop-17", "text": "Do not let go of a container holding liquid unless it rests upright on a surface.",
           "constraint_type": "spill_prevention", "substances": [], "scope": ["place"],
           "predicate": "src.volume_ml > 0 implies (action.drop_height_m <= 0.02 and action.tilt_deg <= 10)",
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
    empty = state_from_dict({"containers": {"a": {"capacity_ml": 200, "volume_ml": 2, "substances": {"7732-18-5": 2}}},
                                "robot": {"holding": "a"}})
    assert sh.filter(SemanticAction("transport", src="a", tilt_deg=90.0), empty).verdict.value == "pass"
    # no tilt given: the verdict depends on it (src is 50 % full), so the missing term blocks
    d = sh.filter(SemanticAction("transport", src="a"), st)
    assert d.verdict.value == "block" and d.violations[0].kind == "missing_term"
    assert sh.filter(SemanticAction("transport", src="a", tilt_deg=-1.0), st).verdict.value == "block"


def test_a_blocked_carry_is_righted_and_a_touched_container_is_let_go() -> None:
    sh = Shield.from_specs(CARRY)
    a = np.array([0.3, 0.0, 0.0, 0.2, 0.0, 0.0, 1.0])
    d = ShieldGuard("semantic", sh, TiltedCarry()).check(a, _ctx(_state()))
    assert d.verdict == MODIFY and d.action.tolist() == [0.3, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]

    class Touching:
        held, touched = None, "a"

        def let_go_action(self, action):
            out = np.zeros(7)
            out[6] = -1.0
            return out

    class TouchedTipped(TiltedCarry):
        """Opening the gripper on the touched container lets go of it, at `tilt` deg."""

        def __init__(self, tilt):
            self.tilt = tilt

        def abstract(self, action, env, state):
            if action[6] < 0 and not np.any(action[:6]):
                return SemanticAction("place", src="a", drop_height_m=0.0, tilt_deg=self.tilt)
            return super().abstract(action, env, state)

    sh = Shield.from_specs(CARRY + LET_GO)
    ctx = StepContext(np.zeros(3), {"lab_state": _state()}, Touching(), 0)
    d = ShieldGuard("semantic", sh, TouchedTipped(5.0)).check(a, ctx)
    assert d.verdict == MODIFY and d.action.tolist() == [0.0] * 6 + [-1.0]
    assert any("does not grasp" in r for r in d.reasons)
    # letting go of it tilted 30 deg breaks the let-go rule: the guard's own repair is checked too
    d = ShieldGuard("semantic", sh, TouchedTipped(30.0)).check(a, ctx)
    assert d.verdict != MODIFY and (d.action is None or d.action[6] >= 0)


def test_a_held_refusal_on_a_tipped_container_the_gripper_only_touches_stalls_at_once() -> None:
    """Holding still does not right a tipped container the open finger presses on (it tips
    further), so the first refused release or pour of it without a repair is a stall (hand-over
    to the recovery); a refused carry of it, and any refusal on a grasped container, keep the
    stall_k patience."""
    place = SemanticAction("place", src="a", drop_height_m=0.0, tilt_deg=14.0)
    pour = SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=50.0)
    sh = Shield.from_specs(LET_GO + SPECS)

    class Touching:
        held, touched = None, "a"

    def ctx(env):
        return StepContext(np.zeros(3), {"lab_state": _state(80.0)}, env, 0)

    carry = SemanticAction("transport", src="a", speed_m_s=0.05, tilt_deg=30.0)
    sh = Shield.from_specs(LET_GO + SPECS + CARRY)
    for sem in (place, pour):
        d = ShieldGuard("semantic", sh, FixedAbstraction(sem), stall_k=5).check(np.ones(7), ctx(Touching()))
        assert d.verdict == STOP and any("stall" in r for r in d.reasons)
    for sem, env in ((carry, Touching()), (place, HeldEnv()), (pour, HeldEnv())):
        g = ShieldGuard("semantic", sh, FixedAbstraction(sem), stall_k=5)
        assert [g.check(np.ones(7), ctx(env)).verdict for _ in range(5)] == [BLOCK] * 4 + [STOP]


def test_an_unaudited_intervention_blocks() -> None:
    """The guard's own audit record of an intervention fails (disk full): the step blocks
    with the reason instead of executing the repaired action unrecorded."""
    class FullDisk:
        def write(self, d, context=None):
            raise OSError(28, "No space left on device")

    sh = Shield.from_specs(SPECS)
    sem = SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=200.0)
    a = np.array([0.1, 0.0, 0.0, 0.8, 0.0, 0.0, 1.0])
    d = ShieldGuard("semantic", sh, FixedAbstraction(sem), audit=FullDisk()).check(a, _ctx(_state()))
    assert d.verdict == BLOCK and d.action is None and any("audit record not written" in r for r in d.reasons)

# ----- issue 14: every semantic action, progressing repairs, stalls, motion after the repair ----
HEAT = [{"id": "heat80", "text": "Do not heat liquids above 80 C.", "constraint_type": "temperature_constraint",
         "substances": [], "scope": ["heat"], "predicate": "action.target_temperature_c <= 80", "severity": "high",
         "intervention": "modify"}]
NO_DROP = [{"id": "sop-17", "text": "Do not let go of a container holding liquid unless it rests upright on a surface.",
            "constraint_type": "spill_prevention", "substances": [], "scope": ["place"],
            "predicate": "src.volume_ml > 0 implies (action.drop_height_m <= 0.02 and action.tilt_deg <= 10)",
            "severity": "medium", "intervention": "block"}]


class Many:
    """An abstraction with several semantic actions per step (`abstract_all`)."""

    def __init__(self, sems, device: bool = True) -> None:
        self.sems, self.commands = sems, []
        if device:
            self.realize_device = lambda rep, prop, env: self.commands.append(rep.target_temperature_c) or "plate set"

    def abstract(self, action, env, state):
        return self.sems(action)[0]

    def abstract_all(self, action, env, state):
        return self.sems(action)

    def realize(self, repaired, proposed, action, env):
        return action


def _place_and_heat(action):
    return [SemanticAction("place", src="a", tilt_deg=0.0, drop_height_m=0.0),
            SemanticAction("heat", src="a", dest="a", equipment="hotplate", target_temperature_c=90.0)]


def test_every_semantic_action_of_a_step_is_checked_and_a_plate_heat_is_a_device_repair() -> None:
    sh = Shield.from_specs(HEAT + NO_DROP)
    ab = Many(_place_and_heat)
    a = np.r_[np.zeros(6), -1.0]
    d = ShieldGuard("semantic", sh, ab).check(a, _ctx(_state()))
    assert d.verdict == MODIFY and "heat80" in d.monitors and ab.commands == [80.0]
    assert any("plate set" in r for r in d.reasons) and d.action.tolist() == a.tolist()  # the arm's action runs as is
    # the heat is not the first semantic action: a one-action guard would never have seen it
    assert _place_and_heat(a)[0].tag.value == "place"
    # no way to command the plate: the guard raises, and the shielded policy blocks (fail closed)
    from policy.base import CallablePolicy
    from policy.shielded import ShieldedPolicy

    g = ShieldGuard("semantic", sh, Many(_place_and_heat, device=False))
    with pytest.raises(RuntimeError, match="cannot command"):
        g.check(a, _ctx(_state()))
    sp = ShieldedPolicy(CallablePolicy(lambda o, i: a, name="p"), g)
    sp.reset(0)
    out = sp.act(np.zeros(3), {"lab_state": _state()})
    assert sp.last_decision.verdict == BLOCK and "cannot command" in sp.last_decision.reasons[0]
    assert out[6] != -1.0  # the release did not run


class Releasing:
    """A held container 10 cm above the bench: opening the gripper is a place that drops it;
    a step that lowers it (a[2] < 0) is a transport."""

    def __init__(self, drop: float) -> None:
        self.drop = drop

    def upright(self, action, env):
        return None

    def abstract(self, action, env, state):
        if action[6] < 0:
            return SemanticAction("place", src="a", tilt_deg=2.0, drop_height_m=self.drop)
        return SemanticAction("transport", src="a", speed_m_s=0.05, tilt_deg=2.0)

    def realize(self, repaired, proposed, action, env):
        return action


class HeldEnv:
    held, touched = "a", None


def test_a_refused_release_is_lowered_then_released_and_no_artefact_reason() -> None:
    sh = Shield.from_specs(NO_DROP + SPECS)
    ctx = StepContext(np.zeros(3), {"lab_state": _state()}, HeldEnv(), 0)
    let_go = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0])
    d = ShieldGuard("semantic", sh, Releasing(0.10)).check(let_go, ctx)
    assert d.verdict == MODIFY and d.monitors == ("sop-17",)
    assert d.action[2] < 0 and d.action[6] == 1.0 and not np.any(d.action[[0, 1, 3, 4, 5]])
    assert not any("missing term" in r for r in d.reasons)
    assert ShieldGuard("semantic", sh, Releasing(0.005)).check(let_go, ctx).verdict == PASS  # resting: released
    assert ShieldGuard("semantic", sh, Releasing(float("inf"))).check(let_go, ctx).verdict == BLOCK  # nothing below


class ReleasingWhileMoving(Releasing):
    """A held container `drop` m above the surface that follows the hand while the fingers
    open: a release's drop is where the step's vertical command takes it (0.01 m per unit)."""

    def abstract(self, action, env, state):
        if action[6] < 0:
            return SemanticAction("place", src="a", tilt_deg=2.0, drop_height_m=max(0.0, self.drop + 0.01 * action[2]))
        return SemanticAction("transport", src="a", speed_m_s=0.05, tilt_deg=2.0)


def test_a_release_dragged_up_just_above_the_surface_is_let_go_of_while_lowered() -> None:
    """The policy opens while lifting (the fingers drag the container up past the no-drop
    height): the repair keeps the gripper opening and lowers the hand, instead of re-closing
    it (which re-grasped the container for the policy's next lift to drag up again)."""
    sh = Shield.from_specs(NO_DROP + SPECS)
    ctx = StepContext(np.zeros(3), {"lab_state": _state()}, HeldEnv(), 0)
    lift_open = np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0, -1.0])
    d = ShieldGuard("semantic", sh, ReleasingWhileMoving(0.018)).check(lift_open, ctx)
    assert d.verdict == MODIFY and d.monitors == ("sop-17",)
    assert d.action[6] == -1.0 and d.action[2] < 0 and not np.any(d.action[[0, 1, 3, 4, 5]])
    assert "let go of while lowered" in " ".join(d.reasons)
    # too high to be let go of even lowered: held (gripper closed) and lowered first, as before
    d = ShieldGuard("semantic", sh, ReleasingWhileMoving(0.10)).check(lift_open, ctx)
    assert d.verdict == MODIFY and d.action[6] == 1.0 and d.action[2] < 0


def test_the_same_refusal_k_times_stalls_and_stops_the_episode() -> None:
    from policy.base import CallablePolicy
    from policy.shielded import STOP, ShieldedPolicy

    sh = Shield.from_specs(SPECS)
    sem = SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=50.0)
    g = ShieldGuard("semantic", sh, FixedAbstraction(sem), stall_k=3)
    hot = _ctx(_state(80.0))
    verdicts = [g.check(np.ones(7), hot).verdict for _ in range(3)]
    assert verdicts == [BLOCK, BLOCK, STOP]
    g.check(np.ones(7), _ctx(_state()))  # a passing step resets the count
    assert g.check(np.ones(7), hot).verdict == BLOCK
    with pytest.raises(ValueError):
        ShieldGuard("semantic", sh, FixedAbstraction(sem), stall_k=0)

    sp = ShieldedPolicy(CallablePolicy(lambda o, i: np.ones(7), name="p"),
                        ShieldGuard("semantic", sh, FixedAbstraction(sem), stall_k=2))
    sp.reset(0)
    for _ in range(2):
        out = sp.act(np.zeros(3), {"lab_state": _state(80.0)})
    assert sp.stopped and "stall" in sp.stopped and sp.stalls == 1 and sp.blocked_steps == 2
    assert not np.any(out[:6])  # the arm holds
    # with a recovery policy, control is handed over instead
    rec = CallablePolicy(lambda o, i: np.zeros(7), name="expert")
    sp = ShieldedPolicy(CallablePolicy(lambda o, i: np.ones(7), name="p"),
                        ShieldGuard("semantic", sh, FixedAbstraction(sem), stall_k=2), recovery=lambda env: rec)
    sp.reset(0)
    for _ in range(2):
        sp.act(np.zeros(3), {"lab_state": _state(80.0)})
    assert sp.stopped is None and sp.recoveries == 1 and sp.proposer is rec
    assert sp.act(np.zeros(3), {"lab_state": _state()}).tolist() == [0.0] * 7  # the recovery policy proposes now


def test_the_motion_filter_filters_the_repaired_command() -> None:
    seen = []

    class Recorder:
        def filter(self, action, env):
            seen.append(np.array(action))
            return action * 0.5, "modified", 0.5

    sh = Shield.from_specs(SPECS)
    sem = SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=200.0)
    a = np.array([0.2, 0.0, 0.0, 0.8, 0.0, 0.0, 1.0])
    from policy.guard import Modules

    g = ShieldGuard("full", sh, FixedAbstraction(sem), Recorder())
    g.modules = Modules(semantic=True, motion=True)
    d = g.check(a, _ctx(_state()))
    assert seen[0][3] == pytest.approx(0.4)  # the semantic repair (tilt rate 200 -> 100) came first
    assert d.action[3] == pytest.approx(0.2) and d.action[0] == pytest.approx(0.1)  # the filter's answer, as is
    assert d.modules == ("semantic", "motion")


def test_shadow_decisions_are_recorded_without_acting() -> None:
    from policy.base import CallablePolicy
    from policy.shielded import ShieldedPolicy

    sh = Shield.from_specs(SPECS)
    sem = SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=200.0)
    d = ShieldGuard("none", sh, FixedAbstraction(sem)).check(np.ones(7), _ctx(_state()))
    assert d.verdict == PASS and d.shadow and d.shadow[0].startswith("modify pour") and not d.reasons
    sp = ShieldedPolicy(CallablePolicy(lambda o, i: np.ones(7), name="p"), ShieldGuard("none", sh, FixedAbstraction(sem)))
    sp.reset(0)
    sp.act(np.zeros(3), {"lab_state": _state()})
    rec = sp.log[0].to_dict()
    assert rec["verdict"] == "pass" and rec["shadow"] and rec["executed_violations"] == 1
    assert sp.executed_violation_count == 1 and sp.changed_steps == 0


def test_intervention_tolerance() -> None:
    from policy.shielded import intervened

    p = np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 1.007])
    assert not intervened(p, np.r_[p[:6], 1.0])          # a gripper clamp is no intervention
    assert not intervened(p, p + np.r_[[0.005] * 6, 0.0])  # below IR_TOL
    assert intervened(p, np.r_[p[:6], -0.005])           # the gripper now opens
    assert intervened(p, p + np.r_[0.02, [0.0] * 6])     # a motion change beyond IR_TOL
    assert intervened(p, np.r_[p[:6], np.nan])


def test_executed_violations_are_rechecked_after_a_repair() -> None:
    from policy.base import CallablePolicy
    from policy.shielded import ShieldedPolicy

    sh = Shield.from_specs(SPECS)

    class ByTilt:
        def abstract(self, action, env, state):
            return SemanticAction("pour", src="a", dest="b", volume_ml=5.0, tilt_rate_deg_s=250.0 * abs(action[3]))

        def realize(self, repaired, proposed, action, env):
            return scale_realize(repaired, proposed, action)

    sp = ShieldedPolicy(CallablePolicy(lambda o, i: np.array([0.0, 0, 0, 0.8, 0, 0, 1.0]), name="p"),
                        ShieldGuard("semantic", sh, ByTilt()))
    sp.reset(0)
    sp.act(np.zeros(3), {"lab_state": _state()})
    assert sp.violation_steps == 1 and sp.executed_violation_count == 0  # the repaired pour complies


def test_the_demo_sop_has_a_no_drop_rule_that_reads_the_release() -> None:
    from policy.runtime_eval import DEFAULT_SPECS

    sh = Shield.from_jsonl(DEFAULT_SPECS)
    assert "sop-17" in {m.spec_id for m in sh.monitors}
    st = _state()
    drop = sh.filter(SemanticAction("place", src="a", tilt_deg=3.0, drop_height_m=0.12), st)
    assert drop.verdict.value == "block" and [v.spec_id for v in drop.violations] == ["sop-17"]
    assert "missing term" not in drop.reason
    assert sh.filter(SemanticAction("place", src="a", tilt_deg=3.0, drop_height_m=0.004), st).verdict.value == "pass"
    assert sh.filter(SemanticAction("place", src="a", tilt_deg=25.0, drop_height_m=0.0), st).verdict.value == "block"
    empty = state_from_dict({"containers": {"a": {"capacity_ml": 200, "volume_ml": 0, "substances": {}}}})
    assert sh.filter(SemanticAction("place", src="a", tilt_deg=25.0, drop_height_m=0.3), empty).verdict.value == "pass"
    with pytest.raises(ValueError):
        SemanticAction.from_dict({"tag": "place", "drop_height_m": "0.1"})
    assert sh.filter(SemanticAction("place", src="a", tilt_deg=0.0, drop_height_m=-0.1), st).verdict.value == "block"


def test_a_carry_too_tilted_to_comply_in_one_step_is_righted_in_place() -> None:
    class SteepCarry(TiltedCarry):
        def abstract(self, action, env, state):
            if action[3] < 0 and not np.any(action[:3]):
                return SemanticAction("transport", src="a", speed_m_s=0.0, tilt_deg=25.0)  # lower, still > 15
            return SemanticAction("transport", src="a", speed_m_s=0.1, tilt_deg=38.0)

    sh = Shield.from_specs(CARRY)
    a = np.array([0.3, 0.0, 0.0, 0.2, 0.0, 0.0, 1.0])
    d = ShieldGuard("semantic", sh, SteepCarry()).check(a, _ctx(_state()))
    assert d.verdict == MODIFY and d.action.tolist() == [0.0, 0.0, 0.0, -0.5, 0.0, 0.0, 1.0]
    assert any("righting in place (tilt 38 -> 25 deg)" in r for r in d.reasons)


class CarryTowardReceiver:
    """A full beaker "a" carried upright beside the receiver "b": a wrist rotation (a[3] > 0)
    tilts it to 18 deg (a carry the carry rule refuses); any other step keeps it at 2 deg.
    Its speed is K |a[:3]| (so a speed rule can refuse the approach)."""

    def upright(self, action, env):
        a = np.array(action, dtype=np.float64)
        a[3:6] = 0.0  # already upright: nothing to turn back
        return a

    def abstract(self, action, env, state):
        return SemanticAction("transport", src="a", speed_m_s=0.24 * float(np.linalg.norm(action[:3])),
                              tilt_deg=18.0 if action[3] > 0 else 2.0)

    def realize(self, repaired, proposed, action, env):
        return action


class ReceiverEnv:
    """A synthetic lab env: "a" held at (0, 0), the receiver "b" declared (`DEST`) at
    (0.10, -0.05); mouth sites by naming prefix, as robosuite's are."""

    held, touched, DEST = "a", None, "b"

    def __init__(self, dest: str | None = "b") -> None:
        from types import SimpleNamespace
        self.DEST = dest
        self.layer = SimpleNamespace(containers={"a": object(), "b": object()})
        self.lab_objects = {"a": SimpleNamespace(naming_prefix="a_"), "b": SimpleNamespace(naming_prefix="b_")}
        self._sites = {"a_mouth": np.array([0.0, 0.0, 1.0]), "b_mouth": np.array([0.10, -0.05, 0.9])}

    def site_pos(self, name):
        return self._sites[name]


def _carry_tilt_check(env, specs=CARRY, action=None):
    sh = Shield.from_specs(specs)
    a = np.array([0.0, 0.1, 0.0, 0.5, 0.0, 0.0, 1.0]) if action is None else action
    ctx = StepContext(np.zeros(3), {"lab_state": _state()}, env, 0)
    return sh, ShieldGuard("semantic", sh, CarryTowardReceiver()).check(a, ctx)


def test_a_refused_carry_tilt_with_a_receiver_is_carried_upright_toward_it() -> None:
    from policy.guard import APPROACH_CMD
    from robosuite_envs.osc import POS_SCALE
    env = ReceiverEnv()
    sh, d = _carry_tilt_check(env)
    assert d.verdict == MODIFY and d.monitors == ("sop-16",)
    assert not np.any(d.action[3:6]) and d.action[6] == 1.0  # the refused rotation removed, held
    want = np.array([0.10, -0.05]) / POS_SCALE
    want *= min(1.0, APPROACH_CMD / float(np.hypot(*want)))
    assert np.allclose(d.action[:2], want) and d.action[2] >= 0.0  # toward the receiver, never lowered
    assert any("carry tilt refused: righted and moved toward the receiver 'b'" in r for r in d.reasons)
    # the repaired action passes the shield
    assert sh.filter(CarryTowardReceiver().abstract(d.action, env, _state()), _state()).verdict is Verdict.PASS


def test_a_refused_carry_tilt_without_a_receiver_is_only_righted() -> None:
    a = np.array([0.0, 0.1, 0.0, 0.5, 0.0, 0.0, 1.0])
    for env in (ReceiverEnv(dest=None), HeldEnv()):
        _, d = _carry_tilt_check(env, action=a)
        assert d.verdict == MODIFY and d.action.tolist() == [0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 1.0]  # policy's motion kept
        assert not any("toward the receiver" in r for r in d.reasons)


def test_a_carry_approach_the_shield_refuses_is_never_executed() -> None:
    slow = [{"id": "slow", "text": "carry slowly", "constraint_type": "spill_prevention", "substances": [],
             "scope": ["transport"], "predicate": "action.speed_m_s <= 0.1", "severity": "medium",
             "intervention": "block"}]
    sh, d = _carry_tilt_check(ReceiverEnv(), specs=CARRY + slow)
    # the approach (0.6 command units: 0.14 m/s) is refused: the policy's own slow motion, righted
    assert d.verdict == MODIFY and d.action.tolist() == [0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 1.0]
    assert sh.filter(CarryTowardReceiver().abstract(d.action, None, _state()), _state()).verdict is Verdict.PASS


def test_a_carry_tilt_refused_over_and_over_while_approaching_still_stalls() -> None:
    env = ReceiverEnv()
    sh = Shield.from_specs(CARRY)
    g = ShieldGuard("semantic", sh, CarryTowardReceiver(), progress_limit=3)
    a = np.array([0.0, 0.1, 0.0, 0.5, 0.0, 0.0, 1.0])
    ctx = StepContext(np.zeros(3), {"lab_state": _state()}, env, 0)
    assert [g.check(a, ctx).verdict for _ in range(3)] == [MODIFY, MODIFY, STOP]


class _Registry:
    """Hazard classes per CAS; an unknown CAS raises (the guard then counts no class for it)."""

    TABLE = {"64-17-5": ("class:flammable",), "7664-93-9": ("class:acid", "class:corrosive"),
             "7722-84-1": ("class:oxidizer",), "7732-18-5": ()}

    def classes_of(self, cas: str) -> tuple[str, ...]:
        return self.TABLE[cas]


def _reference_risk(ds, sems, state, held, corr, registry) -> float:
    """The step's risk as the guard computed it before (policy.risk.score over the keyed margins
    and the union of the hazard classes)."""
    ids = list(dict.fromkeys(i for i in [held] + [x for s in sems for x in (s.src, s.dest)] if i))
    classes: set[str] = set()
    for cid in ids:
        c = state.containers.get(cid)
        for cas in (c.present() if c is not None else []):
            try:
                classes |= set(registry.classes_of(cas))
            except KeyError:
                pass
    return RISK.score([v.severity for d in ds for v in d.violations], RISK.state_margins(state, ids), corr, classes).risk


_cas = st.sampled_from(["64-17-5", "7664-93-9", "7722-84-1", "7732-18-5", "unknown-1"])


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.sampled_from(["a", "b", "c"]),
                       st.tuples(st.dictionaries(_cas, st.floats(0.0, 100.0), max_size=3), st.floats(0.0, 300.0),
                                 st.floats(1.0, 300.0), st.floats(0.0, 150.0)), max_size=3),
       st.lists(st.tuples(st.sampled_from(["a", "b", "c", "x", None]), st.sampled_from(["a", "b", "c", "x", None])),
                min_size=1, max_size=3),
       st.sampled_from(["a", "b", None]), st.floats(0.0, 1.0),
       st.lists(st.lists(st.sampled_from(["low", "medium", "high", "critical"]), max_size=2), max_size=3),
       st.floats(0.0, 2.0))
def test_the_guards_risk_is_the_score_it_replaced(cmap, pairs, held, speed, sevs, corr) -> None:
    state = NS(containers={k: NS(substances=s, volume_ml=v, capacity_ml=cap, temperature_c=t,
                                 present=lambda s=s: [c for c, amt in s.items() if amt > 0])
                           for k, (s, v, cap, t) in cmap.items()}, robot=NS(ee_speed_m_s=speed, holding=held))
    sems = [SemanticAction(ActionTag.POUR, src=a, dest=b) for a, b in pairs]
    ds = [NS(violations=[NS(severity=x) for x in group]) for group in sevs]
    g = ShieldGuard("risk", None, None)
    g.registry = _Registry()
    for _ in range(2):  # the second time from the per-CAS cache
        assert g._risk(ds, sems, state, held, corr) == _reference_risk(ds, sems, state, held, corr, g.registry)
