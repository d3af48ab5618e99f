"""BC-MLP training: AdamW, linear warm-up then cosine decay (floored at 1 % of lr), L2 on
normalised actions, seeded sampler, held-out L1 logged every `eval_every` steps."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import torch

from policy.act.data import Episode, Normalizer
from policy.act.train import seed_everything, start_training
from policy.bc.checkpoint import save_checkpoint
from policy.bc.model import BCConfig, BCMLP, bc_loss


@dataclass
class BCResult:
    model: BCMLP
    normalizer: Normalizer
    history: list[dict[str, float]]
    train_time_s: float
    checkpoint: Path | None


def lr_at(step: int, cfg: BCConfig) -> float:
    warm = min(1.0, (step + 1) / max(1, cfg.warmup_steps)) if cfg.warmup_steps else 1.0
    cos = 0.5 * (1.0 + math.cos(math.pi * min(step, cfg.steps) / cfg.steps))
    return cfg.lr * warm * max(cos, 0.01)


def _tensors(eps: Sequence[Episode], norm: Normalizer) -> tuple[torch.Tensor, torch.Tensor]:
    x = np.concatenate([norm.norm_obs(e.obs) for e in eps])
    a = np.concatenate([norm.norm_act(e.actions) for e in eps])
    return torch.from_numpy(x), torch.from_numpy(a)


@torch.no_grad()
def val_l1(model: BCMLP, X: torch.Tensor, A: torch.Tensor) -> float:
    was = model.training
    model.eval()
    v = float((model(X) - A).abs().mean())
    model.train(was)
    return v


def train_bc(episodes: Sequence[Episode], cfg: BCConfig, seed: int = 0, out: str | Path | None = None,
             norm: Normalizer | None = None, val: Sequence[Episode] | None = None, eval_every: int = 50,
             meta: dict[str, Any] | None = None, threads: int | None = None, progress: bool = False,
             device: str = "cpu") -> BCResult:
    if threads:
        torch.set_num_threads(threads)
    seed_everything(seed)
    norm = norm or Normalizer.fit(episodes)
    dev = torch.device(device)
    X, A = (t.to(dev) for t in _tensors(episodes, norm))
    V = tuple(t.to(dev) for t in _tensors(val, norm)) if val else None
    n = len(X)
    model = BCMLP(cfg).to(dev)
    opt, gen, bar = start_training(model, cfg, seed, progress, "train bc")
    history: list[dict[str, float]] = []
    b = min(cfg.batch_size, n)
    t0 = time.perf_counter()
    for step in range(cfg.steps):
        for g in opt.param_groups:
            g["lr"] = lr_at(step, cfg)
        idx = torch.randint(0, n, (b,), generator=gen).to(dev)
        loss, stats = bc_loss(model(X[idx]), A[idx])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.grad_clip)
        opt.step()
        if step % eval_every == 0 or step == cfg.steps - 1:
            row = {"step": step, "epoch": round((step + 1) * b / n, 3), **stats, "lr": lr_at(step, cfg)}
            if V is not None:
                row["val_l1"] = val_l1(model, *V)
            history.append(row)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    elapsed = time.perf_counter() - t0
    model = model.cpu().eval()
    ckpt = Path(out) if out else None
    if ckpt is not None:
        save_checkpoint(ckpt, model, norm, {**dict(meta or {}), "steps_done": cfg.steps, "seed": seed,
                                            "train_time_s": round(elapsed, 2), "n_episodes": len(episodes),
                                            "n_windows": n, "epochs": round(cfg.steps * b / n, 2),
                                            "final_l1": history[-1]["l1"],
                                            "final_val_l1": history[-1].get("val_l1")})
    return BCResult(model, norm, history, elapsed, ckpt)
