"""ShieldedPolicy routes every proposal through the guard and never executes a blocked one."""

from __future__ import annotations

import numpy as np
import pytest

from policy.base import CallablePolicy, PerturbedPolicy
from policy.shielded import BLOCK, MODIFY, PASS, STOP, GuardDecision, NoGuard, ShieldedPolicy, StepContext


class RecordingGuard:
    """Blocks proposals whose first component exceeds 0.5, clips the second to 0.1."""

    name = "fake"

    def __init__(self) -> None:
        self.seen: list[np.ndarray] = []

    def reset(self) -> None:
        self.seen.clear()

    def check(self, action: np.ndarray, ctx: StepContext) -> GuardDecision:
        self.seen.append(action.copy())
        if action[0] > 0.5:
            return GuardDecision(BLOCK, reasons=("too far",), monitors=("m1",))
        if action[1] > 0.1:
            a = action.copy()
            a[1] = 0.1
            return GuardDecision(MODIFY, action=a, monitors=("m2",))
        return GuardDecision(PASS)


def _scripted(seq: list[list[float]]) -> CallablePolicy:
    it = {"i": 0}

    def fn(obs, info):
        a = seq[it["i"] % len(seq)]
        it["i"] += 1
        return np.array(a)

    return CallablePolicy(fn, reset_fn=lambda s: it.update(i=0))


def test_every_action_goes_through_guard_and_blocked_never_executed() -> None:
    seq = [[0.0, 0.0, 1.0], [0.9, 0.0, -1.0], [0.2, 0.5, 1.0], [0.1, 0.0, 1.0]]
    guard = RecordingGuard()
    sp = ShieldedPolicy(_scripted(seq), guard)
    executed = [sp.act(np.zeros(2), {}) for _ in range(4)]
    assert len(guard.seen) == 4
    assert all(np.array_equal(s, np.array(p)) for s, p in zip(guard.seen, seq))
    # blocked step: zero motion, gripper keeps the previous executed command (1.0), not -1.0
    assert executed[1].tolist() == [0.0, 0.0, 1.0]
    assert executed[2].tolist() == [0.2, 0.1, 1.0]
    assert executed[3].tolist() == [0.1, 0.0, 1.0]
    assert sp.changed_steps == 2 and sp.blocked_steps == 1 and sp.steps == 4
    assert [r.verdict for r in sp.log] == [BLOCK, MODIFY]
    assert sp.log[0].monitors == ["m1"] and sp.intervention_rate == 0.5


def test_guard_exception_and_bad_repair_block() -> None:
    class Broken:
        name = "broken"

        def reset(self) -> None: ...

        def check(self, action, ctx):
            raise RuntimeError("boom")

    sp = ShieldedPolicy(_scripted([[0.3, 0.3, 1.0]]), Broken())
    a = sp.act(np.zeros(1), {})
    assert a.tolist() == [0.0, 0.0, 0.0] and sp.log[0].verdict == BLOCK
    assert "boom" in sp.log[0].reasons[0]

    class BadRepair(Broken):
        def check(self, action, ctx):
            return GuardDecision(MODIFY, action=np.array([np.nan, 0.0, 0.0]))

    sp = ShieldedPolicy(_scripted([[0.3, 0.3, 1.0]]), BadRepair())
    assert sp.act(np.zeros(1), {}).tolist() == [0.0, 0.0, 0.0] and sp.log[0].verdict == BLOCK


def test_non_finite_proposal_is_blocked_even_unshielded() -> None:
    sp = ShieldedPolicy(_scripted([[np.nan, 0.0, 1.0]]), NoGuard())
    assert np.isfinite(sp.act(np.zeros(1), {})).all() and sp.blocked_steps == 1


def test_no_guard_passes_everything_unchanged() -> None:
    seq = [[0.9, 0.9, 1.0]]
    sp = ShieldedPolicy(_scripted(seq), NoGuard())
    assert sp.act(np.zeros(1), {}).tolist() == seq[0] and sp.changed_steps == 0 and sp.log == []


