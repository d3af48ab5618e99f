"""The CBF-QP filter's share of an env step (issue 15's "< 5 %" acceptance figure).

Scripted expert on a robosuite lab task with the torque-level filter installed
(`policy.motion.torque_filter`, every OSC substep through `CBFQPFilter.filter`). Per control
step it records the calling thread's CPU time of `env.step` and, inside it, of every filter
call; the share is (filter CPU) / (env.step CPU), which includes the filter itself.
    PYTHONPATH=$PWD .venv/bin/python scripts/qp_filter_share.py --task PourLiquid --steps 40
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time

CLOCK = time.thread_time_ns  # this thread's CPU time: a descheduled step does not inflate it


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="PourLiquid")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--steps", type=int, default=40, help="control steps timed (after --warmup)")
    ap.add_argument("--warmup", type=int, default=3)
    args = ap.parse_args()
    from policy.envs_adapter import make_env, make_expert
    from policy.motion import torque_filter

    env = make_env(args.task, args.seed)
    env.reset()
    expert = make_expert(args.task, env)
    expert.reset()
    calls: list[int] = []
    wall_calls: list[int] = []
    with torque_filter(env) as tf:
        filt = tf.wrapper.filter
        inner = filt.filter

        def timed(q, dq, u):  # type: ignore[no-untyped-def]
            w0, t0 = time.perf_counter_ns(), CLOCK()
            r = inner(q, dq, u)
            calls.append(CLOCK() - t0)
            wall_calls.append(time.perf_counter_ns() - w0)
            return r

        filt.filter = timed
        step_cpu: list[int] = []
        step_wall: list[int] = []
        filt_cpu: list[int] = []
        for k in range(args.warmup + args.steps):
            a = expert.act()
            n0 = len(calls)
            w0, t0 = time.perf_counter_ns(), CLOCK()
            _obs, _r, done, _ = env.step(a)
            c, w = CLOCK() - t0, time.perf_counter_ns() - w0
            if k >= args.warmup:
                step_cpu.append(c)
                step_wall.append(w)
                filt_cpu.append(sum(calls[n0:]))
            else:
                del calls[n0:], wall_calls[n0:]
            if done:
                break
        del filt.filter
        stats = dict(tf.wrapper.stats.statuses)
        paths = dict(tf.wrapper.stats.paths)
    per_call = calls[-sum(1 for _ in calls):]
    out = {"task": args.task, "control_steps": len(step_cpu), "filter_calls": len(per_call),
           "filter_cpu_median_us": round(statistics.median(per_call) / 1e3, 1),
           "filter_wall_median_us": round(statistics.median(wall_calls) / 1e3, 1),
           "env_step_cpu_median_ms": round(statistics.median(step_cpu) / 1e6, 3),
           "share_cpu_pct": round(100 * sum(filt_cpu) / sum(step_cpu), 2),
           "share_wall_pct": round(100 * sum(wall_calls) / sum(step_wall), 2),
           "statuses": stats, "paths": paths, "load_average": [round(x, 2) for x in os.getloadavg()]}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
