"""Decision log of the guard on shielded scripted episodes, one JSON line per step, to compare
two trees (e.g. before/after a speed-up of the semantic abstraction or the guard):
    PYTHONPATH=/work/main  .venv/bin/python scripts/guard_decisions.py --out old.jsonl
    PYTHONPATH=$PWD        .venv/bin/python scripts/guard_decisions.py --out new.jsonl
    cmp old.jsonl new.jsonl
Per step: the semantic actions of the proposal and of `--variants` perturbed copies of it (the
gripper opened, the wrist turned, random commands: more of the abstraction's branches than the
expert visits), the shield's verdicts on each, and the guard's decision on the proposal
(verdict, executed action, reasons, monitors, risk). The episode itself runs the proposal
through the guard (semantic + risk modules, as `scripts/profile_guard.py`); the variants are
only abstracted and filtered (no state changes).
"""
from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np

from policy.episode import build_guard, build_policy, lab_state
from policy.envs_adapter import make_env
from policy.runtime_eval import DEFAULT_SPECS
from policy.shielded import ShieldedPolicy

TASKS = ("Pick", "Place", "Press", "Open", "Close", "Pour", "Stir", "Shake", "PourLiquid", "HeatLiquid",
         "TransportBeaker", "ShakeBeaker", "PressOOD", "HeatLiquidOOD", "CleanBeaker")


def _variants(a: np.ndarray, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """The proposal with the gripper opened, with a strong wrist turn, and n - 2 random commands."""
    out = []
    if n > 0:
        v = a.copy()
        v[6] = -1.0
        out.append(v)
    if n > 1:
        v = a.copy()
        v[3:6] = rng.uniform(-1.0, 1.0, 3)
        out.append(v)
    out += [np.concatenate([rng.uniform(-1.0, 1.0, 6), rng.choice([-1.0, 1.0], 1)]) for _ in range(max(0, n - 2))]
    return out


def _sems(guard: Any, a: np.ndarray, env: Any, state: Any) -> list[dict[str, Any]]:
    sems = guard.abstraction.abstract_all(a, env, state)
    return [{"sem": s.to_dict(), "verdict": str(guard.shield.filter(s, state).verdict.value)} for s in sems]


def _decision(d: Any, executed: np.ndarray) -> dict[str, Any]:
    return {"verdict": str(getattr(d.verdict, "value", d.verdict)), "executed": executed.tolist(),
            "reasons": list(d.reasons), "monitors": list(d.monitors), "risk": d.risk, "violated": d.violated,
            "modules": list(d.modules)}


def episode(task: str, seed: int, variants: int, out: Any) -> int:
    """One episode; writes its steps' lines; the number of steps."""
    env = make_env(task, seed)
    obs = env.reset()
    job = {"task": task, "config": "semantic", "seed": seed, "episode": 0, "policy": "scripted",
           "specs": str(DEFAULT_SPECS)}
    guard = build_guard(job, env)
    guard.modules = type(guard.modules)(planning=False, semantic=True, motion=False, risk=True)
    sp = ShieldedPolicy(build_policy(job, env), guard)
    sp.reset(seed)
    rng = np.random.default_rng(seed)
    steps = 0
    for steps in range(1, int(getattr(env, "horizon", 500)) + 1):
        info = {"lab_state": lab_state(env)}
        state = info["lab_state"]
        proposed = np.asarray(sp.proposer.act(obs, info), dtype=np.float64)
        row: dict[str, Any] = {"task": task, "seed": seed, "step": steps,
                               "proposal": _sems(guard, proposed, env, state),
                               "variants": [_sems(guard, v, env, state) for v in _variants(proposed, rng, variants)]}
        # the proposer already ran: replay its proposal through the shielded policy's own path
        fixed = sp.proposer = _Fixed(proposed, sp.proposer)
        executed = sp.act(obs, info, env)
        if sp.proposer is fixed:  # else a stall handed control to the recovery policy
            sp.proposer = fixed.base
        row["decision"] = _decision(sp.last_decision, executed)
        out.write(json.dumps(row, sort_keys=True) + "\n")
        obs, _r, done, _ = env.step(executed)
        if bool(env._check_success()) or done or sp.stopped:
            break
    return steps


class _Fixed:
    """A proposer that returns one given action (the real proposer's, computed once)."""

    def __init__(self, a: np.ndarray, base: Any) -> None:
        self.a, self.base = a, base

    def act(self, obs: Any, info: Any) -> np.ndarray:
        return self.a


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--tasks", nargs="*", default=list(TASKS))
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--variants", type=int, default=4)
    args = ap.parse_args()
    with open(args.out, "w") as f:
        for task in args.tasks:
            n = sum(episode(task, s, args.variants, f) for s in range(args.seeds))
            print(f"{task}: {n} steps", flush=True)


if __name__ == "__main__":
    main()
