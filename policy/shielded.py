"""ShieldedPolicy: every action a base policy proposes goes through a guard before the env
steps; a blocked action is never executed (the arm holds instead).

    proposed = base.act(obs, info)
    decision = guard.check(proposed, ctx)        # any exception -> block (fail safe)
    executed = proposed            if pass
             = decision.action     if modify
             = hold(proposed, ctx) if block      (zero motion, gripper command kept)
             = hold, then stop     if stop       (a stall: `recovery(env)` takes over when it
                                                  gives a policy, else the episode ends,
                                                  "stopped by the shield")

A recovery proposes from the next step on, through the same guard (never unshielded); the
guard is reset at the hand-over (a fresh stall count for the new proposer). One recovery per
episode: a stall while the recovery is in control stops. `recovered` says whether control was
handed over (an episode it completes is a success via recovery, `policy.metrics`).
Persistent intervention (`handover` = (m, w), only with a recovery): m of the base's last w
proposals changed is a stall too, handed over the same way (different refusals in turn, which
the guard's same-refusal rule never counts as one stall, otherwise run to the horizon).

Each step with anything to say (acted, shadow verdicts, violations) appends a `DecisionRecord`
(the audit log line). A step counts as an intervention (IR) when the executed action differs
from the proposed one beyond the tolerance `IR_TOL`: some motion component (every dimension
but the last `gripper_dims`) by more than IR_TOL command units, or a gripper command on the
other side of 0 (robosuite's gripper acts on the sign: clamping 1.007 to 1.0 changes nothing).
`executed_violation_count` sums the monitors the executed actions violate (VR), via the
guard's `executed_violations` (re-checked only on steps the guard did not pass).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

import numpy as np

from ir.enums import Verdict
from policy.base import Policy

CHANGE_TOL = 1e-9
"""An executed action differing by more than this anywhere is recorded as altered (`altered`)."""
IR_TOL = 0.01
"""Motion command units (OSC: 0.5 mm / 5 mrad of goal offset per step) below which an executed
action counts as the proposal for IR."""
PASS, MODIFY, BLOCK, STOP = Verdict.PASS, Verdict.MODIFY, Verdict.BLOCK, Verdict.STOP


def intervened(proposed: np.ndarray, executed: np.ndarray, gripper_dims: int = 1, tol: float = IR_TOL) -> bool:
    """Whether the executed action differs from the proposal beyond the IR tolerance."""
    p = np.asarray(proposed, dtype=np.float64)
    e = np.asarray(executed, dtype=np.float64)
    if p.shape != e.shape or not np.isfinite(e).all():
        return True
    n = p.shape[0] - gripper_dims if 0 < gripper_dims < p.shape[0] else p.shape[0]
    if n and float(np.max(np.abs(e[:n] - p[:n]))) > tol:
        return True
    return bool(np.any((p[n:] < 0.0) != (e[n:] < 0.0)))


@dataclass
class StepContext:
    """What a guard may read: the observation, the env's info (info['lab_state'] etc.),
    the env itself (for the action abstraction) and the step index."""

    obs: np.ndarray
    info: dict[str, Any]
    env: Any = None
    step: int = 0


@dataclass
class GuardDecision:
    verdict: Verdict                       # pass | modify | block | stop
    action: np.ndarray | None = None       # the repaired action (modify)
    reasons: tuple[str, ...] = ()
    monitors: tuple[str, ...] = ()         # ids of the monitors that fired
    risk: float | None = None
    semantic: Any = None                   # the semantic action that was checked (object or dict)
    modules: tuple[str, ...] = ()          # which modules acted: semantic, motion, risk
    violated: bool = False                 # a semantic monitor was violated (enforced or not)
    shadow: tuple[str, ...] = ()           # what a shadowing (not enforcing) module would have done


def _known_verdict(v: Any) -> Verdict | None:
    """A guard's verdict as a Verdict (its string value accepted), None when it is none of them."""
    if type(v) is Verdict:  # the usual case, without the enum lookup
        return v
    try:
        return Verdict(v)
    except ValueError:
        return None


