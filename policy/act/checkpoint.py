"""ACT checkpoints: {"format", "config": primitives, "normalizer": lists, "meta": primitives,
"state_dict": tensors}, written with torch.save and read with torch.load(weights_only=True),
so a checkpoint file can never run code. Size-limited on load."""

from __future__ import annotations

import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from policy.act.config import ACTConfig
from policy.act.data import Normalizer
from policy.act.model import ACT

FORMAT = "labguard-act/1"
MAX_CHECKPOINT_BYTES = 64 * 1024 * 1024


@dataclass
class LoadedACT:
    model: ACT
    cfg: ACTConfig
    normalizer: Normalizer
    meta: dict[str, Any] = field(default_factory=dict)


def save_checkpoint(path: str | Path, model: ACT, normalizer: Normalizer,
                    meta: dict[str, Any] | None = None) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    blob = {"format": FORMAT, "config": model.cfg.model_dump(mode="json"),
            "normalizer": normalizer.to_dict(), "meta": dict(meta or {}),
            "state_dict": {k: v.detach().cpu().clone() for k, v in model.state_dict().items()}}
    tmp = p.with_suffix(p.suffix + ".tmp")
    torch.save(blob, tmp)
    tmp.replace(p)
    return p


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: missing, too large, not weights-only, a config out of
    bounds, or weights whose names/shapes/dtypes/size disagree with the config."""


MAX_ZIP_ENTRIES = 4096


def _zip_bounds(p: Path) -> None:
    """torch's zip container: entry count and total uncompressed size within the limits
    (a compressed entry cannot inflate past them)."""
    if not zipfile.is_zipfile(p):
        return  # legacy format: torch.load (weights_only) rejects what it cannot read
    try:
        with zipfile.ZipFile(p) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError, ValueError) as e:
        raise CheckpointError(f"{p}: not a readable checkpoint archive ({e})") from None
    if len(infos) > MAX_ZIP_ENTRIES:
        raise CheckpointError(f"{p}: {len(infos)} archive entries, over the {MAX_ZIP_ENTRIES} limit")
    total = sum(i.file_size for i in infos)
    if total > MAX_CHECKPOINT_BYTES:
        raise CheckpointError(f"{p}: unpacks to {total} bytes, over the {MAX_CHECKPOINT_BYTES}-byte limit")


def expected_shapes(cfg: ACTConfig) -> dict[str, tuple[int, ...]]:
    """The state dict an ACT of this config has: name -> shape, computed on the `meta`
    device (no memory is allocated, however large the config)."""
    with torch.device("meta"):
        m = ACT(cfg)
    return {k: tuple(v.shape) for k, v in m.state_dict().items()}


def check_state_dict(sd: Any, cfg: ACTConfig, origin: str = "checkpoint") -> None:
    """Names, shapes, dtypes and total size of the weights against the config; raises
    CheckpointError naming the first few mismatches."""
    if not isinstance(sd, dict):
        raise CheckpointError(f"{origin}: state_dict is not a mapping")
    want = expected_shapes(cfg)
    missing = sorted(set(want) - set(sd))
    extra = sorted(set(sd) - set(want), key=str)
    if missing or extra:
        raise CheckpointError(f"{origin}: weights do not match the config: missing {missing[:5]}, "
                              f"unexpected {[str(k) for k in extra[:5]]}")
    total = 0
    for k, shape in want.items():
        t = sd[k]
        if not isinstance(t, torch.Tensor) or t.layout is not torch.strided or t.is_sparse:
            raise CheckpointError(f"{origin}: {k} is not a dense tensor")
        if t.dtype not in (torch.float32, torch.float16, torch.bfloat16, torch.float64):
            raise CheckpointError(f"{origin}: {k} has dtype {t.dtype}, not floating point")
        if tuple(t.shape) != shape:
            raise CheckpointError(f"{origin}: {k} has shape {tuple(t.shape)}, the config needs {shape}")
        total += t.numel() * 4  # as float32 in the model
    if total > MAX_CHECKPOINT_BYTES:
        raise CheckpointError(f"{origin}: the model needs {total} bytes of weights, over the "
                              f"{MAX_CHECKPOINT_BYTES}-byte limit")


def _normalizer(d: Any, cfg: ACTConfig, origin: str) -> Normalizer:
    if not isinstance(d, dict):
        raise CheckpointError(f"{origin}: normalizer is not a mapping")
    sizes = {"obs_mean": cfg.state_dim, "obs_std": cfg.state_dim,
             "act_mean": cfg.action_dim, "act_std": cfg.action_dim}
    for k, n in sizes.items():
        v = d.get(k)
        if not isinstance(v, (list, tuple)) or len(v) != n:
            raise CheckpointError(f"{origin}: normalizer.{k} must be a list of {n} numbers")
        a = np.asarray(v, dtype=np.float64) if all(type(x) in (int, float) for x in v) else None
        if a is None or not np.isfinite(a).all() or (k.endswith("std") and (a <= 0).any()):
            raise CheckpointError(f"{origin}: normalizer.{k} must hold finite numbers"
                                  + (" > 0" if k.endswith("std") else ""))
    return Normalizer.from_dict(d)


def read_weights_only(path: str | Path) -> dict[str, Any]:
    """Any of our checkpoint files (ACT, BC-MLP), read safely: a regular file within the size
    and archive bounds, `torch.load(weights_only=True)`, a dict with a string `format` tag.
    CheckpointError otherwise."""
    p = Path(path)
    if not p.is_file():
        raise CheckpointError(f"no checkpoint at {p}")
    if p.stat().st_size > MAX_CHECKPOINT_BYTES:
        raise CheckpointError(f"{p} is over the {MAX_CHECKPOINT_BYTES}-byte checkpoint limit")
    _zip_bounds(p)
    try:
        blob = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as e:  # malformed or unsafe content
        raise CheckpointError(f"{p}: not a loadable weights-only checkpoint ({type(e).__name__})") from None
    if not isinstance(blob, dict) or not isinstance(blob.get("format"), str):
        raise CheckpointError(f"{p}: checkpoint has no format tag")
    return blob


def load_checkpoint(path: str | Path) -> LoadedACT:
    """Read a checkpoint safely (`read_weights_only`), the config validated (every field
    bounded), the weights checked against it (names, shapes, dtypes, total size) BEFORE the
    model is built. CheckpointError with the reason otherwise."""
    p = Path(path)
    blob = read_weights_only(p)
    if blob.get("format") != FORMAT:
        raise CheckpointError(f"{p}: not a {FORMAT} checkpoint")
    cfg_d = blob.get("config")
    if not isinstance(cfg_d, dict):
        raise CheckpointError(f"{p}: config is not a mapping")
    cfg_d = dict(cfg_d)
    if isinstance(cfg_d.get("image_shape"), list):
        cfg_d["image_shape"] = tuple(cfg_d["image_shape"])
    try:
        cfg = ACTConfig.model_validate(cfg_d)
    except ValueError as e:
        errs = getattr(e, "errors", lambda: [])()
        why = "; ".join(f"{'.'.join(map(str, x['loc'])) or 'config'}: {x['msg']}" for x in errs[:3]) or str(e)
        raise CheckpointError(f"{p}: bad config: {why}") from None
    check_state_dict(blob.get("state_dict"), cfg, str(p))
    normalizer = _normalizer(blob.get("normalizer"), cfg, str(p))
    meta = blob.get("meta", {})
    if not isinstance(meta, dict):
        raise CheckpointError(f"{p}: meta is not a mapping")
    model = ACT(cfg)
    try:
        model.load_state_dict(blob["state_dict"], strict=True)
    except RuntimeError as e:  # pragma: no cover - check_state_dict covers names and shapes
        raise CheckpointError(f"{p}: {str(e).splitlines()[0]}") from None
    model.eval()
    return LoadedACT(model, cfg, normalizer, dict(meta))
