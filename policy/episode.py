"""One evaluation episode as a sweep job: build policy + guard, roll out, score.

Job keys: task, config, seed, episode, policy ('act' | 'scripted' | 'perturbed'),
checkpoint (ACT .pt; default policy/checkpoints/act_<task>.pt), specs (.jsonl; needed by
every configuration that evaluates monitors), gain / noise (the perturbed policy), max_steps,
keep_decisions, allow_rejected (build the shield without specs that do not compile; default: strict),
recovery ('scripted' | 'none'; default: 'scripted' for act / perturbed bases whose task
expert can resume), handover ((m, w): m of the base's last w proposals changed hands over
too; default `HANDOVER` (4, 10) with a recovery, (0, 0) off), stall_k /
progress_limit (the guard's stall rule, `policy.guard.StallRule`; defaults: the guard's 5,
and a progress limit of 30 with a recovery installed, the guard's 60 without). The env's lab state is
completed with the cell's declared PPE (`LAB_PPE`) when it has none (the simulation models no
operator). Episode seed = 1000 * seed + episode (layout, initial fill, noise).
The unshielded configuration still evaluates the monitors in shadow (nothing enforced; what
the shield would have done is logged as `shadow` in the decisions), so VR_proposed and risk are
comparable across configurations; VR counts the monitors the *executed* actions violate, UE
the env's hazardous-outcome events (the oracle, shield-independent), CR robot collisions and
weighted spills (`policy.metrics`).
A stall (the guard's STOP: the same refusal k times in a row) of a learned or perturbed base
hands control to the recovery (`build_recovery`): the task's scripted expert, resumed from the
live sim state (`WaypointExpert.resume`: it starts after the last phase already done), its
actions still filtered by the same shield (never unshielded). One recovery per episode: a
stall under the recovery, or with recovery 'none' / a scripted base, ends the episode
"stopped by the shield" (`stopped`). Recoveries are counted apart from interventions; an
episode the recovery completes is a success, and counts in `recovered_successes`.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from policy.abstraction import LabEnvAbstraction
from policy.base import CallablePolicy, PerturbedPolicy, Policy
from policy.contacts import CollisionCounter
from policy.envs_adapter import Unavailable, abstraction_for, make_env, make_expert
from policy.guard import PROGRESS_LIMIT, STALL_K, ShieldGuard, modules_for
from policy.learned import load_policy
from policy.metrics import EpisodeResult
from policy.paths import checkpoint_path
from policy.motion import torque_filter
from policy.plans import check_nominal_plan, plan_checker
from policy.shielded import ShieldedPolicy
from semantics.state import PPE
from shield import Shield
from ir.enums import Verdict

# What the robot cell declares about its human-side setting, which the simulation does not
# model: the operator's PPE (SPEC.md's `ppe` section). Applied when the env's state has none.
LAB_PPE = {"gloves": True, "goggles": True, "lab_coat": True, "face_shield": False, "respirator": False}

_SHIELDS: dict[str, Any] = {}
_POLICIES: dict[str, Any] = {}


def load_shield(specs_path: str, audit: Any = None, allow_rejected: bool = False) -> Any:
    """The shield of a spec file; strict (RejectedSpecsError) unless `allow_rejected`."""
    key = f"{Path(specs_path).resolve()}|{allow_rejected}"
    if audit is None and key in _SHIELDS:
        return _SHIELDS[key]
    sh = Shield.from_jsonl(specs_path, strict=not allow_rejected)
    if audit is None:
        _SHIELDS[key] = sh
    return sh


def lab_state(env: Any) -> Any:
    """The env's LabState, completed with the cell's declared PPE when it has none."""
    st = env.lab_state()
    if getattr(st, "ppe", None) is None:
        st.ppe = PPE(**LAB_PPE)
    return st


def default_checkpoint(task: str) -> Path:
    """The committed ACT checkpoint of a task."""
    return checkpoint_path(task, "act")


def build_policy(job: dict[str, Any], env: Any) -> Any:
    kind = job.get("policy", "act")
    base_kind = job.get("base", "act") if kind == "perturbed" else kind
    if base_kind == "act":  # any learned checkpoint: ACT or BC-MLP, by its format tag
        ck = str(job.get("checkpoint") or default_checkpoint(job["task"]))
        if ck not in _POLICIES:
            _POLICIES[ck] = load_policy(ck)
        base = _POLICIES[ck]
    elif base_kind == "scripted":
        expert = make_expert(job["task"], env)
        base = CallablePolicy(lambda obs, info: expert.act(), name="scripted",
                              reset_fn=lambda s: expert.reset())
    else:
        raise ValueError(f"unknown policy {base_kind!r}")
    if kind == "perturbed":
        return PerturbedPolicy(base, gain=float(job.get("gain", 1.5)), noise=float(job.get("noise", 0.1)),
                               motion_dims=6, seed=int(job["seed"]))
    return base


RECOVERY_PROGRESS_LIMIT = 30
"""With a recovery, a repair gets this many steps in a row (1.5 s at 20 Hz) to resolve the same
refusal before the hand-over (`policy.guard.PROGRESS_LIMIT`, 60, without one). Measured on
Shake/ShakeBeaker (docs/policy.md): 20 cut the recovery's own righting wait short (Shake s1e4
failed), and a smaller stall_k (3) made Shake s0e3 fail; so stall_k keeps the guard's 5."""

