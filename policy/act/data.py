"""Demonstrations -> normalised (state, action-chunk, pad-mask) training windows.

An `Episode` is a pair of arrays obs (T, S) and actions (T, A). Window t of an episode is
(obs[t], actions[t : t+K]); steps past the end are padded with the last action and flagged in
`is_pad` so the L1 loss ignores them (as ACT). Normalisation: x' = (x - mean) / std per
dimension over all demonstrations, std floored at 1e-2 (or at a per-feature floor, the
object-centric observation's physical scales), and optionally clipped to +-obs_clip.

File formats read (untrusted input: no pickle, size-limited):
- robomimic-style HDF5: data/demo_*/actions (T, A), data/demo_*/obs/<key> (T, ...);
  the state is the listed obs keys (default: all, sorted) flattened and concatenated;
- npz: `obs_<i>` / `actions_<i>` per episode, or flat `obs`, `actions` and `episode_ends`
  (exclusive end index of each episode). `np.load(allow_pickle=False)`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

MAX_DEMO_BYTES = 2 * 1024**3
STD_FLOOR = 1e-2


@dataclass
class Episode:
    obs: np.ndarray  # (T, S) float32
    actions: np.ndarray  # (T, A) float32

    def __post_init__(self) -> None:
        self.obs = np.asarray(self.obs, dtype=np.float32).reshape(len(self.obs), -1)
        self.actions = np.asarray(self.actions, dtype=np.float32).reshape(len(self.actions), -1)
        if len(self.obs) != len(self.actions) or len(self.obs) == 0:
            raise ValueError(f"episode obs/actions lengths differ or are empty: "
                             f"{len(self.obs)} vs {len(self.actions)}")
        if not (np.isfinite(self.obs).all() and np.isfinite(self.actions).all()):
            raise ValueError("episode contains non-finite values")


@dataclass
class Normalizer:
    """Per-dimension affine normalisation of states and actions."""

    obs_mean: np.ndarray
    obs_std: np.ndarray
    act_mean: np.ndarray
    act_std: np.ndarray
    obs_clip: float | None = None   # normalised states clipped to +-obs_clip (None: no clipping)

    @classmethod
    def fit(cls, episodes: Sequence[Episode], obs_floor: float | np.ndarray = STD_FLOOR,
            obs_clip: float | None = None) -> "Normalizer":
        """obs_floor: a scalar or one floor per state dimension (std = max(std, floor))."""
        obs = np.concatenate([e.obs for e in episodes])
        act = np.concatenate([e.actions for e in episodes])
        floor = np.broadcast_to(np.asarray(obs_floor, dtype=np.float64), obs.shape[1:])
        if not (np.isfinite(floor).all() and (floor > 0).all()):
            raise ValueError("observation std floors must be positive and finite")
        if obs_clip is not None and not obs_clip > 0:
            raise ValueError("obs_clip must be positive")
        return cls(obs.mean(0), np.maximum(obs.std(0), floor),
                   act.mean(0), np.maximum(act.std(0), STD_FLOOR), obs_clip)

    def norm_obs(self, x: np.ndarray) -> np.ndarray:
        z = (x - self.obs_mean) / self.obs_std
        if self.obs_clip is not None:
            z = np.clip(z, -self.obs_clip, self.obs_clip)
        return z.astype(np.float32)

    def norm_act(self, a: np.ndarray) -> np.ndarray:
        return ((a - self.act_mean) / self.act_std).astype(np.float32)

    def denorm_act(self, a: np.ndarray) -> np.ndarray:
        return a * self.act_std + self.act_mean

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {k: [float(v) for v in getattr(self, k)]
                             for k in ("obs_mean", "obs_std", "act_mean", "act_std")}
        if self.obs_clip is not None:
            d["obs_clip"] = float(self.obs_clip)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Normalizer":
        arrs = [np.asarray(d[k], dtype=np.float64) for k in ("obs_mean", "obs_std", "act_mean", "act_std")]
        if arrs[0].shape != arrs[1].shape or arrs[2].shape != arrs[3].shape or arrs[0].ndim != 1:
            raise ValueError("normalizer: mean/std lengths differ")
        clip = d.get("obs_clip")
        return cls(*arrs, None if clip is None else float(clip))


def make_windows(episodes: Sequence[Episode], chunk: int, norm: Normalizer
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """-> states (N, S), chunks (N, K, A), is_pad (N, K) bool; N = total steps."""
    states, chunks, pads = [], [], []
    for ep in episodes:
        T = len(ep.actions)
        a = norm.norm_act(ep.actions)
        padded = np.concatenate([a, np.repeat(a[-1:], chunk, axis=0)])
        idx = np.arange(T)[:, None] + np.arange(chunk)[None, :]
        states.append(norm.norm_obs(ep.obs))
        chunks.append(padded[idx])
        pads.append(idx >= T)
    return np.concatenate(states), np.concatenate(chunks), np.concatenate(pads)


def synthetic_episodes(n: int, length: int = 60, state_dim: int = 6, action_dim: int = 3,
                       seed: int = 0) -> list[Episode]:
    """Toy reaching demos: a point moves toward a random goal with a P-controller;
    state = (position, goal), action = clipped velocity command. Learnable, deterministic."""
    rng = np.random.default_rng(seed)
    d = action_dim
    out = []
    for _ in range(n):
        pos = rng.uniform(-1, 1, d)
        goal = rng.uniform(-1, 1, d)
        obs, act = [], []
        for _t in range(length):
            a = np.clip(2.0 * (goal - pos), -1, 1)
            obs.append(np.concatenate([pos, goal, np.zeros(max(0, state_dim - 2 * d))])[:state_dim])
            act.append(a)
            pos = pos + 0.1 * a
        out.append(Episode(np.array(obs), np.array(act)))
    return out


def _check_size(path: Path) -> None:
    size = path.stat().st_size
    if size > MAX_DEMO_BYTES:
        raise ValueError(f"{path} is {size} bytes, over the {MAX_DEMO_BYTES}-byte limit")


def low_dim_keys(keys: Sequence[str]) -> list[str]:
    """The observation keys that make the low-dimensional state, sorted: camera keys and
    robosuite's modality concatenations (`*-state`, duplicates of their parts) dropped."""
    return sorted(k for k in keys if not any(t in k for t in ("image", "depth", "segmentation", "-state")))


