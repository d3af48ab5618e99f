"""Load any learned-policy checkpoint (ACT `labguard-act/1` or BC-MLP `labguard-bcmlp/1`) as a
step-wise policy, dispatching on the file's `format` (read with torch.load(weights_only=True))."""

from __future__ import annotations

from pathlib import Path
from typing import Any

MAX_BYTES = 64 * 1024 * 1024


def checkpoint_format(path: str | Path) -> str:
    import torch

    p = Path(path)
    if not p.is_file():
        raise ValueError(f"no checkpoint at {p}")
    if p.stat().st_size > MAX_BYTES:
        raise ValueError(f"{p} is over the {MAX_BYTES}-byte checkpoint limit")
    try:
        blob = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as e:
        raise ValueError(f"{p}: not a loadable weights-only checkpoint ({type(e).__name__})") from None
    fmt = blob.get("format") if isinstance(blob, dict) else None
    if not isinstance(fmt, str):
        raise ValueError(f"{p}: checkpoint has no format tag")
    return fmt


def load_policy(path: str | Path, ensemble_k: float | None = None, hysteresis: float | None = None) -> Any:
    """-> ACTPolicy or BCPolicy. `ensemble_k` overrides an ACT checkpoint's ensembling weight,
    `hysteresis` the gripper latch's threshold (checkpoints with a binary gripper only)."""
    pol = _load(path, ensemble_k)
    if hysteresis is not None and pol.latch is not None:
        from policy.gripper import GripperLatch

        pol.latch = GripperLatch(hysteresis)
    return pol


def _load(path: str | Path, ensemble_k: float | None) -> Any:
    from policy.act.checkpoint import FORMAT as ACT_FORMAT
    from policy.bc.checkpoint import FORMAT as BC_FORMAT

    fmt = checkpoint_format(path)
    if fmt == ACT_FORMAT:
        from policy.act.runner import ACTPolicy

        return ACTPolicy.from_checkpoint(path, ensemble_k=ensemble_k)
    if fmt == BC_FORMAT:
        from policy.bc.runner import BCPolicy

        return BCPolicy.from_checkpoint(path)
    raise ValueError(f"{path}: unknown checkpoint format {fmt!r} (expected {ACT_FORMAT} or {BC_FORMAT})")
