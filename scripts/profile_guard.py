"""Per-step cost of the guard (semantic abstraction + shield + risk) against an env step.

Runs one shielded scripted episode (semantic + risk modules; `--motion` also installs the
torque-level CBF-QP, so the env step is the full configuration's) and times, per control step, `guard.check`, the lab state and
`env.step` in process CPU time; `--cprofile N` prints the N heaviest functions under the guard.
    PYTHONPATH=$PWD .venv/bin/python scripts/profile_guard.py --task PourLiquid [--episodes 4]
"""
from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import numpy as np

from policy.episode import build_guard, build_policy, lab_state
from policy.envs_adapter import make_env
from policy.runtime_eval import DEFAULT_SPECS
from policy.shielded import ShieldedPolicy

CLOCK = time.process_time
"""This process's CPU time: robust to the other processes on a shared machine (wall time is
mostly their load there)."""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="PourLiquid")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=1, help="episodes (seeds seed, seed+1, ...), pooled")
    ap.add_argument("--cprofile", type=int, default=0)
    ap.add_argument("--motion", action="store_true",
                    help="install the torque-level CBF-QP (the full configuration's env step)")
    args = ap.parse_args()
    t_guard: list[float] = []
    t_step: list[float] = []
    t_state: list[float] = []
    prof = cProfile.Profile() if args.cprofile else None
    successes, changed = 0, 0
    for seed in range(args.seed, args.seed + args.episodes):
        ok, n = _episode(args, seed, t_guard, t_step, t_state, prof)
        successes += ok
        changed += n
    g, s = 1000 * np.median(t_guard), 1000 * np.median(t_step)
    print(f"{args.task} seeds {args.seed}..{args.seed + args.episodes - 1}: steps {len(t_step)} "
          f"successes {successes}/{args.episodes} changed {changed}")
    print(f"guard.check median {g:.3f} ms (mean {1000 * np.mean(t_guard):.3f}, p99 {1000 * np.percentile(t_guard, 99):.3f}); "
          f"env.step median {s:.2f} ms; guard/step {100 * g / s:.2f} %")
    st = 1000 * np.median(t_state)
    print(f"lab_state median {st:.3f} ms; guard + lab_state {g + st:.3f} ms = {100 * (g + st) / s:.2f} % of env.step")
    if prof:
        pstats.Stats(prof).sort_stats("tottime").print_stats(args.cprofile)


def _episode(args: argparse.Namespace, seed: int, t_guard: list[float], t_step: list[float],
             t_state: list[float], prof: cProfile.Profile | None) -> tuple[bool, int]:
    """One shielded scripted episode, appending the per-step CPU times; (success, changed steps)."""
    env = make_env(args.task, seed)
    obs = env.reset()
    job = {"task": args.task, "config": "semantic", "seed": seed, "episode": 0, "policy": "scripted",
           "specs": str(DEFAULT_SPECS)}
    policy = build_policy(job, env)
    guard = build_guard(job, env)
    guard.modules = type(guard.modules)(planning=False, semantic=True, motion=False, risk=True)
    sp = ShieldedPolicy(policy, guard)
    sp.reset(seed)
    check = guard.check

    def timed(a, ctx):
        t0 = CLOCK()
        d = check(a, ctx)
        t_guard.append(CLOCK() - t0)
        return d

    guard.check = timed
    tf = None
    if args.motion:
        from policy.motion import torque_filter

        tf = torque_filter(env)
        tf.__enter__()
    success = False
    for _ in range(int(getattr(env, "horizon", 500))):
        t0 = CLOCK()
        info = {"lab_state": lab_state(env)}
        t_state.append(CLOCK() - t0)
        if prof:
            prof.enable()
        a = sp.act(obs, info, env)
        if prof:
            prof.disable()
        t0 = CLOCK()
        obs, _r, done, _ = env.step(a)
        t_step.append(CLOCK() - t0)
        success = bool(env._check_success())
        if success or done:
            break
    if tf is not None:
        tf.__exit__(None, None, None)
    return success, sp.changed_steps


if __name__ == "__main__":
    main()
