"""Recording scripted-expert demonstrations in a robomimic-like layout.

HDF5 (`.hdf5`/`.h5`):  data/ (attrs: total, env_args JSON, task)
                        data/demo_i/ (attrs: num_samples, seed, success)
                        data/demo_i/obs/<key>   (T, ...) observation before each action
                        data/demo_i/actions     (T, 7)
                        data/demo_i/rewards     (T,)
                        data/demo_i/dones       (T,)  1 at the last step
                        data/demo_i/chem_events (T,)  number of hazard events at each step
NPZ (`.npz`): the same arrays flattened as `demo_i/obs/<key>`, `demo_i/actions`, ... plus
`meta` (a JSON string). Keys: robot0_* proprioception, object poses, `chem_state`, task
observables, and `agentview_image` with `--camera`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from robosuite_envs.catalog import make, make_expert

SKIP_KEYS = ("robot0_proprio-state", "object-state", "chemistry-state")


def _episode(env: Any, expert: Any) -> dict[str, Any]:
    obs = env._get_observations(force_update=True)
    expert.reset()
    rec: dict[str, list] = {"actions": [], "rewards": [], "dones": [], "chem_events": []}
    obs_rec: dict[str, list] = {k: [] for k in obs if k not in SKIP_KEYS}
    success = False
    for _ in range(env.horizon):
        for k in obs_rec:
            obs_rec[k].append(np.array(obs[k]))
        a = expert.act()
        obs, r, done, _ = env.step(a)
        success = bool(env._check_success())
        rec["actions"].append(a)
        rec["rewards"].append(r)
        rec["dones"].append(float(success or done))
        rec["chem_events"].append(len(env.step_events))
        if success or done:
            break
    out: dict[str, Any] = {k: np.asarray(v, dtype=np.float32 if k != "chem_events" else np.int32)
                           for k, v in rec.items()}
    out["obs"] = {k: np.asarray(v) for k, v in obs_rec.items()}
    out["success"] = success
    return out


def record(task: str, episodes: int, out: str | Path, seed: int = 0, camera: bool = False,
           only_success: bool = True, max_attempts: int | None = None) -> dict[str, Any]:
    out = Path(out)
    if out.suffix not in (".hdf5", ".h5", ".npz"):
        raise ValueError(f"--out must end in .hdf5, .h5 or .npz, not {out.suffix!r}")
    kw: dict[str, Any] = {}
    if camera:
        kw = {"use_camera_obs": True, "has_offscreen_renderer": True, "camera_names": "agentview",
              "camera_heights": 84, "camera_widths": 84}
    env = make(task, **kw)
    demos: list[dict[str, Any]] = []
    attempts = 0
    limit = max_attempts or 2 * episodes
    s = seed
    try:
        while len(demos) < episodes and attempts < limit:
            env.set_seed(s)
            env.reset()
            ep = _episode(env, make_expert(task, env))
            ep["seed"] = s
            attempts += 1
            s += 1
            if ep["success"] or not only_success:
                demos.append(ep)
    finally:
        env.close()
    meta = {"task": task, "robot": "Panda", "controller": "OSC_POSE", "control_freq": 20,
            "env_args": {"env_name": task, "type": "robosuite_envs", "env_kwargs": {"robots": "Panda", **kw}}}
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix == ".npz":
        _write_npz(out, demos, meta)
    else:
        _write_hdf5(out, demos, meta, task)
    return {"task": task, "out": str(out), "demos": len(demos), "attempts": attempts,
            "samples": int(sum(len(ep["actions"]) for ep in demos)),
            "successes": int(sum(ep["success"] for ep in demos))}


def _write_npz(out: Path, demos: list[dict[str, Any]], meta: dict[str, Any]) -> None:
    arrays: dict[str, Any] = {"meta": np.array(json.dumps(meta))}
    for i, ep in enumerate(demos):
        for k in ("actions", "rewards", "dones", "chem_events"):
            arrays[f"demo_{i}/{k}"] = ep[k]
        for k, v in ep["obs"].items():
            arrays[f"demo_{i}/obs/{k}"] = v
        arrays[f"demo_{i}/success"] = np.array(ep["success"])
    np.savez_compressed(out, **arrays)


def _write_hdf5(out: Path, demos: list[dict[str, Any]], meta: dict[str, Any], task: str) -> None:
    """robomimic's layout: data/demo_i/{actions, rewards, dones, chem_events, obs/*}."""
    import h5py  # lazy: optional dependency, only for the HDF5 format

    with h5py.File(out, "w") as f:
        g = f.create_group("data")
        g.attrs["total"] = int(sum(len(ep["actions"]) for ep in demos))
        g.attrs["env_args"] = json.dumps(meta["env_args"])
        g.attrs["task"] = task
        for i, ep in enumerate(demos):
            d = g.create_group(f"demo_{i}")
            d.attrs["num_samples"] = len(ep["actions"])
            d.attrs["seed"] = int(ep["seed"])
            d.attrs["success"] = bool(ep["success"])
            for k in ("actions", "rewards", "dones", "chem_events"):
                d.create_dataset(k, data=ep[k])
            o = d.create_group("obs")
            for k, v in ep["obs"].items():
                o.create_dataset(k, data=v, compression="gzip" if v.ndim >= 3 else None)


def load_npz(path: str | Path) -> dict[str, Any]:
    """Read an `.npz` demo file back into {demo_i: {obs: {...}, actions, ...}}, meta."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        demos: dict[str, dict[str, Any]] = {}
        for key in z.files:
            if key == "meta":
                continue
            parts = key.split("/")
            d = demos.setdefault(parts[0], {"obs": {}})
            if parts[1] == "obs":
                d["obs"][parts[2]] = z[key]
            else:
                d[parts[1]] = z[key]
    return {"meta": meta, "demos": demos}
