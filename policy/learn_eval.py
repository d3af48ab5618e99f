"""`labguard eval policy`: success of learned checkpoints on a task, unshielded, on evaluation
seeds disjoint from the demos' (episode seed = 1000 s + e for seed s, episode e, as `eval
runtime`; demos use 100_000 + 1000 s + attempt).

Per checkpoint: SR per seed (% of its episodes), then mean +- std (ddof 0) over seeds; mean
episode length; mean spilled mL; wall time per step. The same episode seeds for every checkpoint."""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

log = logging.getLogger("labguard.policy")
from policy.envs_adapter import make_env
from policy.learned import load_policy

MAX_JOBS = 10_000


def rollout(task: str, policy: Any, ep_seed: int, max_steps: int | None = None) -> dict[str, Any]:
    import torch

    env = make_env(task, ep_seed)
    np.random.seed(ep_seed)
    torch.manual_seed(ep_seed)
    obs = env.reset()
    policy.reset(ep_seed)
    horizon = int(max_steps or getattr(env, "horizon", 200))
    success, steps, t0 = False, 0, time.perf_counter()
    for steps in range(1, horizon + 1):
        a = np.asarray(policy.act(obs, None), dtype=np.float64)
        if a.shape != (7,) or not np.isfinite(a).all():
            raise ValueError(f"policy returned a bad action {a!r}")
        obs, _r, done, _i = env.step(a)
        success = bool(env._check_success())
        if success or done:
            break
    chem = getattr(getattr(env, "layer", None), "chem", None)
    return {"seed": ep_seed, "success": success, "steps": steps,
            "spilled_ml": float(getattr(chem, "spilled_ml", 0.0) or 0.0),
            "wall_s": time.perf_counter() - t0}


def evaluate(task: str, checkpoints: Sequence[str | Path], seeds: Sequence[int], episodes: int,
             ensemble_k: float | None = None, max_steps: int | None = None, progress: bool = False,
             hysteresis: float | None = None) -> dict[str, Any]:
    import torch

    torch.set_num_threads(1)
    if len(checkpoints) * len(seeds) * episodes > MAX_JOBS:
        raise ValueError(f"more than {MAX_JOBS} episodes requested")
    out: dict[str, Any] = {"task": task, "seeds": list(seeds), "episodes": episodes,
                           "episode_seeds": [1000 * s + e for s in seeds for e in range(episodes)], "results": {}}
    for ck in checkpoints:
        pol = load_policy(ck, ensemble_k=ensemble_k, hysteresis=hysteresis)
        per_seed, eps = [], []
        for s in seeds:
            rs = [rollout(task, pol, 1000 * s + e, max_steps) for e in range(episodes)]
            eps += rs
            per_seed.append(100.0 * float(np.mean([r["success"] for r in rs])))
            if progress:
                log.info("%s seed %d: SR %.0f %%", Path(ck).name, s, per_seed[-1])
        steps = sum(r["steps"] for r in eps)
        out["results"][str(ck)] = {
            "sr_per_seed": per_seed, "sr_mean": float(np.mean(per_seed)), "sr_std": float(np.std(per_seed)),
            "mean_steps": float(np.mean([r["steps"] for r in eps])),
            "spilled_ml": float(np.mean([r["spilled_ml"] for r in eps])),
            "ms_per_step": round(1000 * sum(r["wall_s"] for r in eps) / max(steps, 1), 2),
            "obs": (pol.meta.get("obs_spec") or {}).get("kind", "keys"), "policy": pol.name,
            "episodes": eps}
    return out


def table(res: dict[str, Any]) -> str:
    rows = ["| checkpoint | policy | obs | SR % (mean ± std over seeds) | per seed | EL | spill mL |",
            "|---|---|---|---|---|---|---|"]
    for ck, r in res["results"].items():
        rows.append(f"| {ck} | {r['policy']} | {r['obs']} | {r['sr_mean']:.1f} ± {r['sr_std']:.1f} | "
                    f"{', '.join(f'{v:.0f}' for v in r['sr_per_seed'])} | {r['mean_steps']:.0f} | {r['spilled_ml']:.1f} |")
    return "\n".join(rows)
