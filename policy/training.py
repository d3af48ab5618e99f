"""`labguard train act` behind the CLI: find (or record) a task's demonstrations, train ACT,
write the checkpoint, report the numbers.

Demonstrations are looked up in order: --demos FILE; runs/demos/<task>.hdf5 / .npz; else
recorded with the task's scripted expert (`policy.demos`) into runs/demos/<task>.hdf5.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

CHECKPOINT_DIR = Path(__file__).parent / "checkpoints"
DEMO_DIR = Path("runs") / "demos"


class TrainRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")

    task: str = Field(min_length=1, max_length=100, pattern=r"^[A-Za-z0-9_\-]+$")
    demos: Path | None = None
    record_episodes: int = Field(50, gt=0, le=1000)
    steps: int = Field(2000, gt=0, le=1_000_000)
    batch_size: int = Field(64, gt=0, le=4096)
    chunk_size: int = Field(20, gt=0, le=200)
    hidden_dim: int = Field(128, gt=0, le=1024)
    ff_dim: int = Field(256, gt=0, le=8192)
    enc_layers: int = Field(2, gt=0, le=8)
    kl_weight: float = Field(10.0, ge=0.0, le=1e4, allow_inf_nan=False)
    lr: float = Field(1e-4, gt=0.0, le=1.0)
    seed: int = Field(0, ge=0, le=2**32 - 1)
    out: Path | None = None
    threads: int | None = Field(1, gt=0, le=64)
    progress: bool = True
    synthetic: bool = False   # train on the toy reaching demos (no envs needed)


def checkpoint_path(task: str) -> Path:
    return CHECKPOINT_DIR / f"act_{task}.pt"


def find_demos(task: str) -> Path | None:
    for ext in (".hdf5", ".h5", ".npz"):
        p = DEMO_DIR / f"{task}{ext}"
        if p.is_file():
            return p
    return None


def record_demos(task: str, episodes: int, seed: int, progress: bool = True) -> Path:
    """Record scripted-expert demos into runs/demos/<task>.hdf5 (policy.demos)."""
    from policy.demos import record_with_expert
    from policy.envs_adapter import Unavailable

    out = DEMO_DIR / f"{task}.hdf5"
    try:
        record_with_expert(task, episodes, out, seed=seed, progress=progress)
    except Unavailable as e:
        raise ValueError(f"no demonstrations for {task} and none can be recorded: {e}") from None
    return out


def run_training(req: TrainRequest) -> dict[str, Any]:
    from policy.act.config import ACTConfig
    from policy.act.data import load_demos, synthetic_episodes
    from policy.act.train import train_act

    if req.synthetic:
        episodes, source, keys = synthetic_episodes(50, seed=req.seed), "synthetic", []
    else:
        path = req.demos or find_demos(req.task) or record_demos(req.task, req.record_episodes, req.seed, req.progress)
        (episodes, keys), source = load_demos(path), str(path)
    cfg = ACTConfig(state_dim=episodes[0].obs.shape[1], action_dim=episodes[0].actions.shape[1],
                    chunk_size=req.chunk_size, hidden_dim=req.hidden_dim, ff_dim=req.ff_dim,
                    enc_layers=req.enc_layers, kl_weight=req.kl_weight, lr=req.lr,
                    batch_size=req.batch_size, steps=req.steps,
                    warmup_steps=min(100, req.steps // 10))
    out = req.out or checkpoint_path(req.task)
    res = train_act(episodes, cfg, seed=req.seed, out=out, progress=req.progress,
                    meta={"task": req.task, "demos": source, "obs_keys": keys}, threads=req.threads)
    size = Path(out).stat().st_size
    n_params = sum(p.numel() for p in res.model.parameters())
    return {"task": req.task, "checkpoint": str(out), "checkpoint_bytes": size, "params": n_params,
            "episodes": len(episodes), "windows": sum(len(e.actions) for e in episodes),
            "steps": cfg.steps, "train_time_s": round(res.train_time_s, 1), "seed": req.seed,
            "final_l1": res.history[-1]["l1"], "final_kl": res.history[-1]["kl"], "demos": source,
            "config": cfg.model_dump(mode="json")}
