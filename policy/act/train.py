"""ACT training: AdamW, linear warm-up then cosine LR decay, KL-weighted L1, seeded,
tqdm progress, periodic checkpoints (the last one is the returned model)."""

from __future__ import annotations

import math
import random
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import torch
from tqdm import tqdm

from policy.act.checkpoint import save_checkpoint
from policy.act.config import ACTConfig
from policy.act.data import Episode, Normalizer, make_windows
from policy.act.model import ACT, act_loss


@dataclass
class TrainResult:
    model: ACT
    normalizer: Normalizer
    history: list[dict[str, float]]
    train_time_s: float
    checkpoint: Path | None


def start_training(model: torch.nn.Module, cfg: Any, seed: int, progress: bool, desc: str
                   ) -> tuple[torch.optim.Optimizer, torch.Generator, Any]:
    """Shared set-up of a training loop: the model in training mode, AdamW at `cfg.lr` /
    `cfg.weight_decay`, a seeded batch generator, and a tqdm bar over `cfg.steps` when `progress`."""
    model.train()
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    gen = torch.Generator().manual_seed(seed)
    bar = tqdm(total=cfg.steps, desc=desc, unit="step", dynamic_ncols=True) if progress else None
    return opt, gen, bar


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def lr_at(step: int, cfg: ACTConfig) -> float:
    """lr * min(1, (s+1)/warmup) * 0.5 (1 + cos(pi s / steps)), floored at 1 % of lr."""
    warm = min(1.0, (step + 1) / max(1, cfg.warmup_steps)) if cfg.warmup_steps else 1.0
    cos = 0.5 * (1.0 + math.cos(math.pi * min(step, cfg.steps) / cfg.steps))
    return cfg.lr * warm * max(cos, 0.01)


@torch.no_grad()
def val_l1(model: ACT, S: torch.Tensor, C: torch.Tensor, P: torch.Tensor, batch: int = 512) -> float:
    """Mean L1 (normalised units) of the z = 0 prediction over unpadded chunk steps."""
    was = model.training
    model.eval()
    tot, cnt = 0.0, 0.0
    for i in range(0, len(S), batch):
        a_hat, _, _ = model(S[i:i + batch])
        valid = (~P[i:i + batch]).unsqueeze(-1).to(a_hat.dtype)
        tot += float((torch.abs(a_hat - C[i:i + batch]) * valid).sum())
        cnt += float(valid.sum()) * a_hat.shape[-1]
    model.train(was)
    return tot / max(cnt, 1.0)


VAL_MAX_WINDOWS = 8192  # held-out windows scored per evaluation (an even stride beyond this)


def val_subset(*arrays: np.ndarray, cap: int = VAL_MAX_WINDOWS) -> tuple[np.ndarray, ...]:
    """Every k-th held-out window, k = ceil(n / cap), so each of the 200 evaluations costs at
    most `cap` forward passes (all of them when n <= cap); the same windows every time."""
    n = len(arrays[0])
    k = max(1, math.ceil(n / cap))
    return tuple(a[::k] for a in arrays)


def train_act(episodes: Sequence[Episode], cfg: ACTConfig, seed: int = 0,
              out: str | Path | None = None, ckpt_every: int = 1000, progress: bool = True,
              meta: dict[str, Any] | None = None, threads: int | None = None,
              log: Callable[[str], None] | None = None, norm: Normalizer | None = None,
              val: Sequence[Episode] | None = None, eval_every: int = 50, device: str = "cpu",
              init_state: dict[str, torch.Tensor] | None = None) -> TrainResult:
    """Train on the demonstrations; write `out` (and `out` every `ckpt_every` steps).
    norm: a pre-fitted normaliser (default: fitted on `episodes`, std floored at 1e-2).
    val: held-out episodes; their L1 at z = 0 (the inference-time prediction) is logged as
    `val_l1` every `eval_every` steps. History rows: step, epoch (samples seen / windows),
    loss, l1, kl, lr[, val_l1]. init_state: weights to start from (a warm start; strict keys)."""
    if threads:
        torch.set_num_threads(threads)
    seed_everything(seed)
    norm = norm or Normalizer.fit(episodes)
    states, chunks, pads = make_windows(episodes, cfg.chunk_size, norm)
    dev = torch.device(device)
    S, C, P = (torch.from_numpy(x).to(dev) for x in (states, chunks, pads))
    n = len(S)
    V = None
    if val:
        V = tuple(torch.from_numpy(x).to(dev) for x in val_subset(*make_windows(val, cfg.chunk_size, norm)))
    model = ACT(cfg)
    if init_state is not None:
        model.load_state_dict(init_state, strict=True)
    model = model.to(dev)
    opt, gen, bar = start_training(model, cfg, seed, progress, "train act")
    history: list[dict[str, float]] = []
    t0 = time.perf_counter()
    meta = dict(meta or {})
    ckpt: Path | None = Path(out) if out else None
    ema: float | None = None
    for step in range(cfg.steps):
        for g in opt.param_groups:
            g["lr"] = lr_at(step, cfg)
        idx = torch.randint(0, n, (min(cfg.batch_size, n),), generator=gen).to(dev)
        a_hat, mu, logvar = model(S[idx], C[idx], P[idx])
        loss, stats = act_loss(a_hat, C[idx], P[idx], mu, logvar, cfg.kl_weight)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.grad_clip)
        opt.step()
        ema = stats["loss"] if ema is None else 0.98 * ema + 0.02 * stats["loss"]
        if step % eval_every == 0 or step == cfg.steps - 1:
            row = {"step": step, "epoch": round((step + 1) * min(cfg.batch_size, n) / n, 3), **stats,
                   "lr": lr_at(step, cfg)}
            if V is not None:
                row["val_l1"] = val_l1(model, *V)
            history.append(row)
        if bar is not None:
            bar.update(1)
            if step % 20 == 0:
                bar.set_postfix(loss=f"{ema:.4f}", l1=f"{stats['l1']:.4f}", kl=f"{stats['kl']:.3f}")
        if ckpt is not None and ckpt_every and (step + 1) % ckpt_every == 0 and step + 1 < cfg.steps:
            model.eval()
            save_checkpoint(ckpt, model, norm, {**meta, "steps_done": step + 1, "seed": seed,
                                                "train_time_s": time.perf_counter() - t0})
            model.train()
    if bar is not None:
        bar.close()
    elapsed = time.perf_counter() - t0
    model = model.cpu().eval()
    if ckpt is not None:
        save_checkpoint(ckpt, model, norm, {**meta, "steps_done": cfg.steps, "seed": seed,
                                            "train_time_s": round(elapsed, 2),
                                            "n_episodes": len(episodes), "n_windows": n,
                                            "final_l1": history[-1]["l1"] if history else None,
                                            "epochs": round(cfg.steps * min(cfg.batch_size, n) / n, 2),
                                            "final_val_l1": history[-1].get("val_l1") if history else None})
    return TrainResult(model, norm, history, elapsed, ckpt)
