"""`labguard train act|bc` behind the CLI: one command per task from scripted demos to a
checkpoint with its loss history.

    demos   --demos FILE, else runs/demos/<task>_n<N>_dart<sigma>_s<seed>.hdf5, recorded there
            first with the task's scripted expert (`policy.demonstrations`, DART noise `--dart`)
    obs     `object` (object-centric features, per-feature std floors, clipping), `motion`
            (object + history features), `focus` (object + the liquid-weighted container's
            features; needs demos that name the env's containers) or `keys` (the original:
            every low-dim key, std floored at 1e-2, no clipping)
    split   the last `val_fraction` of the episodes are held out (their L1 is logged)
    train   ACT (`policy.act.train`) or BC-MLP (`policy.bc.train`); `--epochs E` sets
            steps = ceil(E * windows / batch)
    write   <out>.pt, <out>.history.json (loss history + summary), <out>.history.png

The checkpoint's meta records the observation spec (`obs_spec`) and the gripper output
(`action`), so every checkpoint, old or new, is evaluated with the observation it was trained
on. The committed checkpoints (policy/checkpoints/) are never overwritten without `force`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Literal, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from policy.paths import CHECKPOINT_DIR

from policy.act.config import ACTConfig
from policy.act.data import STD_FLOOR, Episode, Normalizer, load_demos, low_dim_keys, synthetic_episodes
from policy.dart_noise import DriftNoise, noise_from_attrs
from policy.demonstrations import load_raw_hdf5, record_with_expert
from policy.envs_adapter import Unavailable
from policy.obs import CLIP, OBJECT, ObsSpec
DEMO_DIR = Path("runs") / "demos"
OBJECT_KINDS = ("object", "motion", "focus")
RUN_DIR = Path("runs") / "checkpoints"
GRIPPER_DIM = 6  # OSC_POSE: dx dy dz droll dpitch dyaw gripper


class TrainRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")

    task: str = Field(min_length=1, max_length=100, pattern=r"^[A-Za-z0-9_\-]+$")
    algo: Literal["act", "bc"] = "act"
    demos: Path | None = None
    record_episodes: int = Field(50, gt=0, le=5000)
    dart_sigma: float = Field(0.0, ge=0.0, le=1.0)
    # structured DART (policy.dart_noise): bursts of a held offset on the executed motion
    dart_burst_p: float = Field(0.0, ge=0.0, le=1.0)
    dart_pos_sigma: float = Field(0.0, ge=0.0, le=1.0)
    dart_rot_sigma: float = Field(0.0, ge=0.0, le=1.0)
    # motion: object + history features; focus: object + the liquid-weighted container (policy/obs.py)
    obs: Literal["object", "motion", "focus", "keys"] = "object"
    steps: int = Field(2000, gt=0, le=1_000_000)
    epochs: float | None = Field(None, gt=0.0, le=100_000.0)
    batch_size: int = Field(64, gt=0, le=4096)
    chunk_size: int = Field(20, gt=0, le=200)
    hidden_dim: int = Field(128, gt=0, le=1024)
    ff_dim: int = Field(256, gt=0, le=8192)
    enc_layers: int = Field(2, gt=0, le=8)
    kl_weight: float = Field(10.0, ge=0.0, le=1e4, allow_inf_nan=False)
    lr: float = Field(1e-4, gt=0.0, le=1.0)
    bc_hidden: tuple[int, ...] = Field((256, 256), min_length=1, max_length=8)
    gripper: Literal["binary", "regress"] = "binary"
    hysteresis: float = Field(0.5, ge=0.0, lt=1.0)
    ensemble_k: float = Field(0.01, ge=0.0, le=10.0)
    val_fraction: float = Field(0.1, ge=0.0, lt=0.5)
    seed: int = Field(0, ge=0, le=2**32 - 1)
    out: Path | None = None
    # ACT only: warm-start from this checkpoint (its weights, normaliser, observation spec and
    # model sizes; the schedule fields above still apply)
    init: Path | None = None
    force: bool = False
    threads: int | None = Field(1, gt=0, le=64)
    device: str = Field("cpu", pattern=r"^(cpu|cuda(:[0-9]{1,2})?)$")
    progress: bool = True
    synthetic: bool = False   # train on the toy reaching demos (no envs needed)


def output_path(req: TrainRequest) -> Path:
    """--out FILE.pt, or --out DIR (-> DIR/<algo>_<task>.pt), or runs/checkpoints/<algo>_<task>.pt.
    Refuses to overwrite a committed checkpoint unless `force`."""
    name = f"{req.algo}_{req.task}.pt"
    out = req.out if req.out is not None else RUN_DIR / name
    if out.suffix != ".pt":
        out = out / name
    committed = CHECKPOINT_DIR.resolve()
    if out.exists() and not req.force and committed in out.resolve().parents:
        raise ValueError(f"{out} is a committed checkpoint; pass --force to overwrite it")
    return out


def demo_file(task: str, n: int, dart: float, seed: int, noise: DriftNoise | None = None) -> Path:
    """runs/demos/<task>_n<N>_dart<sigma>[_burst<p>_pos<s>_rot<s>]_s<seed>.hdf5"""
    burst = (f"_burst{noise.burst_p:g}_pos{noise.pos_sigma:g}_rot{noise.rot_sigma:g}"
             if noise is not None and noise.bursts else "")
    return DEMO_DIR / f"{task}_n{n}_dart{dart:g}{burst}_s{seed}.hdf5"


def request_noise(req: TrainRequest) -> DriftNoise:
    return DriftNoise(req.dart_sigma, req.dart_pos_sigma, req.dart_rot_sigma, req.dart_burst_p)


def find_demos(task: str, n: int = 50, dart: float = 0.0, seed: int = 0, noise: DriftNoise | None = None) -> Path | None:
    p = demo_file(task, n, dart, seed, noise)
    return p if p.is_file() else None


def record_demos(task: str, episodes: int, seed: int, progress: bool = True, dart: float = 0.0,
                 noise: DriftNoise | None = None) -> Path:
    """Record scripted-expert demos (policy.demonstrations) into `demo_file(...)`."""
    out = demo_file(task, episodes, dart, seed, noise)
    noisy = dart > 0 or (noise is not None and noise.bursts)
    try:
        record_with_expert(task, episodes, out, seed=seed, progress=progress, dart_sigma=dart,
                           max_tries=(6 if noisy else 2) * episodes, noise=noise)
    except Unavailable as e:
        raise ValueError(f"no demonstrations for {task} and none can be recorded: {e}") from None
    return out


def load_episodes(path: Path, obs: str, spec: ObsSpec | None = None) -> tuple[list[Any], Any, dict[str, Any]]:
    """-> (episodes, ObsSpec or None, file attrs). HDF5 with obs/ groups: features by `spec`
    when given (a warm start keeps its checkpoint's), else by the requested observation; npz or
    flat `states`: the stored vectors (obs must be 'keys')."""
    if path.suffix in (".hdf5", ".h5"):
        try:
            raw, attrs = load_raw_hdf5(path)
        except ValueError:
            raw, attrs = [], {}
        if raw:
            first = raw[0][0]
            if spec is None:
                spec = (ObsSpec.object_centric(first, motion=obs == "motion", containers=_containers(path, attrs, obs))
                        if obs in OBJECT_KINDS else ObsSpec.from_keys(low_dim_keys(list(first))))
            return [Episode(spec.build_batch(o), a) for o, a in raw], spec, attrs
    if spec is not None:
        raise ValueError(f"{path}: a warm start needs HDF5 demos with per-key obs/ groups")
    if obs in OBJECT_KINDS:
        raise ValueError(f"{path}: the object-centric observation needs per-key obs/ groups (HDF5)")
    eps, keys = load_demos(path)
    return eps, (ObsSpec.from_keys(keys) if keys else None), {}


def _containers(path: Path, attrs: dict[str, Any], obs: str) -> list[str] | None:
    """The demos' container order for `--obs focus` (None for the other observations)."""
    if obs != "focus":
        return None
    raw = attrs.get("containers")
    names = json.loads(raw) if isinstance(raw, str) and raw else None
    if not isinstance(names, list) or not names:
        raise ValueError(f"{path}: --obs focus needs demos that name the env's containers "
                         "(data attrs 'containers'); record them again")
    return [str(n) for n in names]


def split(episodes: Sequence[Any], fraction: float) -> tuple[list[Any], list[Any]]:
    """The last ceil(fraction * n) episodes held out (none when fewer than 5 episodes)."""
    n = len(episodes)
    k = math.ceil(fraction * n) if n >= 5 and fraction > 0 else 0
    return list(episodes[:n - k]), list(episodes[n - k:])


def fit_normalizer(train: Sequence[Any], spec: Any) -> Any:
    if spec is not None and spec.kind == OBJECT:
        _names, floors = spec.feature_names_and_floors()
        return Normalizer.fit(train, obs_floor=floors, obs_clip=CLIP)
    return Normalizer.fit(train, obs_floor=STD_FLOOR)


def convergence(history: list[dict[str, float]], key: str) -> dict[str, Any]:
    """Relative change of `key` over the last 20 % of training (mean of the last tenth vs the
    tenth before the final fifth): < 5 % reads as converged."""
    vals = [h[key] for h in history if h.get(key) is not None]
    if len(vals) < 10:
        return {"key": key, "converged": None}
    m = max(1, len(vals) // 10)
    late, earlier = float(np.mean(vals[-m:])), float(np.mean(vals[-3 * m:-2 * m]))
    rel = (earlier - late) / max(abs(earlier), 1e-9)
    return {"key": key, "last": late, "rel_drop_last_20pct": round(rel, 4), "converged": bool(abs(rel) < 0.05)}


def write_history(out: Path, history: list[dict[str, float]], summary: dict[str, Any]) -> tuple[Path, Path]:
    """<out>.history.json and a PNG plot of the training (and held-out) loss."""
    jp = out.with_suffix(".history.json")
    jp.write_text(json.dumps({"summary": summary, "history": history}, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.6))
    ep = [h["epoch"] for h in history]
    ax.plot(ep, [h["l1"] for h in history], label="train L1")
    if any("val_l1" in h for h in history):
        ax.plot([h["epoch"] for h in history if "val_l1" in h], [h["val_l1"] for h in history if "val_l1" in h],
                label="held-out L1 (z = 0)" if summary.get("algo") == "act" else "held-out L1")
    if summary.get("algo") == "act":
        ax.plot(ep, [h["kl"] for h in history], label="KL", alpha=0.6)
    ax.set_yscale("log")
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss (normalised units)")
    ax.set_title(f"{summary.get('algo')} {summary.get('task')} ({summary.get('obs')} obs)")
    ax.legend()
    fig.tight_layout()
    pp = out.with_suffix(".history.png")
    fig.savefig(pp, dpi=100)
    plt.close(fig)
    return jp, pp


def _warm_start(req: TrainRequest) -> Any:
    """The checkpoint `req.init` (policy.act.checkpoint.LoadedACT), or None without one."""
    if req.init is None:
        return None
    if req.algo != "act" or req.synthetic:
        raise ValueError("--init warm-starts an ACT checkpoint from demos (not bc, not --synthetic)")
    from policy.act.checkpoint import load_checkpoint  # lazy: torch (policy.act.checkpoint)

    ck = load_checkpoint(req.init)
    if ObsSpec.from_meta(ck.meta) is None:
        raise ValueError(f"{req.init}: no observation spec in its meta; it cannot be warm-started from demos")
    return ck


def _train_act(req: TrainRequest, train: list[Any], val: list[Any], norm: Any, meta: dict[str, Any],
               dims: tuple[int, int, int, int], out: Path, warm: Any) -> tuple[Any, Any]:
    """ACT from scratch (sizes from `req`) or warm-started from `warm` (its sizes and weights;
    the schedule from `req`). -> (config, policy.act.train.TrainResult)."""
    from policy.act.train import train_act  # lazy: torch (policy.act.train); demos and normalizers need none

    S, A, batch, steps = dims
    schedule: dict[str, Any] = {"kl_weight": req.kl_weight, "lr": req.lr, "batch_size": batch, "steps": steps,
                "warmup_steps": min(100, steps // 10), "ensemble_k": req.ensemble_k}
    init = None
    if warm is not None:
        if (warm.cfg.state_dim, warm.cfg.action_dim) != (S, A):
            raise ValueError(f"{req.init}: state/action dims {warm.cfg.state_dim}/{warm.cfg.action_dim} "
                             f"differ from the demos' {S}/{A}")
        sizes = {"chunk_size": req.chunk_size, "hidden_dim": req.hidden_dim, "ff_dim": req.ff_dim,
                 "enc_layers": req.enc_layers}
        off = {k: (v, getattr(warm.cfg, k)) for k, v in sizes.items() if getattr(warm.cfg, k) != v}
        if off:
            raise ValueError(f"{req.init}: the checkpoint's sizes differ from the options (given, checkpoint): {off}")
        cfg = ACTConfig.model_validate({**warm.cfg.model_dump(), **schedule})
        init = warm.model.state_dict()
        meta["init_from"] = str(req.init)
        if "action" in warm.meta:  # the same gripper output as the checkpoint it continues
            meta["action"] = warm.meta["action"]
    else:
        cfg = ACTConfig(state_dim=S, action_dim=A, chunk_size=req.chunk_size, hidden_dim=req.hidden_dim,
                        ff_dim=req.ff_dim, enc_layers=req.enc_layers, **schedule)
    res = train_act(train, cfg, seed=req.seed, out=out, progress=req.progress, meta=meta, threads=req.threads,
                    norm=norm, val=val or None, eval_every=max(1, steps // 200), device=req.device,
                    init_state=init)
    return cfg, res


def run_training(req: TrainRequest) -> dict[str, Any]:
    out = output_path(req)
    warm = _warm_start(req)
    dart = req.dart_sigma
    dart_noise: dict[str, Any] | None = None
    if req.synthetic:
        episodes, source, spec = synthetic_episodes(50, seed=req.seed), "synthetic", None
    else:
        noise = request_noise(req)
        path = (req.demos or find_demos(req.task, req.record_episodes, req.dart_sigma, req.seed, noise)
                or record_demos(req.task, req.record_episodes, req.seed, req.progress, req.dart_sigma, noise))
        episodes, spec, attrs = load_episodes(Path(path), req.obs, ObsSpec.from_meta(warm.meta) if warm else None)
        source = str(path)
        if "dart_sigma" in attrs:  # the noise the demos were actually recorded with
            dart = float(attrs["dart_sigma"])
            dart_noise = noise_from_attrs(attrs).to_attrs()
    train, val = split(episodes, req.val_fraction)
    norm = warm.normalizer if warm is not None else fit_normalizer(train, spec)
    S, A = train[0].obs.shape[1], train[0].actions.shape[1]
    windows = sum(len(e.actions) for e in train)
    batch = req.batch_size
    steps = req.steps if req.epochs is None else max(1, math.ceil(req.epochs * windows / min(batch, windows)))
    if steps > 1_000_000:
        raise ValueError(f"{req.epochs} epochs is {steps} steps, over the 1,000,000-step limit")
    meta: dict[str, Any] = {"task": req.task, "algo": req.algo, "demos": source,
                            "obs_spec": spec.to_dict() if spec is not None else None,
                            "obs_keys": list(spec.keys) if spec is not None and spec.kind == "keys" else [],
                            "dart_sigma": dart, "dart_noise": dart_noise, "n_val_episodes": len(val)}
    if req.gripper == "binary" and A > GRIPPER_DIM and not req.synthetic:
        meta["action"] = {"gripper": "binary", "gripper_dim": GRIPPER_DIM, "hysteresis": req.hysteresis}
    if req.algo == "act":
        cfg, res = _train_act(req, train, val, norm, meta, (S, A, batch, steps), out, warm)
    else:
        from policy.bc.model import BCConfig  # lazy: torch (policy.bc.model)
        from policy.bc.train import train_bc  # lazy: torch (policy.bc.train)

        cfg = BCConfig(state_dim=S, action_dim=A, hidden=req.bc_hidden, lr=req.lr, batch_size=batch, steps=steps,
                       warmup_steps=min(100, steps // 10))
        res = train_bc(train, cfg, seed=req.seed, out=out, norm=norm, val=val or None,
                       eval_every=max(1, steps // 200), meta=meta, threads=req.threads, progress=req.progress,
                       device=req.device)
    last = res.history[-1]
    summary = {"task": req.task, "algo": req.algo, "obs": req.obs if spec is not None else "flat",
               "checkpoint": str(out), "checkpoint_bytes": out.stat().st_size,
               "params": sum(p.numel() for p in res.model.parameters()), "state_dim": S,
               "episodes": len(train), "val_episodes": len(val), "windows": windows, "steps": cfg.steps,
               "epochs": round(cfg.steps * min(batch, windows) / windows, 2),
               "train_time_s": round(res.train_time_s, 1), "seed": req.seed, "dart_sigma": dart, "dart_noise": dart_noise,
               "final_l1": last["l1"], "final_kl": last.get("kl"), "final_val_l1": last.get("val_l1"),
               "convergence": convergence(res.history, "val_l1" if val else "l1"), "demos": source,
               "init_from": str(req.init) if req.init is not None else None,
               "config": cfg.model_dump(mode="json")}
    jp, pp = write_history(out, res.history, summary)
    summary["history"], summary["plot"] = str(jp), str(pp)
    return summary
