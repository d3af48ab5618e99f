"""The CBF-QP filter's share of an env step (issue 15's "< 5 %" acceptance figure).

Scripted expert on a robosuite lab task with the torque-level filter installed
(`policy.motion.torque_filter`, every OSC substep through the wrapper's filtered
`run_controller`). Per control step it records the calling thread's CPU time (and wall time)
of `env.step` and, inside it, from the return of the env's own controller (OSC), which the
wrapper's `run_controller` calls first, to the return of the wrapper's `run_controller`: that
is everything the filter adds to a substep (reading q and dq from MuJoCo, the filter call on
whichever path, the wrapper's counts; only the call into the wrapper before the controller
runs, a Python call, is outside). share = (that sum) / (env.step), which includes it. `filter_call_*` is the older, narrower figure: the time inside
`CBFQPFilter.filter` calls only (the wrapper of this tree may answer most calls without one:
then `full_filter_calls` counts the rest). Works on any tree on PYTHONPATH, so old and new can
be run alternately (`--calibrate` runs the same harness without the filter: its "glue" is
the harness's own cost per substep, included, not subtracted, in the shares):
    PYTHONPATH=$PWD .venv/bin/python scripts/qp_filter_share.py --task PourLiquid --steps 40
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections.abc import Callable
from typing import Any

CLOCK = time.thread_time_ns  # this thread's CPU time: a descheduled step does not inflate it
WALL = time.perf_counter_ns


class Timed:
    """Wraps a no-argument callable, summing its CPU and wall time (ns) and counting calls."""

    def __init__(self, fn: Callable[..., Any], keep: bool = False) -> None:
        self.fn, self.cpu, self.wall, self.calls = fn, 0, 0, 0
        self.per_call: list[int] | None = [] if keep else None  # each call's CPU time (ns) when kept

    def __call__(self, *a: Any) -> Any:
        w0, t0 = WALL(), CLOCK()
        r = self.fn(*a)
        c = CLOCK() - t0
        self.wall += WALL() - w0
        self.cpu += c
        self.calls += 1
        if self.per_call is not None:
            self.per_call.append(c)
        return r


class Glue:
    """The time from the env's own controller returning to the wrapper's run_controller
    returning, summed (ns): everything the filter adds to a substep after the torque
    reference exists. Two clock pairs per substep (one when the inner controller returns, one
    when the wrapper returns), so the harness adds little inside the measured interval."""

    def __init__(self, own: Callable[[], Any]) -> None:
        self.own, self.cpu, self.wall, self.calls, self._c, self._w = own, 0, 0, 0, 0, 0

    def inner(self) -> Any:
        r = self.own()
        self._c, self._w = CLOCK(), WALL()
        return r

    def wrap(self, outer: Callable[[], Any]) -> Callable[[], Any]:
        def timed() -> Any:
            r = outer()
            c, w = CLOCK(), WALL()
            self.cpu += c - self._c
            self.wall += w - self._w
            self.calls += 1
            return r
        return timed


def run(task: str, seed: int, steps: int, warmup: int, calibrate: bool = False) -> dict[str, Any]:
    from policy.envs_adapter import make_env, make_expert
    from policy.motion import torque_filter

    env = make_env(task, seed)
    env.reset()
    expert = make_expert(task, env)
    expert.reset()
    ctrl = env.robots[0].composite_controller.part_controllers["right"]
    glue = Glue(ctrl.run_controller)  # the env's controller (OSC): the wrapper calls it as its inner
    ctrl.run_controller = glue.inner
    with torque_filter(env) as tf:
        # the wrapper's filtered run_controller; --calibrate: the env's own one again (no filter),
        # so that the "glue" measured is the timing harness's own cost
        ctrl.run_controller = glue.wrap(glue.inner if calibrate else ctrl.run_controller)
        filt = tf.wrapper.filter
        call = Timed(filt.filter, keep=True)
        filt.filter = call  # an instance attribute: what the wrapper's fallback looks up
        rows: list[tuple[int, int, int, int, int, int]] = []
        for k in range(warmup + steps):
            a = expert.act()
            before = (glue.cpu, glue.wall, call.cpu, glue.calls)
            w0, t0 = WALL(), CLOCK()
            _obs, _r, done, _ = env.step(a)
            c, w = CLOCK() - t0, WALL() - w0
            if k >= warmup:
                rows.append((c, w, glue.cpu - before[0], glue.wall - before[1], call.cpu - before[2],
                             glue.calls - before[3]))
            if done:
                break
        del filt.filter
        stats = tf.wrapper.stats
        statuses, paths = dict(stats.statuses), dict(stats.paths)
    step_cpu, step_wall = sum(r[0] for r in rows), sum(r[1] for r in rows)
    substeps = sum(r[5] for r in rows)
    return {"task": task, "control_steps": len(rows), "substeps": substeps, "full_filter_calls": call.calls,
            "env_step_cpu_median_ms": round(statistics.median(r[0] for r in rows) / 1e6, 3),
            "glue_cpu_mean_us": round(sum(r[2] for r in rows) / max(1, substeps) / 1e3, 2),
            "share_cpu_pct": round(100 * sum(r[2] for r in rows) / step_cpu, 2),
            "share_wall_pct": round(100 * sum(r[3] for r in rows) / step_wall, 2),
            # per control step (glue / env.step, CPU), median over the steps: the cache-cold steps
            # after a descheduling weigh less than in the ratio of sums
            "share_cpu_step_median_pct": round(100 * statistics.median(r[2] / r[0] for r in rows), 2),
            "filter_call_cpu_median_us": round(statistics.median(call.per_call) / 1e3, 1) if call.per_call else None,
            "filter_call_share_cpu_pct": round(100 * sum(r[4] for r in rows) / step_cpu, 2),
            "statuses": statuses, "paths": paths, "tree": os.environ.get("PYTHONPATH", ""), "calibrate": calibrate,
            "load_average": [round(x, 2) for x in os.getloadavg()]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", default="PourLiquid")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--steps", type=int, default=40, help="control steps timed (after --warmup)")
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--calibrate", action="store_true", help="no filter: the harness's own cost as 'glue'")
    args = ap.parse_args()
    print(json.dumps(run(args.task, args.seed, args.steps, args.warmup, args.calibrate)))


if __name__ == "__main__":
    main()