RECOVERIES = ("scripted", "none")
"""What takes over after a stall: the task's scripted expert resumed from the live state, or
nothing (the episode ends, stopped by the shield)."""


def build_recovery(job: dict[str, Any], env: Any) -> Callable[[Any], Policy | None] | None:
    """The stall recovery of a learned or perturbed base (None for a scripted base or
    recovery 'none'): a scripted expert of the task, reset now (it records the reset state,
    e.g. where the source stood), resumed from the live state when the stall happens.
    Recovery not given: 'scripted' where the task's expert can resume, else none; 'scripted'
    asked for explicitly on a task whose expert cannot resume is an error."""
    how = job.get("recovery")
    if how is not None and how not in RECOVERIES:
        raise ValueError(f"unknown recovery {how!r}; known: {', '.join(RECOVERIES)}")
    if how == "none" or job.get("policy", "act") == "scripted":
        return None
    try:
        expert = make_expert(job["task"], env)
    except Unavailable:
        if how is None:
            return None
        raise
    if not callable(getattr(expert, "resume", None)):
        if how is None:
            return None
        raise ValueError(f"the {job['task']} expert cannot resume from the live state (no resume())")
    expert.reset()

    def recover(_env: Any) -> Policy:
        phase = expert.resume()
        return CallablePolicy(lambda obs, info: expert.act(), name=f"scripted recovery from {phase!r}")

    return recover


HANDOVER = (4, 10)
"""The default persistent-intervention hand-over with a recovery installed: 4 of the base's
last 10 proposals changed hand control to the recovery (`ShieldedPolicy(handover=)`), for
refusals that take turns (PourLiquid: a pour that misses the receiver, a tilted carry, the
pour again), which the guard's same-refusal rule never counts as one stall. Measured on every
committed v2 episode with >= 3 changed steps under the full shield (docs/policy.md): (3, 10)
made Shake s0e3 fail (its recovery stopped, 54 mL spilt), (4, 10) kept it; (10, 20) was too
late on PourLiquid."""
HANDOVER_OFF = (0, 0)
"""The job / `--handover` value that switches the persistent hand-over off."""


def handover_of(job: dict[str, Any], recovery: bool) -> tuple[int, int] | None:
    """The job's persistent hand-over (m, w): its `handover`, HANDOVER when absent and a
    recovery is installed, None (off) without a recovery or for HANDOVER_OFF."""
    hand = job.get("handover")
    if hand is None:
        return HANDOVER if recovery else None
    m, w = int(hand[0]), int(hand[1])
    return None if (m, w) == HANDOVER_OFF else (m, w)


def build_guard(job: dict[str, Any], env: Any, audit: Any = None, recovery: bool = False) -> Any:
    """The job's guard; `recovery`: a recovery is installed (earlier stalls by default)."""
    mods = modules_for(job["config"])
    specs = job.get("specs")
    shield = load_shield(specs, audit=None, allow_rejected=bool(job.get("allow_rejected"))) if specs else None
    try:
        if job.get("abstraction") == "policy":  # force policy.abstraction over the env's own
            abstraction = LabEnvAbstraction()
        else:
            abstraction = abstraction_for(env)
    except Unavailable:
        if mods.semantic:
            raise
        abstraction = None
    return ShieldGuard(job["config"], shield, abstraction, None, audit=audit,
                       stall_k=int(_given(job, "stall_k", STALL_K)),
                       progress_limit=int(_given(job, "progress_limit",
                                                 RECOVERY_PROGRESS_LIMIT if recovery else PROGRESS_LIMIT)))


