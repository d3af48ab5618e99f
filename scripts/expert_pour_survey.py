"""Survey a pouring task's scripted expert, unshielded, over many episode seeds.

    python scripts/expert_pour_survey.py PourLiquid --seeds 0-9 --episodes 10 [--jsonl F]

Per episode (seed 1000 s + e, as `labguard eval runtime`): success, steps, spilled mL, and
`worst`: the largest horizontal distance of the stream's spout from the receiver's mouth
centre over the steps that poured, in receiver mouth radii (> 1: that portion missed it).
Prints one JSON line per episode, then the totals.
"""

from __future__ import annotations

import argparse
import json
import statistics
from typing import Any

import numpy as np

from robosuite_envs.catalog import make, make_expert


def _seeds(spec: str) -> list[int]:
    if "-" in spec:
        lo, hi = (int(x) for x in spec.split("-", 1))
        return list(range(lo, hi + 1))
    return [int(x) for x in spec.split(",")]


def survey_episode(env: Any, task: str, ep_seed: int) -> dict[str, Any]:
    env.set_seed(ep_seed)
    env.reset()
    ex = make_expert(task, env)
    ex.reset()
    dest = getattr(env, "DEST", None) or getattr(env, "WASTE", None)
    layer, worst, ok, t = env.layer, 0.0, False, 0
    radius = layer.containers[dest].geom.mouth_radius_m
    for t in range(1, env.horizon + 1):
        env.step(ex.act())
        mouth = env.site_pos(env.lab_objects[dest].naming_prefix + "mouth")
        for p in layer.last_pours:
            if p.volume_ml > 0.01 and p.spout is not None:
                worst = max(worst, float(np.hypot(*(p.spout[:2] - mouth[:2]))) / radius)
        ok = bool(env._check_success())
        if ok:
            break
    return {"seed": ep_seed // 1000, "episode": ep_seed % 1000, "success": ok, "steps": t,
            "spilled_ml": round(float(env.chem.spilled_ml), 3), "worst": round(worst, 3)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("task")
    ap.add_argument("--seeds", default="0-9", help="'0-9' or '0,3,5'")
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--jsonl", help="also write the per-episode lines here")
    a = ap.parse_args()
    env = make(a.task)
    rows = []
    try:
        for s in _seeds(a.seeds):
            for e in range(a.episodes):
                r = survey_episode(env, a.task, 1000 * s + e)
                rows.append(r)
                print(json.dumps(r), flush=True)
    finally:
        env.close()
    if a.jsonl:
        with open(a.jsonl, "w") as f:
            f.writelines(json.dumps(r) + "\n" for r in rows)
    print(json.dumps({"episodes": len(rows), "successes": sum(r["success"] for r in rows),
                      "spilled_over_0.5_ml": sum(r["spilled_ml"] > 0.5 for r in rows),
                      "max_spilled_ml": max(r["spilled_ml"] for r in rows),
                      "worst_median": statistics.median(r["worst"] for r in rows),
                      "worst_max": max(r["worst"] for r in rows)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
