"""Record scripted-expert demonstrations (robomimic-style HDF5) for policy training, with
DART-style noise (Laskey et al. 2017): the executed action is the expert's plus Gaussian noise
on the motion dimensions, a_exec = clip(a* + N(0, sigma^2 I_6), -1, 1) (gripper untouched),
while the stored label is the expert's clean action a*. The closed-loop expert then labels the
perturbed states it drifts into with its corrections, so the policy learns to recover.

Layout: data/ (attrs: task, dart_sigma, seed, obs_spec JSON, containers JSON: the env's
        chem_state container order, which the object-centric `focus` features need)
        data/demo_<i>/obs/<key>          (T, ...) low-dim observation before each action
        data/demo_<i>/actions            (T, A) the expert's clean actions (the labels)
        data/demo_<i>/executed_actions   (T, A) what was executed (noisy under DART)
        data/demo_<i> attrs: seed, num_samples, success
Episode seeds: 100_000 + 1000 * seed + attempt (disjoint from the evaluation's 1000 s + e).
Only successful episodes are kept.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from policy.act.data import low_dim_keys
from policy.envs_adapter import make_env, make_expert
from policy.obs import ObsSpec

DEMO_SEED_BASE = 100_000
MAX_DART_SIGMA = 1.0


def demo_seed(seed: int, attempt: int) -> int:
    return DEMO_SEED_BASE + 1000 * seed + attempt


def dart_action(clean: np.ndarray, sigma: float, rng: np.random.Generator, motion_dims: int = 6) -> np.ndarray:
    """The executed action under DART noise: motion dims perturbed and clipped to [-1, 1]."""
    a = np.array(clean, dtype=np.float64)
    if sigma > 0:
        k = min(motion_dims, len(a))
        a[:k] = np.clip(a[:k] + rng.normal(0.0, sigma, k), -1.0, 1.0)
    return a


def record_with_expert(task: str, episodes: int, out: str | Path, seed: int = 0, max_tries: int | None = None,
                       progress: bool = True, dart_sigma: float = 0.0) -> dict[str, Any]:
    import h5py

    if not 0.0 <= dart_sigma <= MAX_DART_SIGMA:
        raise ValueError(f"dart_sigma must lie in [0, {MAX_DART_SIGMA}]")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tries = max_tries or 2 * episodes
    bar = None
    if progress:
        bar = tqdm(total=episodes, desc=f"record {task}", unit="demo", dynamic_ncols=True)
    kept, tried, lengths, steps = 0, 0, [], 0
    t0 = time.perf_counter()
    tmp = out.with_suffix(out.suffix + ".tmp")
    spec_json = None
    containers: list[str] | None = None
    with h5py.File(tmp, "w") as f:
        data = f.create_group("data")
        data.attrs["task"] = task
        data.attrs["dart_sigma"] = float(dart_sigma)
        data.attrs["seed"] = int(seed)
        while kept < episodes and tried < tries:
            ep_seed = demo_seed(seed, tried)
            tried += 1
            env = make_env(task, ep_seed)
            obs = env.reset()
            rng = np.random.default_rng(ep_seed + 7)
            expert = make_expert(task, env)
            expert.reset()
            keys = low_dim_keys(list(obs))
            if containers is None:
                containers = [str(n) for n in getattr(env, "container_objs", {})]
            if spec_json is None:
                try:
                    spec_json = json.dumps(ObsSpec.object_centric(obs).to_dict())
                except ValueError:
                    spec_json = ""
            rec_obs: dict[str, list[np.ndarray]] = {k: [] for k in keys}
            acts: list[np.ndarray] = []
            execd: list[np.ndarray] = []
            success = False
            for _ in range(int(getattr(env, "horizon", 200))):
                a = np.asarray(expert.act(), dtype=np.float64)
                x = dart_action(a, dart_sigma, rng)
                for k in keys:
                    rec_obs[k].append(np.asarray(obs[k], dtype=np.float32))
                acts.append(a.astype(np.float32))
                execd.append(x.astype(np.float32))
                obs, _r, done, _i = env.step(x)
                steps += 1
                success = bool(env._check_success())
                if success or done:
                    break
            if not success:
                continue
            g = data.create_group(f"demo_{kept}")
            for k in keys:
                g.create_dataset(f"obs/{k}", data=np.stack(rec_obs[k]))
            g.create_dataset("actions", data=np.stack(acts))
            g.create_dataset("executed_actions", data=np.stack(execd))
            g.attrs["seed"] = ep_seed
            g.attrs["num_samples"] = len(acts)
            g.attrs["success"] = True
            lengths.append(len(acts))
            kept += 1
            if bar is not None:
                bar.update(1)
        data.attrs["obs_spec"] = spec_json or ""
        data.attrs["containers"] = json.dumps(containers or [])
    if bar is not None:
        bar.close()
    if kept == 0:
        tmp.unlink(missing_ok=True)
        raise ValueError(f"the {task} expert succeeded in none of {tried} episodes; no demos recorded")
    tmp.replace(out)
    wall = time.perf_counter() - t0
    return {"task": task, "path": str(out), "demos": kept, "tried": tried, "dart_sigma": dart_sigma,
            "expert_success_rate": kept / tried, "mean_length": float(np.mean(lengths)),
            "env_steps": steps, "wall_s": round(wall, 1), "ms_per_step": round(1000 * wall / max(steps, 1), 2)}


def load_raw_hdf5(path: str | Path, max_bytes: int = 2 * 1024**3) -> tuple[list[tuple[dict[str, np.ndarray], np.ndarray]], dict[str, Any]]:
    """-> [(obs arrays per key (T, ...), clean actions (T, A))], file attrs. No pickle; size-limited."""
    import h5py

    p = Path(path)
    if not p.is_file():
        raise ValueError(f"no demonstration file at {p}")
    if p.stat().st_size > max_bytes:
        raise ValueError(f"{p} is over the {max_bytes}-byte limit")
    out = []
    with h5py.File(p, "r") as f:
        if "data" not in f:
            raise ValueError(f"{p}: no 'data' group (robomimic layout expected)")
        data = f["data"]
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in data.attrs.items()}
        for name in sorted(data.keys(), key=lambda s: (len(s), s)):
            g = data[name]
            if "actions" not in g or "obs" not in g:
                continue
            acts = np.asarray(g["actions"], dtype=np.float32)
            obs = {k: np.asarray(g["obs"][k]) for k in g["obs"].keys()
                   if not any(t in k for t in ("image", "depth", "segmentation"))}
            bad = [k for k, v in obs.items() if len(v) != len(acts)]
            if bad:
                raise ValueError(f"{p}: {name} obs {bad} lengths differ from its actions")
            out.append((obs, acts))
    if not out:
        raise ValueError(f"{p}: no episodes with obs/ and actions")
    return out, attrs
