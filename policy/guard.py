"""LabGuardGuard: the shield at the controller boundary of a low-level (OSC) policy, with the
modules of the paper's ablation switched on or off.

Per step, whatever the configuration (so every configuration is scored the same way):
1. the proposal is abstracted to a `SemanticAction` (the env's semantic abstraction);
2. `shield.filter(semantic, lab_state)` evaluates the compiled monitors;
3. an action-level motion module, when given, filters the low-level command (on robosuite
   the CBF-QP acts at the torque level inside the env instead: `policy.motion`);
4. `policy.risk.score` combines the violated severities, the state margins, the motion
   correction and the substances' hazard classes.
Then only the enabled modules act, in this order: semantic (block -> hold; modify -> the
repaired semantic action is realised as a scaled low-level action), motion (its filtered
command), risk (risk >= BLOCK_AT -> hold, >= SLOW_AT -> motion scaled by SLOW_FACTOR).
Configurations: none, planning (plan check before the episode only), semantic, action
(motion filter only), risk, full (planning + semantic + motion + risk).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from policy import risk as R
from policy.shielded import BLOCK, MODIFY, PASS, GuardDecision, StepContext


@dataclass(frozen=True)
class Modules:
    planning: bool = False
    semantic: bool = False
    motion: bool = False
    risk: bool = False


CONFIGS: dict[str, Modules] = {
    "none": Modules(),
    "planning": Modules(planning=True),
    "semantic": Modules(semantic=True),
    "action": Modules(motion=True),
    "risk": Modules(risk=True),
    "full": Modules(planning=True, semantic=True, motion=True, risk=True),
}


def modules_for(config: str) -> Modules:
    try:
        return CONFIGS[config]
    except KeyError:
        raise ValueError(f"unknown shield configuration {config!r}; one of {', '.join(CONFIGS)}") from None


class Abstraction(Protocol):
    """Low-level action <-> semantic action, for one env."""

    def abstract(self, action: np.ndarray, env: Any, state: Any) -> Any: ...

    def realize(self, repaired: Any, proposed: Any, action: np.ndarray, env: Any) -> np.ndarray: ...


class MotionModule(Protocol):
    def filter(self, action: np.ndarray, env: Any) -> tuple[np.ndarray, str, float]:
        """-> (filtered action, status pass|modified|brake, relative correction in [0, 1])."""
        ...


def _ratio(new: float | None, old: float | None) -> float:
    if new is None or old is None or old <= 0:
        return 1.0
    return max(0.0, min(1.0, new / old))


def scale_realize(repaired: Any, proposed: Any, action: np.ndarray, motion_dims: int = 3,
                  rot_dims: slice = slice(3, 6)) -> np.ndarray:
    """Default realisation of a repaired semantic action on an OSC delta-pose action:
    translation scaled by repaired/proposed speed, rotation by tilt rate and by volume."""
    a = np.array(action, dtype=np.float64)
    a[:motion_dims] *= _ratio(getattr(repaired, "speed_m_s", None), getattr(proposed, "speed_m_s", None))
    rot = min(_ratio(getattr(repaired, "tilt_rate_deg_s", None), getattr(proposed, "tilt_rate_deg_s", None)),
              _ratio(getattr(repaired, "volume_ml", None), getattr(proposed, "volume_ml", None)))
    a[rot_dims] *= rot
    return a


def _classes(state: Any, ids: list[str | None], registry: Any) -> set[str]:
    out: set[str] = set()
    if registry is None:
        return out
    for cid in ids:
        c = getattr(state, "containers", {}).get(cid) if cid else None
        if c is None:
            continue
        for cas in c.present():
            try:
                out |= set(registry.classes_of(cas))
            except Exception:
                continue
    return out


GRIP_CLOSED = 1.0
"""The OSC layout's gripper command that keeps a held object held (robosuite: +1 closes)."""


