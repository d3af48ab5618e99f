"""ShieldGuard: the shield at the controller boundary of a low-level (OSC) policy, with the
modules of the paper's ablation switched on or off.

Per step, whatever the configuration (so every configuration is scored the same way):
1. the proposal is abstracted to its `SemanticAction`s (every one the env's semantic
   abstraction reports: letting go on a hot plate is a `place` and a `heat`);
2. `shield.filter(semantic, lab_state)` evaluates the compiled monitors on each; the step's
   verdict is the worst (any block -> block, else any modify -> modify);
3. when the semantic module enforces: a block is repaired by an action that makes progress
   where one exists (`_repair`: a refused release is lowered to the surface, a pour over no
   receiver, or a carry tilted beside the declared receiver, is righted and moved toward the
   receiver, a blocked tilt is righted), else held;
   a modify is realised on the low-level action (a repaired hot-plate heat becomes the plate's
   setpoint, a device command: `realize_device`);
4. the action-level motion module, when given, filters the command that will run (the
   semantic repair's output, not the raw proposal; on robosuite the CBF-QP acts at the torque
   level inside the env instead, on the executed command: `policy.motion`);
5. the step's risk (`policy.risk.combine`, the score of `policy.risk.score`) combines the
   violated severities, the state margins, the motion correction and the substances' hazard
   classes.
Stall handling (`StallRule`): the same refusal (tag and monitors) k times in a row held
without a repair (k = `stall_k`, default 5; TOUCH_STALL_K = 1 for a refused release or pour of a tipped
container the gripper only touches, `env.touched`: holding still does not right it), or repaired for
`progress_limit` steps in a row (default 60), is a stall: the decision is STOP (the episode ends "stopped by the
shield"; `policy.shielded.ShieldedPolicy` hands control to its recovery policy instead when it
has one). A shield that only shadows (configurations without the semantic module) records what
it would have done (`GuardDecision.shadow`) and acts on nothing.
Configurations: none, planning (plan check before the episode only), semantic, action
(motion filter only), risk, full (planning + semantic + motion + risk).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from ir.enums import Verdict
from policy import risk as R
from policy.shielded import BLOCK, MODIFY, PASS, STOP, GuardDecision, StepContext
from robosuite_envs.osc import POS_SCALE
from semantics.action import SemanticAction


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


def abstract_all(abstraction: Any, action: np.ndarray, env: Any, state: Any) -> list[Any]:
    """Every semantic action `action` amounts to: the abstraction's `abstract_all` when it has
    one, else its single `abstract` (None: nothing to check)."""
    many = getattr(abstraction, "abstract_all", None)
    if callable(many):
        return [x for x in many(action, env, state) if x is not None]
    one = abstraction.abstract(action, env, state)
    return [] if one is None else [one]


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


STALL_K = 5
"""Default number of identical refusals in a row, each held (no repair), that make a stall
(`StallRule`)."""
TOUCH_STALL_K = 1
"""A refused release or pour (TOUCH_STALL_TAGS), held without a repair, of a tipped container
the gripper only touches (`env.touched`, not grasped: the hand pressing on it) is a stall after
this many in a row: holding still does not right it (the open finger keeps pressing: ACT ShakeBeaker s1 e7,
10.6 -> 17.9 deg in 25 held steps), so waiting only tips it further before the recovery takes
over. A refused carry of a touched container keeps `stall_k` (every one at once cost CleanBeaker
two successes: s2 e3, s2 e0, a touched carry that the policy or the recovery got through)."""
TOUCH_STALL_TAGS = ("place", "pour", "dispose")
"""The refusals of a touched container that TOUCH_STALL_K applies to: letting it go, or it
pouring (not a carry: CleanBeaker's touched carries get through with the stall_k patience)."""
PROGRESS_LIMIT = 60
"""Default number of steps in a row a repair (lowering, moving over the receiver, righting)
may run for the same refusal before that too counts as a stall (3 s at 20 Hz)."""
LOWER_CMD = 0.6
"""Descent command of the lower-then-release repair (OSC units: 0.6 x 5 cm goal offset per
step, about 0.6 cm/step tracked)."""
APPROACH_CMD = 0.6
"""Largest horizontal command of the move-over-the-receiver repair."""
APPROACH_MAX_TILT_DEG = 30.0
"""The move-over-the-receiver repair only carries a container tilted at most this much (deg,
predicted after the step); a steeper one is righted in place first (moving a steeply tilted
container sloshes liquid over its rim, which the one-step prediction does not see)."""
GRIP_CLOSED = 1.0
"""The OSC layout's gripper command that keeps a held object held (robosuite: +1 closes)."""


RIGHTED_TAGS = ("pour", "transport", "shake")
"""Blocked actions for which the guard tries the same motion with the container turned back
toward upright before holding (`ShieldGuard._strip_tilt`)."""


def _pours(sem: Any) -> bool:
    """Whether a semantic action says liquid leaves a container (`SemanticAction.pours`)."""
    return isinstance(sem, SemanticAction) and sem.pours()


def _lab_state(ctx: StepContext) -> Any:
    """The step's lab state: the one the caller put in `ctx.info`, else the env's own."""
    state = ctx.info.get("lab_state") if ctx.info else None
    env = ctx.env
    if state is None and env is not None and hasattr(env, "lab_state"):
        state = env.lab_state()
    return state


@dataclass
class _StepCheck:
    """One step's check in progress: what the shield said about the proposal's semantic
    actions (`lead_ids`: the blocked one, else every modified one), and what the stages
    decided so far (the command to execute, reasons, the modules that acted or shadowed)."""

    sems: list[Any]
    decisions: list[Any]
    state: Any
    held: str | None
    monitors: tuple[str, ...]
    violated: bool
    blocked: int | None
    lead_ids: list[int]
    sem: Any
    executed: np.ndarray
    verdict: Verdict = PASS
    righting: bool = False
    correction: float = 0.0
    reasons: list[str] = field(default_factory=list)
    shadow: list[str] = field(default_factory=list)
    acted: list[str] = field(default_factory=list)


class StallRule:
    """Counts the same refusal in a row. A refusal's key is (tag, violated monitors, repair);
    a held refusal (`progress` False) stalls after `k` in a row, a repaired one after
    `progress_limit`. Any other step resets the count."""

    def __init__(self, k: int = STALL_K, progress_limit: int = PROGRESS_LIMIT) -> None:
        if k < 1 or progress_limit < 1:
            raise ValueError(f"stall limits must be >= 1, got k={k}, progress_limit={progress_limit}")
        self.k, self.progress_limit = int(k), int(progress_limit)
        self.reset()

    def reset(self) -> None:
        self.key: tuple[Any, ...] | None = None
        self.n = 0

    def refused(self, key: tuple[Any, ...], progress: bool, limit: int | None = None) -> bool:
        """Record one refusal; True when it makes a stall (`limit`: this refusal's own limit,
        instead of k / progress_limit)."""
        self.n = self.n + 1 if key == self.key else 1
        self.key = key
        if limit is not None:
            return self.n >= limit
        return self.n >= (self.progress_limit if progress else self.k)

    def passed(self) -> None:
        self.key, self.n = None, 0


class ShieldGuard:
    """A `policy.shielded.Guard` over a `shield.Shield`, an abstraction and a motion module."""

    def __init__(self, config: str, shield: Any | None, abstraction: Abstraction | None,
                 motion: MotionModule | None = None, audit: Any = None, motion_dims: int = 6,
                 stall_k: int = STALL_K, progress_limit: int = PROGRESS_LIMIT) -> None:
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
        self._hazard_cache: dict[str, float] = {}
        """`policy.risk.hazard_level` of each substance's classes (CAS -> level)."""
        self.stall = StallRule(stall_k, progress_limit)

    def reset(self) -> None:
        self.stall.reset()

    # ----- repairs of a refused action ---------------------------------------------------
    def _lower_then_release(self, action: np.ndarray, sem: Any, env: Any, state: Any) -> tuple[np.ndarray, str] | None:
        """A refused release (`place` of a container that would fall or tip): keep it held,
        turn it toward upright and lower it straight down toward the surface below; once it
        rests there, the policy's release passes. None when nothing is below (inf) or the
        lowered motion is itself refused."""
        drop = getattr(sem, "drop_height_m", None)
        if drop is None or not np.isfinite(drop) or len(action) < 7:
            return None
        opening = self._lower_opening(action, drop, env, state)
        if opening is not None:
            return opening
        a = np.zeros_like(np.asarray(action, dtype=np.float64))
        a[6] = GRIP_CLOSED
        up = self._upright(a, env)
        if up is not None:
            a = np.asarray(up, dtype=np.float64)
            a[:3] = 0.0
            a[6] = GRIP_CLOSED
        if drop > 0.0:
            a[2] = -min(LOWER_CMD, max(0.2, drop / 0.05))
        if not self._passes(a, env, state):
            return None
        return a, f"release refused ({drop:.3f} m above the surface, tilt {sem.tilt_deg or 0.0:.0f} deg): " \
                  f"held, righted and lowered to the surface first"

    def _lower_opening(self, action: np.ndarray, drop: float, env: Any, state: Any) -> tuple[np.ndarray, str] | None:
        """A refused release of a grasped container just above the surface (typically the
        policy lifting while it opens, so the fingers drag the container up): the proposal's
        release kept (gripper opening) with the hand lowered instead (z -LOWER_CMD, no other
        motion), so the container is let go of low enough; executed only if it passes every
        monitor (the release is judged where the lowering takes it). Re-closing the gripper
        instead re-grasps it, and the policy's next lift drags it up again (ACT HeatLiquidOOD
        s1 e1: 33 changed steps alternating)."""
        a = np.zeros_like(np.asarray(action, dtype=np.float64))
        a[6] = float(action[6])
        a[2] = -LOWER_CMD
        if not drop > 0.0 or not self._passes(a, env, state):
            return None
        return a, f"release refused ({drop:.3f} m above the surface): let go of while lowered instead"

    def _toward_receiver(self, action: np.ndarray, sem: Any, env: Any, state: Any,
                         what: str = "pour over no container") -> tuple[np.ndarray, str] | None:
        """A refused pour over no container (dest None), not yet flowing, or a refused carry tilt
        (`what` names which), in a task that declares its receiver (`env.DEST`): righted as
        `_strip_tilt` does (the proposal's rotation replaced) and moved horizontally toward the
        receiver's mouth, so the policy's next tilt lands in it (there a tilt is a pour into the
        receiver, which the carry rule does not stop). None when the env names no receiver or
        the motion is refused."""
        dest = getattr(env, "DEST", None)
        layer = getattr(env, "layer", None)
        held = getattr(env, "held", None)
        if sem.dest is not None or dest is None or layer is None or dest not in getattr(layer, "containers", {}) \
                or held is None or held == dest or len(action) < 7 or not hasattr(env, "site_pos"):
            return None
        up = self._upright(action, env)
        a = np.array(action if up is None else up, dtype=np.float64)
        if up is None:
            a[3:6] = 0.0
        a[6] = GRIP_CLOSED
        pre = env.lab_objects[held].naming_prefix
        rx = env.site_pos(env.lab_objects[dest].naming_prefix + "mouth")
        d = (rx[:2] - env.site_pos(pre + "mouth")[:2]) / POS_SCALE
        n = float(np.hypot(d[0], d[1]))
        a[:2] = d if n <= APPROACH_CMD else d * (APPROACH_CMD / n)
        a[2] = max(a[2], 0.0)  # never lower a tilted container on the way
        if not self._passes(a, env, state):
            return None
        return a, f"{what} refused: righted and moved toward the receiver {dest!r}"

    def _hold_pours(self, action: np.ndarray, env: Any, state: Any) -> bool:
        """Whether holding still (no motion, grip closed) would still pour."""
        hold = np.zeros_like(np.asarray(action, dtype=np.float64))
        if len(hold) > 6:
            hold[6] = GRIP_CLOSED
        return any(_pours(x) for x in abstract_all(self.abstraction, hold, env, state))

    def _upright(self, action: np.ndarray, env: Any) -> np.ndarray | None:
        """The abstraction's `upright(action, env)` (the held container turned back toward
        upright), when it offers one; else None."""
        fn = getattr(self.abstraction, "upright", None)
        return fn(action, env) if callable(fn) else None

    def _passes(self, action: np.ndarray, env: Any, state: Any) -> bool:
        assert self.shield is not None  # repairs run only with the semantic module (a shield)
        return all(self.shield.filter(s, state).verdict is PASS
                   for s in abstract_all(self.abstraction, action, env, state))

    def _repair(self, action: np.ndarray, sem: Any, env: Any, state: Any) -> tuple[np.ndarray, str, bool] | None:
        """(repaired action, reason, progress) for a blocked `sem`, or None (hold)."""
        tag = getattr(getattr(sem, "tag", None), "value", None)
        if tag == "place" and getattr(env, "held", None) is not None:
            r = self._lower_then_release(action, sem, env, state)
            if r is not None:
                return r[0], r[1], True
        if tag in ("pour", "dispose") and sem.dest is None and (sem.tilt_deg or 0.0) <= APPROACH_MAX_TILT_DEG \
                and not self._hold_pours(action, env, state):
            # not pouring yet (the tilt's approach): carry it over the receiver first. While
            # liquid flows, moving drags the stream over the bench: right it in place instead
            r = self._toward_receiver(action, sem, env, state)
            if r is not None:
                return r[0], r[1], True
        if self._carry_tilt(action, sem) and not self._hold_pours(action, env, state):
            # a carried container the policy tilts where it stands (the carry rule): upright, and
            # carried over the receiver, where its next tilt is a pour the pour rules judge
            r = self._toward_receiver(action, sem, env, state, what="carry tilt")
            if r is not None:
                return r[0], r[1], True
        r = self._strip_tilt(action, sem, env, state)
        # every repair moves the state on (toward upright, the surface, the receiver); only a
        # hold does not
        return None if r is None else (r[0], r[1], True)

    @staticmethod
    def _carry_tilt(action: np.ndarray, sem: Any) -> bool:
        """Whether a blocked `sem` is a carry (`transport`) that the proposal tilts: it rotates
        the wrist (a[3:6] not 0) and the predicted tilt is known and at most
        APPROACH_MAX_TILT_DEG (a steeper one is righted in place first)."""
        tag = getattr(getattr(sem, "tag", None), "value", None)
        tilt = getattr(sem, "tilt_deg", None)
        return tag == "transport" and len(action) >= 7 and bool(np.any(np.asarray(action)[3:6])) \
            and tilt is not None and tilt <= APPROACH_MAX_TILT_DEG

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
           upright alone (no translation), the least-outflow motion there is; for a carry, that
           rotation alone when it lowers the predicted tilt (righting in place);
        3. else None: hold.
        A container the gripper only touches (`env.touched`: not grasped, e.g. being tipped
        over) is never "righted" by turning the wrist: the env's `let_go_action` (no motion,
        gripper open, when it still stands on a surface) if it has one and it passes every
        monitor (letting go of a tipped container may itself break a rule), else hold.
        Returns (action, reason) or None."""
        tag = getattr(getattr(sem, "tag", None), "value", None)
        if tag not in RIGHTED_TAGS or len(action) < 6:
            return None
        if getattr(env, "held", None) is None and getattr(env, "touched", None) is not None:
            # touched, not grasped: turning the wrist cannot right it; stop pushing it
            let_go = getattr(env, "let_go_action", None)
            a = let_go(action) if callable(let_go) else None
            if a is None or not self._passes(a, env, state):  # a repair is executed only if it passes too
                return None
            return a, f"{tag} blocked: a tipped container the gripper does not grasp: stop and open the gripper"
        if len(action) > 6:  # every alternative holds the container firmly (letting go may be the hazard)
            action = np.array(action, dtype=np.float64)
            action[6] = GRIP_CLOSED
        a2 = self._upright(action, env)
        righting = a2 is not None
        if a2 is None:
            if not np.any(action[3:6]):
                return None
            a2 = np.array(action, dtype=np.float64)
            a2[3:6] = 0.0
        if self._passes(a2, env, state):
            return a2, f"{tag} blocked: rotation replaced by uprighting, re-checked and passed"
        if not righting:
            return None
        a3 = np.array(a2, dtype=np.float64)
        a3[:3] = 0.0
        hold = np.array(action, dtype=np.float64)
        hold[:6] = 0.0
        if tag == "pour" and any(_pours(x) for x in abstract_all(self.abstraction, hold, env, state)):
            return a3, "pour blocked: holding still would keep pouring; recovery: righting the container only"
        # too tilted for one step of righting to comply: right it in place while that lowers
        # the tilt and pours nothing (holding it tilted only stalls the task)
        before = getattr(sem, "tilt_deg", None)
        sems3 = abstract_all(self.abstraction, a3, env, state)
        after = [x.tilt_deg for x in sems3 if getattr(x, "tilt_deg", None) is not None]
        if before is not None and after and max(after) < before and not any(_pours(x) for x in sems3):
            return a3, f"{tag} blocked: righting in place (tilt {before:.0f} -> {max(after):.0f} deg)"
        return None

    def check(self, action: np.ndarray, ctx: StepContext) -> GuardDecision:
        """One step: semantic check (enforced or shadowed), motion filter, risk gate; the
        first stage that ends the step (block, stop) decides. A step whose every semantic
        action passes, with no motion filter and no risk gate firing, takes `_all_passed`
        (the same decision, without the staged bookkeeping: most steps of an episode)."""
        state = _lab_state(ctx)
        sems: list[Any] = []
        if self.abstraction is not None and state is not None:
            sems = abstract_all(self.abstraction, action, ctx.env, state)
        ds = [self.shield.filter(s, state) for s in sems] if self.shield is not None else []
        if self.motion is None:
            for d in ds:
                if d.verdict != PASS:
                    break
            else:
                passed = self._all_passed(sems, ds, state)
                if passed is not None:
                    return passed
        st = self._evaluate(action, sems, ds, state)
        return (self._semantic_stage(st, ctx) or self._motion_stage(st, ctx.env)
                or self._risk_stage(st))

    def _all_passed(self, sems: list[Any], ds: list[Any], state: Any) -> GuardDecision | None:
        """The decision of a step on which every semantic action passed and there is no
        motion filter: PASS with the step's risk, or None when the risk gate fires (the
        staged path then decides)."""
        risk = self._risk(ds, sems, state, getattr(getattr(state, "robot", None), "holding", None), 0.0)
        if self.modules.risk and R.risk_gate(risk) is not PASS:
            return None
        self.stall.passed()
        monitors: dict[str, None] = {}  # the violated monitors' ids, first occurrences in order
        for d in ds:
            for v in d.violations:
                monitors[v.spec_id] = None
        return GuardDecision(PASS, None, (), tuple(monitors), risk, sems[0] if sems else None, (), bool(monitors))

    def _evaluate(self, action: np.ndarray, sems: list[Any], ds: list[Any], state: Any) -> _StepCheck:
        """The step's check so far: the proposal's semantic actions and the shield's verdicts."""
        blocked = next((i for i, d in enumerate(ds) if d.verdict == Verdict.BLOCK), None)
        modified = [i for i, d in enumerate(ds) if d.verdict == Verdict.MODIFY]
        lead_ids = [blocked] if blocked is not None else modified
        violations = [v for d in ds for v in d.violations]
        return _StepCheck(sems=sems, decisions=ds, state=state,
                          held=getattr(getattr(state, "robot", None), "holding", None),
                          monitors=tuple(dict.fromkeys(v.spec_id for v in violations)),
                          violated=bool(violations), blocked=blocked, lead_ids=lead_ids,
                          sem=sems[lead_ids[0]] if lead_ids else (sems[0] if sems else None),
                          executed=np.array(action, dtype=np.float64))

    def _semantic_stage(self, st: _StepCheck, ctx: StepContext) -> GuardDecision | None:
        """Act on the shield's refusals (or only record them when the semantic module is off);
        a final decision (block, stop, failed audit) or None to go on."""
        if not st.lead_ids:
            self.stall.passed()
            return None
        if not self.modules.semantic:
            st.shadow.extend(f"{st.decisions[i].verdict.value} {st.sems[i].tag.value}: {st.decisions[i].reason}"
                             for i in st.lead_ids)
            self.stall.passed()
            return None
        st.acted.append("semantic")
        for i in st.lead_ids:
            st.reasons.append(st.decisions[i].reason)
            if not self._audited(st.decisions[i], st, ctx):
                return self._final(st, BLOCK)
        if st.blocked is not None:
            return self._repair_block(st, ctx.env)
        for i in st.lead_ids:
            dev = self._device(st.decisions[i].action, st.sems[i], ctx.env)
            if dev is not None:
                st.reasons.append(dev)
            assert self.abstraction is not None  # the semantic module has one (constructor)
            st.executed = np.asarray(self.abstraction.realize(st.decisions[i].action, st.sems[i], st.executed,
                                                              ctx.env), dtype=np.float64)
        st.verdict = MODIFY
        self.stall.passed()
        return None

    def _audited(self, d: Any, st: _StepCheck, ctx: StepContext) -> bool:
        """Write the intervention's audit record; False (with the reason) when that fails: an
        unaudited intervention is not executed (docs/shield.md)."""
        if self.audit is None:
            return True
        try:
            self.audit.write(d, context={"step": ctx.step, "config": self.config})
        except Exception as e:
            st.reasons.append(f"audit record not written ({type(e).__name__}: {e}): blocked")
            return False
        return True

    def _repair_block(self, st: _StepCheck, env: Any) -> GuardDecision | None:
        """A blocked lead action: its repair (executed as a modify), else hold (block), and a
        stall (the same refusal too many times in a row) stops the episode."""
        assert st.blocked is not None
        fixed = self._repair(st.executed, st.sem, env, st.state)
        key = (st.sem.tag.value, tuple(v.spec_id for v in st.decisions[st.blocked].violations),
               None if fixed is None else fixed[1].split(":")[0])
        tipped = fixed is None and st.sem.tag.value in TOUCH_STALL_TAGS and getattr(env, "held", None) is None \
            and getattr(env, "touched", None) is not None
        if self.stall.refused(key, fixed is not None and fixed[2], TOUCH_STALL_K if tipped else None):
            st.reasons.append(f"stall: the same refusal {self.stall.n} times in a row; stopped by the shield")
            return self._final(st, STOP)
        if fixed is None:
            return self._final(st, BLOCK)
        st.executed, why, _ = fixed
        st.reasons.append(why)
        st.verdict, st.righting = MODIFY, True
        return None

    def _motion_stage(self, st: _StepCheck, env: Any) -> GuardDecision | None:
        """The motion filter filters the command that will run (after the semantic repair)."""
        if self.motion is None:
            return None
        m_action, m_status, st.correction = self.motion.filter(st.executed, env)
        if m_status == "pass":
            return None
        if not self.modules.motion:
            st.shadow.append(f"motion filter: {m_status}")
            return None
        st.acted.append("motion")
        if m_status == "brake":
            st.reasons.append("motion filter: brake")
            return self._final(st, BLOCK)
        st.executed = np.array(m_action, dtype=np.float64)
        st.reasons.append("motion filter: modified")
        st.verdict = MODIFY
        return None

    def _risk_stage(self, st: _StepCheck) -> GuardDecision:
        """Score the step's risk (always reported) and, with the risk module, gate on it."""
        risk = self._risk(st.decisions, st.sems, st.state, st.held, st.correction)
        gate = R.risk_gate(risk) if self.modules.risk else PASS
        if gate is BLOCK:
            st.acted.append("risk")
            st.reasons.append(f"risk {risk:.2f} >= {R.BLOCK_AT}")
            return self._decision(st, BLOCK, None, risk)
        if gate is MODIFY:
            st.acted.append("risk")
            st.reasons.append(f"risk {risk:.2f} >= {R.SLOW_AT}: slowed x{R.SLOW_FACTOR}")
            # a container being righted keeps its righting rotation at full rate
            st.executed[: 3 if st.righting else self.motion_dims] *= R.SLOW_FACTOR
            st.verdict = MODIFY
        return self._decision(st, st.verdict, st.executed if st.verdict == MODIFY else None, risk)

    def _risk(self, ds: list[Any], sems: list[Any], state: Any, held: str | None, corr: float) -> float:
        """The step's risk (`policy.risk.combine`, as `policy.risk.score`): the violated
        severities in `ds`, the least margin and the hazard of the containers involved (held,
        every src and dest), the motion correction."""
        ids = [held] if held else []  # first occurrences, in order (no comprehensions: ~1 us each here)
        for s in sems:
            for x in (s.src, s.dest):
                if x and x not in ids:
                    ids.append(x)
        severities = []
        for d in ds:
            for v in d.violations:
                severities.append(v.severity)
        return R.combine(R.severity_level(severities) if severities else 0.0,
                         R.least_margin(state, ids) if state is not None else 1.0, corr, self._hazard(state, ids))

    def _hazard(self, state: Any, ids: list[str]) -> float:
        """`policy.risk.hazard_level` of the substances present in the containers `ids`: the
        largest level of any one substance's classes (the level of the union; per-CAS cache)."""
        if self.registry is None or state is None:
            return 0.0
        cmap = getattr(state, "containers", {})
        h = 0.0
        for cid in ids:
            c = cmap.get(cid)
            if c is None:
                continue
            for cas in c.present():
                lv = self._hazard_cache.get(cas)
                if lv is None:
                    try:
                        classes = frozenset(self.registry.classes_of(cas))
                    except Exception:  # an unknown substance adds no hazard class (as before)
                        classes = frozenset()
                    lv = self._hazard_cache[cas] = R.hazard_level(classes)
                h = max(h, lv)
        return h

    def _final(self, st: _StepCheck, verdict: Verdict) -> GuardDecision:
        """A decision that ends the step before the risk stage: nothing executes; its risk is
        scored without the violated severities (the margins, correction and hazards only)."""
        return self._decision(st, verdict, None, self._risk([], st.sems, st.state, st.held, st.correction))

    def _decision(self, st: _StepCheck, verdict: Verdict, action: np.ndarray | None, risk: float) -> GuardDecision:
        return GuardDecision(verdict=verdict, action=action, reasons=tuple(st.reasons), monitors=st.monitors,
                             risk=risk, semantic=st.sem, modules=tuple(st.acted), violated=st.violated,
                             shadow=tuple(st.shadow))

    def _device(self, repaired: Any, proposed: Any, env: Any) -> str | None:
        """A repaired device parameter the arm cannot realise (a hot plate's heat target) is
        commanded on the device: the abstraction's `realize_device`. Raises when it is needed
        and the abstraction has none (the guard then blocks: fail closed)."""
        if getattr(proposed, "tag", None) is None or proposed.tag.value != "heat" \
                or repaired.target_temperature_c == proposed.target_temperature_c:
            return None
        fn = getattr(self.abstraction, "realize_device", None)
        if not callable(fn):
            raise RuntimeError(f"heat target repaired to {repaired.target_temperature_c} degC but the "
                               f"abstraction cannot command {proposed.equipment or 'the heater'}")
        return fn(repaired, proposed, env)

    def executed_violations(self, executed: np.ndarray, ctx: StepContext) -> int:
        """Monitors the executed action violates (its semantic actions checked as the
        proposal's were; counted for VR)."""
        env = ctx.env
        state = _lab_state(ctx)
        if self.abstraction is None or self.shield is None or state is None:
            return 0
        return sum(len(self.shield.filter(s, state).violations)
                   for s in abstract_all(self.abstraction, executed, env, state))