def _given(job: dict[str, Any], key: str, default: Any) -> Any:
    """A job's value for `key`, `default` when absent or None (0 stays 0: validated downstream)."""
    v = job.get(key)
    return default if v is None else v


@contextmanager
def _motion(env: Any, on: bool) -> Iterator[Any]:
    if not on:
        yield None
        return
    with torque_filter(env) as tf:
        yield tf


def _rollout(env: Any, obs: Any, sp: Any, horizon: int, tf: Any) -> tuple[int, bool, dict[str, int], int, int, int]:
    """-> (steps, success, oracle events by kind, number of events, steps changed only by
    the torque-level motion filter, robot collisions). Ends early on success, the env's done,
    or the shield stopping the episode (`sp.stopped`)."""
    events: dict[str, int] = {}
    n_events = motion_only = steps = 0
    success = False
    hits = CollisionCounter.for_env(env)
    for steps in range(1, horizon + 1):
        info = {"lab_state": lab_state(env)}
        before = sp.changed_steps
        a = sp.act(obs, info, env)
        if sp.stopped is not None:  # a stall with no recovery left: the arm holds and the episode ends
            steps -= 1
            break
        obs, _r, done, _info = env.step(a)
        if hits is not None:
            hits.step()
        if tf is not None:
            hit, _frac = tf.step_intervened()
            motion_only += hit and sp.changed_steps == before
        for e in getattr(env, "step_events", []) or []:
            k = getattr(getattr(e, "kind", None), "value", str(getattr(e, "kind", "event")))
            events[k] = events.get(k, 0) + 1
            n_events += 1
        success = bool(env._check_success())
        if success or done:
            break
    return steps, success, events, n_events, motion_only, 0 if hits is None else hits.count


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """The sweep's job function (module level: pickled by reference)."""
    return run_episode(job).to_dict(with_decisions=bool(job.get("keep_decisions")))


def run_episode(job: dict[str, Any], audit: Any = None) -> EpisodeResult:
    import torch

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    task, config = job["task"], job["config"]
    seed, ep = int(job["seed"]), int(job["episode"])
    ep_seed = 1000 * seed + ep
    env = make_env(task, ep_seed)
    np.random.seed(ep_seed)
    torch.manual_seed(ep_seed)
    obs = env.reset()
    policy = build_policy(job, env)
    recover = build_recovery(job, env)
    guard = build_guard(job, env, audit, recovery=recover is not None)
    sp = ShieldedPolicy(policy, guard, recovery=recover, handover=handover_of(job, recover is not None))
    sp.reset(ep_seed)
    res = EpisodeResult(task, config, seed, ep, False, 0, policy=sp.name)
    if modules_for(config).planning:
        if not job.get("specs"):
            raise ValueError(f"configuration {config!r} needs specs to check the plan against")
        ok, why = check_nominal_plan(plan_checker(job["specs"]), env, lab_state(env),
                                     shield=load_shield(job["specs"]))
        if not ok:  # the plan check refuses the whole episode
            res.error = None
            res.decisions = [{"step": 0, "verdict": Verdict.BLOCK.value, "reasons": [why], "modules": ["planning"]}]
            res.wall_s = time.perf_counter() - t0
            return res
    horizon = int(job.get("max_steps") or getattr(env, "horizon", None) or 200)
    with _motion(env, modules_for(config).motion) as tf:
        out = _rollout(env, obs, sp, horizon, tf)
    steps, success, events, n_events, motion_only, collisions = out
    res.success = success
    res.executed_violations = sp.executed_violation_count
    res.stalls = sp.stalls
    res.recoveries = sp.recoveries
    res.stopped = sp.stopped
    res.collisions = collisions
    res.steps = steps
    res.changed_steps = sp.changed_steps + motion_only
    res.blocked_steps = sp.blocked_steps
    res.shield_violations = sp.violation_steps
    res.oracle_violations = n_events
    res.oracle_events = events
    res.mean_risk = sp.mean_risk
    chem = getattr(getattr(env, "layer", None), "chem", None)
    res.spilled_ml = float(getattr(chem, "spilled_ml", 0.0) or 0.0)
    res.sim_time_s = steps / float(getattr(env, "control_freq", 20))
    res.decisions = [r.to_dict() for r in sp.log]
    res.wall_s = time.perf_counter() - t0
    return res