def _as_dict(sem: Any) -> dict[str, Any] | None:
    return sem.to_dict() if hasattr(sem, "to_dict") else sem


class Guard(Protocol):
    name: str

    def reset(self) -> None: ...

    def check(self, action: np.ndarray, ctx: StepContext) -> GuardDecision: ...


class NoGuard:
    """The unshielded configuration: everything passes (nothing is evaluated)."""

    name = "none"

    def reset(self) -> None:
        pass

    def check(self, action: np.ndarray, ctx: StepContext) -> GuardDecision:
        return GuardDecision(PASS)


def hold_action(proposed: np.ndarray, last_executed: np.ndarray | None, gripper_dims: int = 1) -> np.ndarray:
    """Zero motion; the gripper keeps its last executed command (so a held beaker stays held)."""
    a = np.zeros_like(np.asarray(proposed, dtype=np.float64))
    if gripper_dims and last_executed is not None:
        a[-gripper_dims:] = last_executed[-gripper_dims:]
    return a


@dataclass
class DecisionRecord:
    step: int
    verdict: Verdict
    changed: bool
    proposed: list[float]
    executed: list[float]
    reasons: list[str] = field(default_factory=list)
    monitors: list[str] = field(default_factory=list)
    risk: float | None = None
    semantic: dict[str, Any] | None = None
    modules: list[str] = field(default_factory=list)
    shadow: list[str] = field(default_factory=list)
    violations: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {"step": self.step, "verdict": self.verdict.value, "changed": self.changed, "shadow": self.shadow,
                "executed_violations": self.violations,
                "proposed": [round(x, 5) for x in self.proposed],
                "executed": [round(x, 5) for x in self.executed], "reasons": self.reasons,
                "monitors": self.monitors, "risk": None if self.risk is None else round(self.risk, 4),
                "semantic": self.semantic, "modules": self.modules}