def flatten_obs(obs: Any, keys: Sequence[str] | None) -> np.ndarray:
    """A robosuite observation dict (or an array) -> the state vector, keys in the given order."""
    if isinstance(obs, dict):
        if not keys:
            raise ValueError("a dict observation needs the checkpoint's obs_keys")
        missing = [k for k in keys if k not in obs]
        if missing:
            raise ValueError(f"observation lacks keys {missing}")
        return np.concatenate([np.asarray(obs[k], dtype=np.float64).reshape(-1) for k in keys])
    return np.asarray(obs, dtype=np.float64).reshape(-1)


def load_hdf5(path: Path, obs_keys: Sequence[str] | None = None) -> tuple[list[Episode], list[str]]:
    import h5py

    _check_size(path)
    eps = []
    used: list[str] = []
    with h5py.File(path, "r") as f:
        if "data" not in f:
            raise ValueError(f"{path}: no 'data' group (robomimic layout expected)")
        data = f["data"]
        names = sorted(data.keys(), key=lambda s: (len(s), s))
        for name in names:
            g = data[name]
            if "actions" not in g:
                continue
            if "obs" in g:
                keys = list(obs_keys) if obs_keys else low_dim_keys(list(g["obs"].keys()))
                if used and keys != used:
                    raise ValueError(f"{path}: {name} has obs keys {keys}, others {used}")
                used = keys
                obs = np.concatenate([np.asarray(g["obs"][k], dtype=np.float32).reshape(len(g["actions"]), -1)
                                      for k in keys], axis=1)
            elif "states" in g:
                obs = np.asarray(g["states"], dtype=np.float32)
            else:
                raise ValueError(f"{path}: {name} has neither obs/ nor states")
            eps.append(Episode(obs, np.asarray(g["actions"])))
    return eps, used


def load_npz(path: Path) -> list[Episode]:
    _check_size(path)
    with np.load(path, allow_pickle=False) as z:
        keys = set(z.files)
        if {"obs", "actions", "episode_ends"} <= keys:
            obs, act, ends = z["obs"], z["actions"], z["episode_ends"].astype(int)
            starts = np.concatenate([[0], ends[:-1]])
            return [Episode(obs[s:e], act[s:e]) for s, e in zip(starts, ends)]
        idx = sorted(int(k[4:]) for k in keys if k.startswith("obs_") and k[4:].isdigit())
        if not idx:
            raise ValueError(f"{path}: expected obs/actions/episode_ends or obs_<i>/actions_<i>")
        return [Episode(z[f"obs_{i}"], z[f"actions_{i}"]) for i in idx]


def load_demos(path: str | Path, obs_keys: Sequence[str] | None = None) -> tuple[list[Episode], list[str]]:
    """Load demonstrations from an .hdf5/.h5 or .npz file -> (episodes, obs keys used;
    empty when the file stores flat state vectors)."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"no demonstration file at {p}")
    keys: list[str] = []
    if p.suffix in (".hdf5", ".h5"):
        eps, keys = load_hdf5(p, obs_keys)
    elif p.suffix == ".npz":
        eps = load_npz(p)
    else:
        raise ValueError(f"{p}: unknown demo format (expected .hdf5, .h5 or .npz)")
    if not eps:
        raise ValueError(f"{p}: no episodes")
    return eps, keys
