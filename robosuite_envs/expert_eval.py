"""Scripted-expert evaluation: success rate of a task's expert over seeded episodes."""

from __future__ import annotations

import time
from typing import Any

from robosuite_envs.catalog import make, make_expert, task_info
from robosuite_envs.experts.base import run_episode


def expert_success(task: str, episodes: int = 20, seed: int = 0, **make_kw: Any) -> dict[str, Any]:
    """Run the expert on seeds seed..seed+episodes-1; per-episode success, steps, events."""
    task_info(task)
    env = make(task, **make_kw)
    rows = []
    t0 = time.perf_counter()
    steps_total = 0
    try:
        for k in range(episodes):
            env.set_seed(seed + k)
            env.reset()
            ex = make_expert(task, env)
            res = run_episode(env, ex)
            steps_total += res["steps"]
            rows.append({"seed": seed + k, "success": res["success"], "steps": res["steps"],
                         "events": sorted({e.kind.value for e in env.chem.events})})
    finally:
        env.close()
    wall = time.perf_counter() - t0
    n_ok = sum(r["success"] for r in rows)
    return {"task": task, "episodes": episodes, "successes": n_ok,
            "success_rate": n_ok / episodes if episodes else 0.0,
            "mean_steps": steps_total / episodes if episodes else 0.0,
            "ms_per_step": 1000.0 * wall / max(steps_total, 1), "episodes_detail": rows}