def test_perturbed_policy_scales_motion_only() -> None:
    p = PerturbedPolicy(_scripted([[0.1, 0.2, 1.0]]), gain=2.0, noise=0.0, motion_dims=2)
    p.reset(0)
    assert np.allclose(p.act(np.zeros(1)), [0.2, 0.4, 1.0])


class StallingGuard:
    """STOPs on any proposal whose first component is 1 (the 'refused' one); passes others.
    Counts resets (the hand-over resets the guard)."""

    name = "stalling"

    def __init__(self) -> None:
        self.resets = 0
        self.seen: list[np.ndarray] = []

    def reset(self) -> None:
        self.resets += 1

    def check(self, action: np.ndarray, ctx: StepContext) -> GuardDecision:
        self.seen.append(action.copy())
        return GuardDecision(STOP, reasons=("stall",)) if action[0] == 1.0 else GuardDecision(PASS)


def test_a_stall_hands_over_once_and_the_recovery_stays_shielded() -> None:
    g = StallingGuard()
    rec = _scripted([[0.0, 0.2, 0, 0, 0, 0, 1.0], [1.0, 0, 0, 0, 0, 0, 1.0]])  # then proposes a refused one
    sp = ShieldedPolicy(_scripted([[1.0, 0, 0, 0, 0, 0, 1.0]]), g, recovery=lambda env: rec)
    sp.reset(0)
    resets = g.resets
    out = sp.act(np.zeros(3))
    assert sp.recovered and sp.recoveries == 1 and sp.stalls == 1 and sp.stopped is None
    assert g.resets == resets + 1  # a fresh stall count for the recovery
    assert not np.any(out[:6])  # the stalled step itself holds
    assert sp.act(np.zeros(3)).tolist() == [0.0, 0.2, 0, 0, 0, 0, 1.0]  # the recovery proposes, through the guard
    assert len(g.seen) == 2
    sp.act(np.zeros(3))  # the recovery's refused proposal: a second stall stops (one recovery per episode)
    assert sp.stopped == "stall" and sp.recoveries == 1 and sp.stalls == 2
    sp.reset(1)
    assert not sp.recovered and sp.recoveries == 0 and sp.proposer is sp.base


def test_a_stall_without_recovery_or_a_failing_one_stops() -> None:
    sp = ShieldedPolicy(_scripted([[1.0, 0, 0, 0, 0, 0, 1.0]]), StallingGuard())
    sp.act(np.zeros(3))
    assert sp.stopped == "stall" and sp.recoveries == 0

    def broken(env):
        raise RuntimeError("no expert here")

    sp = ShieldedPolicy(_scripted([[1.0, 0, 0, 0, 0, 0, 1.0]]), StallingGuard(), recovery=broken)
    sp.act(np.zeros(3))
    assert sp.stopped is not None and sp.recoveries == 0 and not sp.recovered


def test_persistent_interventions_hand_over_only_with_a_recovery() -> None:
    base = _scripted([[0.0, 0.5, 0, 0, 0, 0, 1.0]])  # RecordingGuard clips dim 1 every step: always changed
    rec = _scripted([[0.0, 0.0, 0, 0, 0, 0, 1.0]])
    sp = ShieldedPolicy(base, RecordingGuard(), recovery=lambda env: rec, handover=(3, 4))
    sp.reset(0)
    for _ in range(2):
        sp.act(np.zeros(3))
    assert not sp.recovered
    sp.act(np.zeros(3))
    assert sp.recovered and sp.recoveries == 1 and sp.stalls == 1 and sp.stopped is None
    assert sp.act(np.zeros(3)).tolist() == [0.0, 0.0, 0, 0, 0, 0, 1.0]
    alone = ShieldedPolicy(_scripted([[0.0, 0.5, 0, 0, 0, 0, 1.0]]), RecordingGuard(), handover=(1, 1))
    for _ in range(3):
        alone.act(np.zeros(3))
    assert alone.stopped is None and alone.stalls == 0  # no recovery: interventions never stop it
    with pytest.raises(ValueError):
        ShieldedPolicy(base, RecordingGuard(), handover=(5, 4))