RIGHTED_TAGS = ("pour", "transport", "shake")
"""Blocked actions for which the guard tries the same motion with the container turned back
toward upright before holding (`LabGuardGuard._strip_tilt`)."""


def _pours(sem: Any) -> bool:
    """Whether a semantic action says liquid leaves a container (`SemanticAction.pours`)."""
    from shield.action import SemanticAction

    return isinstance(sem, SemanticAction) and sem.pours()


class LabGuardGuard:
    """A `policy.shielded.Guard` over a `shield.Shield`, an abstraction and a motion module."""

    def __init__(self, config: str, shield: Any | None, abstraction: Abstraction | None,
                 motion: MotionModule | None = None, audit: Any = None, motion_dims: int = 6) -> None:
        self.config = config
        self.modules = modules_for(config)
        self.name = config
        self.shield, self.abstraction, self.motion, self.audit = shield, abstraction, motion, audit
        self.motion_dims = motion_dims
        if self.modules.semantic and (shield is None or abstraction is None):
            raise ValueError(f"configuration {config!r} needs a compiled shield and the env's semantic abstraction")
        # the motion module is either an action-level filter given here, or (robosuite) the
        # torque-level CBF-QP installed in the env by the episode runner (policy.motion)
        self.registry = getattr(shield, "registry", None)

    def reset(self) -> None:
        pass

    def _strip_tilt(self, action: np.ndarray, sem: Any, env: Any, state: Any) -> tuple[np.ndarray, str] | None:
        """A blocked pour (tilting over no receiver, or letting go of a container so that it
        tips or falls), or a blocked carry (`transport`/`shake`, e.g. carried too far from
        upright). Holding still is not safe while the container is tilted past its pouring
        angle (it keeps pouring), and holding a tilted carry still leaves it tilted, so, in
        order, every alternative with the gripper command GRIP_CLOSED (the container stays held):
        1. the same action with its rotation turning the container back toward upright (the
           abstraction's `upright`, when it has one; else the rotation dropped), abstracted and
           checked again: executed if it passes every monitor;
        2. else, if the hold itself would still pour: the recovery action, that rotation toward
           upright alone (no translation), the least-outflow motion there is;
        3. else None: hold.
        A container the gripper only touches (`env.touched`: not grasped, e.g. being tipped
        over) is never "righted" by turning the wrist: the env's `let_go_action` (no motion,
        gripper open, when it still stands on a surface) if it has one, else hold.
        Returns (action, reason) or None."""
        tag = getattr(getattr(sem, "tag", None), "value", None)
        if tag not in RIGHTED_TAGS or len(action) < 6:
            return None
        if getattr(env, "held", None) is None and getattr(env, "touched", None) is not None:
            # touched, not grasped: turning the wrist cannot right it; stop pushing it
            let_go = getattr(env, "let_go_action", None)
            a = let_go(action) if callable(let_go) else None
            return None if a is None else (a, f"{tag} blocked: a tipped container the gripper does "
                                              f"not grasp: stop and open the gripper")
        if len(action) > 6:  # every alternative holds the container firmly (letting go may be the hazard)
            action = np.array(action, dtype=np.float64)
            action[6] = GRIP_CLOSED
        a2 = None
        if callable(getattr(self.abstraction, "upright", None)):
            a2 = self.abstraction.upright(action, env)
        righting = a2 is not None
        if a2 is None:
            if not np.any(action[3:6]):
                return None
            a2 = np.array(action, dtype=np.float64)
            a2[3:6] = 0.0
        sem2 = self.abstraction.abstract(a2, env, state)
        if sem2 is None or self.shield.filter(sem2, state).verdict.value == "pass":
            return a2, f"{tag} blocked: rotation replaced by uprighting, re-checked and passed"
        if not righting or tag != "pour":
            return None
        hold = np.array(action, dtype=np.float64)
        hold[:6] = 0.0
        if not _pours(self.abstraction.abstract(hold, env, state)):
            return None
        a3 = np.array(a2, dtype=np.float64)
        a3[:3] = 0.0
        return a3, "pour blocked: holding still would keep pouring; recovery: righting the container only"

    def check(self, action: np.ndarray, ctx: StepContext) -> GuardDecision:
        env = ctx.env
        state = ctx.info.get("lab_state") if ctx.info else None
        if state is None and env is not None and hasattr(env, "lab_state"):
            state = env.lab_state()
        sem = None
        if self.abstraction is not None and state is not None:
            sem = self.abstraction.abstract(action, env, state)
        d = None
        if sem is not None and self.shield is not None:
            d = self.shield.filter(sem, state)
        violated = d is not None and bool(d.violations)
        m_action, m_status, corr = action, "pass", 0.0
        if self.motion is not None:
            m_action, m_status, corr = self.motion.filter(action, env)
        held = getattr(getattr(state, "robot", None), "holding", None)
        ids = [getattr(sem, "src", None), getattr(sem, "dest", None), held]
        rb = R.score([v.severity for v in d.violations] if d is not None else (),
                     R.state_margins(state, ids) if state is not None else {}, corr,
                     _classes(state, ids, self.registry))
        sem_dict = sem.to_dict() if sem is not None and hasattr(sem, "to_dict") else None
        reasons: list[str] = []
        monitors = tuple(v.spec_id for v in d.violations) if d is not None else ()
        acted: list[str] = []
        executed = np.array(action, dtype=np.float64)
        verdict, righting = PASS, False
        if self.modules.semantic and d is not None and d.verdict.value != "pass":
            acted.append("semantic")
            reasons.append(d.reason)
            if self.audit is not None:
                try:
                    self.audit.write(d, context={"step": ctx.step, "config": self.config})
                except Exception as e:  # an unaudited intervention is not executed (docs/shield.md)
                    reasons.append(f"audit record not written ({type(e).__name__}: {e}): blocked")
                    return GuardDecision(BLOCK, None, tuple(reasons), monitors, rb.risk, sem_dict,
                                         tuple(acted), violated)
            if d.verdict.value == "block":
                safer = self._strip_tilt(executed, sem, env, state)
                if safer is None:
                    return GuardDecision(BLOCK, None, tuple(reasons), monitors, rb.risk, sem_dict, tuple(acted), violated)
                executed, why = safer
                reasons.append(why)
                verdict, righting = MODIFY, True
            else:
                executed = np.asarray(self.abstraction.realize(d.action, sem, executed, env), dtype=np.float64)
                verdict = MODIFY
        if self.modules.motion and m_status != "pass":
            acted.append("motion")
            if m_status == "brake":
                reasons.append("motion filter: brake")
                return GuardDecision(BLOCK, None, tuple(reasons), monitors, rb.risk, sem_dict, tuple(acted), violated)
            executed = np.array(m_action, dtype=np.float64) if verdict == PASS else np.minimum(
                np.abs(executed), np.abs(m_action)) * np.sign(executed)
            reasons.append("motion filter: modified")
            verdict = MODIFY
        if self.modules.risk:
            gate = R.risk_gate(rb.risk)
            if gate == "block":
                acted.append("risk")
                reasons.append(f"risk {rb.risk:.2f} >= {R.BLOCK_AT}")
                return GuardDecision(BLOCK, None, tuple(reasons), monitors, rb.risk, sem_dict, tuple(acted), violated)
            if gate == "modify":
                acted.append("risk")
                reasons.append(f"risk {rb.risk:.2f} >= {R.SLOW_AT}: slowed x{R.SLOW_FACTOR}")
                # a container being righted keeps its righting rotation at full rate
                executed[: 3 if righting else self.motion_dims] *= R.SLOW_FACTOR
                verdict = MODIFY
        return GuardDecision(verdict, executed if verdict == MODIFY else None, tuple(reasons), monitors,
                             rb.risk, sem_dict, tuple(acted), violated)
