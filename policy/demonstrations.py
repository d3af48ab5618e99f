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
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from tqdm import tqdm

from policy.act.data import low_dim_keys
from policy.dart_noise import DriftNoise, NoiseProcess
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


@dataclass
class _Rollout:
    obs: dict[str, list[np.ndarray]]
    actions: list[np.ndarray]
    executed: list[np.ndarray]
    success: bool


def _rollout(env: Any, expert: Any, obs: dict[str, Any], keys: list[str], noise: NoiseProcess) -> _Rollout:
    """One expert episode under `noise`: the obs before each step, clean labels, executed actions."""
    r = _Rollout({k: [] for k in keys}, [], [], False)
    for _ in range(int(getattr(env, "horizon", 200))):
        a = np.asarray(expert.act(), dtype=np.float64)
        x = noise.step(a)
        for k in keys:
            r.obs[k].append(np.asarray(obs[k], dtype=np.float32))
        r.actions.append(a.astype(np.float32))
        r.executed.append(x.astype(np.float32))
        obs, _r, done, _i = env.step(x)
        r.success = bool(env._check_success())
        if r.success or done:
            break
    return r


def _write_demo(data: Any, i: int, r: _Rollout, ep_seed: int) -> None:
    g = data.create_group(f"demo_{i}")
    for k, v in r.obs.items():
        g.create_dataset(f"obs/{k}", data=np.stack(v))
    g.create_dataset("actions", data=np.stack(r.actions))
    g.create_dataset("executed_actions", data=np.stack(r.executed))
    g.attrs["seed"] = ep_seed
    g.attrs["num_samples"] = len(r.actions)
    g.attrs["success"] = True


def _spec_json(obs: dict[str, Any]) -> str:
    try:
        return json.dumps(ObsSpec.object_centric(obs).to_dict())
    except ValueError:
        return ""


def record_with_expert(task: str, episodes: int, out: str | Path, seed: int = 0, max_tries: int | None = None,
                       progress: bool = True, dart_sigma: float = 0.0,
                       noise: DriftNoise | None = None, max_wall_s: float | None = None) -> dict[str, Any]:
    """Record `episodes` successful expert demos into `out` (HDF5, layout above). The executed
    action carries DART noise: white `dart_sigma`, or the structured `noise` (policy.dart_noise;
    it overrides `dart_sigma`); the stored labels are always the expert's clean actions.
    `max_wall_s`: start no new episode after this many seconds; the file then holds fewer demos
    than asked, and the result says so (`demos`, `stopped_on_time`)."""
    import h5py  # lazy: optional heavy dependency (h5py)

    if not 0.0 <= dart_sigma <= MAX_DART_SIGMA:
        raise ValueError(f"dart_sigma must lie in [0, {MAX_DART_SIGMA}]")
    nz = noise if noise is not None else DriftNoise(sigma=dart_sigma)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tries = max_tries or 2 * episodes
    bar = tqdm(total=episodes, desc=f"record {task}", unit="demo", dynamic_ncols=True) if progress else None
    kept, tried, lengths, steps = 0, 0, [], 0
    t0 = time.perf_counter()
    tmp = out.with_suffix(out.suffix + ".tmp")
    spec_json: str | None = None
    containers: list[str] | None = None
    stopped_on_time = False
    with h5py.File(tmp, "w") as f:
        data = f.create_group("data")
        data.attrs["task"] = task
        for k, v in nz.to_attrs().items():
            data.attrs[k] = v
        data.attrs["seed"] = int(seed)
        while kept < episodes and tried < tries:
            if max_wall_s is not None and time.perf_counter() - t0 > max_wall_s:
                stopped_on_time = True
                break
            ep_seed = demo_seed(seed, tried)
            tried += 1
            env = make_env(task, ep_seed)
            obs = env.reset()
            expert = make_expert(task, env)
            expert.reset()
            if containers is None:
                containers = [str(n) for n in getattr(env, "container_objs", {})]
            if spec_json is None:
                spec_json = _spec_json(obs)
            r = _rollout(env, expert, obs, low_dim_keys(list(obs)), NoiseProcess(nz, np.random.default_rng(ep_seed + 7)))
            steps += len(r.actions)
            if not r.success:
                continue
            _write_demo(data, kept, r, ep_seed)
            lengths.append(len(r.actions))
            kept += 1
            if bar is not None:
                bar.update(1)
        data.attrs["obs_spec"] = spec_json or ""
        data.attrs["containers"] = json.dumps(containers or [])
    if bar is not None:
        bar.close()
    if kept == 0:
        tmp.unlink(missing_ok=True)
        if stopped_on_time:
            raise ValueError(f"no {task} demo was recorded within max_wall_s = {max_wall_s} s")
        raise ValueError(f"the {task} expert succeeded in none of {tried} episodes; no demos recorded")
    tmp.replace(out)
    wall = time.perf_counter() - t0
    return {"task": task, "path": str(out), "demos": kept, "tried": tried, "dart_sigma": nz.sigma,
            "noise": nz.to_attrs(), "requested": episodes, "stopped_on_time": stopped_on_time,
            "expert_success_rate": kept / tried, "mean_length": float(np.mean(lengths)),
            "env_steps": steps, "wall_s": round(wall, 1), "ms_per_step": round(1000 * wall / max(steps, 1), 2)}


FILE_ATTRS_MUST_AGREE = ("task", "obs_spec", "containers", "dart_sigma", "dart_pos_sigma", "dart_rot_sigma",
                         "dart_burst_p", "dart_burst_min", "dart_burst_max")


def merge_demo_files(inputs: Sequence[str | Path], out: str | Path) -> dict[str, Any]:
    """Concatenate demo files of one task recorded with different `seed`s (e.g. in parallel
    processes) into `out`, demos renumbered in input order. Refuses files that disagree on the
    task, observation spec, container order or noise, or that share an episode seed."""
    import h5py  # lazy: optional heavy dependency (h5py)

    if len(inputs) < 1:
        raise ValueError("merge_demo_files needs at least one input file")
    out = Path(out)
    tmp = out.with_suffix(out.suffix + ".tmp")
    ref: dict[str, Any] | None = None
    seeds: set[int] = set()
    n = 0
    with h5py.File(tmp, "w") as fo:
        data = fo.create_group("data")
        for path in inputs:
            with h5py.File(path, "r") as fi:
                attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in fi["data"].attrs.items()}
                if ref is None:
                    ref = attrs
                    for k, v in attrs.items():
                        data.attrs[k] = v
                bad = [k for k in FILE_ATTRS_MUST_AGREE if attrs.get(k) != ref.get(k)]
                if bad:
                    tmp.unlink(missing_ok=True)
                    raise ValueError(f"{path}: its {bad} differ from {inputs[0]}'s; not merged")
                for name in sorted(fi["data"].keys(), key=lambda s: (len(s), s)):
                    s = int(fi["data"][name].attrs["seed"])
                    if s in seeds:
                        tmp.unlink(missing_ok=True)
                        raise ValueError(f"{path}: episode seed {s} appears twice; record with distinct --seed")
                    seeds.add(s)
                    fi.copy(fi["data"][name], data, name=f"demo_{n}")
                    n += 1
        data.attrs["seed"] = -1  # several recording seeds: see each demo's attrs
    tmp.replace(out)
    return {"path": str(out), "demos": n, "inputs": [str(p) for p in inputs]}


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