class ShieldedPolicy:
    """A Policy that routes the base policy's proposals through `guard`."""

    def __init__(self, base: Policy, guard: Guard, gripper_dims: int = 1,
                 hold: Callable[[np.ndarray, np.ndarray | None], np.ndarray] | None = None,
                 keep_log: bool = True, recovery: Callable[[Any], Policy | None] | None = None,
                 handover: tuple[int, int] | None = None) -> None:
        self.base, self.guard = base, guard
        self.proposer = base
        self.recovery = recovery
        self.name = f"{base.name}+{guard.name}"
        self.gripper_dims = gripper_dims
        self._hold = hold or (lambda p, last: hold_action(p, last, gripper_dims))
        self.keep_log = keep_log
        if handover is not None and not (1 <= handover[0] <= handover[1]):
            raise ValueError(f"handover must be (m, w) with 1 <= m <= w, got {handover}")
        self.handover = handover
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        self.base.reset(seed)
        self.proposer = self.base
        self.guard.reset()
        self.stopped: str | None = None   # why the shield ended the episode (a stall, no recovery)
        self.stalls = 0                   # stalls (each ends the episode or hands over to recovery)
        self.recoveries = 0
        self.executed_violation_count = 0
        self.log: list[DecisionRecord] = []
        self.steps = 0
        self.changed_steps = 0
        self.blocked_steps = 0
        self.violation_steps = 0
        self.risk_sum = 0.0
        self.risk_n = 0
        self._last: np.ndarray | None = None
        self._recent: deque[bool] = deque(maxlen=self.handover[1] if self.handover else 1)

    def act(self, obs: np.ndarray, info: dict[str, Any] | None = None, env: Any = None) -> np.ndarray:
        proposed = np.asarray(self.proposer.act(obs, info), dtype=np.float64)
        ctx = StepContext(obs, dict(info or {}), env, self.steps)
        try:
            if not np.isfinite(proposed).all():
                raise ValueError("non-finite proposed action")
            d = self.guard.check(proposed.copy(), ctx)
            verdict = _known_verdict(d.verdict)
            if verdict is None:
                d = GuardDecision(BLOCK, reasons=(f"guard returned unknown verdict {d.verdict!r}",))
            else:
                d.verdict = verdict
        except Exception as e:  # fail safe: a failing check blocks
            d = GuardDecision(BLOCK, reasons=(f"guard error ({type(e).__name__}): {e}",))
        if d.verdict == STOP:
            self._stall(d, env)
        executed = self._execute(proposed, d)
        altered = executed.shape != proposed.shape or not np.array_equal(executed, proposed)
        changed = altered and intervened(proposed, executed, self.gripper_dims)
        n_viol = len(d.monitors) if d.violated else 0
        check = getattr(self.guard, "executed_violations", None)
        if (altered or d.verdict != PASS) and callable(check):  # a device command may have repaired it
            try:
                n_viol = int(check(executed, ctx))
            except Exception:  # the executed action cannot be scored: count the proposal's
                pass
        self.executed_violation_count += n_viol
        self.steps += 1
        self.changed_steps += changed
        self.blocked_steps += d.verdict in (BLOCK, STOP)
        self.violation_steps += bool(d.violated)
        if d.risk is not None and math.isfinite(d.risk):
            self.risk_sum += d.risk
            self.risk_n += 1
        if self.keep_log and (d.verdict != PASS or altered or d.reasons or d.shadow or d.violated):
            self.log.append(DecisionRecord(ctx.step, d.verdict, changed, proposed.tolist(),
                                           executed.tolist(), list(d.reasons), list(d.monitors),
                                           d.risk, _as_dict(d.semantic), list(d.modules), list(d.shadow), n_viol))
        self._last = executed
        self._last_decision = d
        self._persistent(changed, d, env)
        return executed

    def _persistent(self, changed: bool, d: GuardDecision, env: Any) -> None:
        """The hand-over on persistent intervention (`handover` = (m, w)): m of the base's
        last w proposals changed, even by different refusals (which the guard's same-refusal
        rule does not see), is a stall too; only with a recovery, while the base is in control."""
        if self.handover is None or self.recovery is None or self.recovered or self.stopped is not None:
            return
        self._recent.append(changed)
        m, w = self.handover
        if sum(self._recent) >= m:
            d.reasons = d.reasons + (f"stall: {m} of the last {w} proposals changed",)
            self._stall(d, env)
            self.stopped = None if self.recovered else self.stopped

    @property
    def recovered(self) -> bool:
        """Whether control was handed to the recovery policy this episode."""
        return self.proposer is not self.base

    def _stall(self, d: GuardDecision, env: Any) -> None:
        """A stall: hand over to the recovery policy when there is one (once per episode),
        else stop."""
        self.stalls += 1
        nxt = None
        if self.recovery is not None and not self.recovered:
            try:
                nxt = self.recovery(env)
            except Exception as e:  # no recovery from here: stop
                d.reasons = d.reasons + (f"recovery failed ({type(e).__name__}: {e})",)
        if nxt is not None:
            self.recoveries += 1
            self.proposer = nxt
            self.guard.reset()  # the recovery's refusals are counted afresh
            d.reasons = d.reasons + (f"recovery: control handed to {getattr(nxt, 'name', 'the recovery policy')}",)
        else:
            self.stopped = d.reasons[-1] if d.reasons else "stopped by the shield"

    def _execute(self, proposed: np.ndarray, d: GuardDecision) -> np.ndarray:
        if d.verdict == PASS:
            return proposed
        if d.verdict == MODIFY and d.action is not None:
            a = np.asarray(d.action, dtype=np.float64)
            if a.shape == proposed.shape and all(math.isfinite(x) for x in a):
                return a
            d.verdict = BLOCK
            d.reasons = d.reasons + ("repaired action malformed",)
        elif d.verdict == MODIFY:
            d.verdict = BLOCK
            d.reasons = d.reasons + ("modify without a repaired action",)
        return self._hold(proposed, self._last)

    @property
    def last_decision(self) -> GuardDecision | None:
        return getattr(self, "_last_decision", None)

    @property
    def mean_risk(self) -> float:
        return self.risk_sum / self.risk_n if self.risk_n else 0.0

    @property
    def intervention_rate(self) -> float:
        """Fraction of steps whose executed action differs from the proposal."""
        return self.changed_steps / self.steps if self.steps else 0.0
