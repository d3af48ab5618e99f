"""BC-MLP checkpoints: {"format": "labguard-bcmlp/1", "config", "normalizer", "meta",
"state_dict"}, torch.save / torch.load(weights_only=True), size-limited, shapes checked."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from policy.act.checkpoint import CheckpointError, read_weights_only
from policy.act.data import Normalizer
from policy.bc.model import BCConfig, BCMLP

FORMAT = "labguard-bcmlp/1"


@dataclass
class LoadedBC:
    model: BCMLP
    cfg: BCConfig
    normalizer: Normalizer
    meta: dict[str, Any] = field(default_factory=dict)


def save_checkpoint(path: str | Path, model: BCMLP, normalizer: Normalizer, meta: dict[str, Any] | None = None) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    blob = {"format": FORMAT, "config": model.cfg.model_dump(mode="json"), "normalizer": normalizer.to_dict(),
            "meta": dict(meta or {}),
            "state_dict": {k: v.detach().cpu().clone() for k, v in model.state_dict().items()}}
    tmp = p.with_suffix(p.suffix + ".tmp")
    torch.save(blob, tmp)
    tmp.replace(p)
    return p


def load_checkpoint(path: str | Path) -> LoadedBC:
    p = Path(path)
    blob = read_weights_only(p)  # size and archive bounds, weights only
    if blob.get("format") != FORMAT:
        raise CheckpointError(f"{p}: not a {FORMAT} checkpoint")
    if not isinstance(blob.get("config"), dict) or not isinstance(blob.get("state_dict"), dict):
        raise CheckpointError(f"{p}: config and state_dict must be mappings")
    cfg_d = dict(blob["config"])
    cfg_d["hidden"] = tuple(cfg_d.get("hidden", ()))
    cfg = BCConfig.model_validate(cfg_d)
    model = BCMLP(cfg)
    sd = blob["state_dict"]
    want = {k: tuple(v.shape) for k, v in model.state_dict().items()}
    got = {k: tuple(v.shape) for k, v in sd.items()} if isinstance(sd, dict) else {}
    if want != got:
        raise ValueError(f"{p}: state_dict does not match its config")
    model.load_state_dict(sd, strict=True)
    model.eval()
    norm = Normalizer.from_dict(blob["normalizer"])
    if len(norm.obs_mean) != cfg.state_dim or len(norm.act_mean) != cfg.action_dim:
        raise ValueError(f"{p}: normalizer sizes do not match the config")
    return LoadedBC(model, cfg, norm, dict(blob.get("meta", {})))
