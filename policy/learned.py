"""Load any learned-policy checkpoint (ACT `labguard-act/1` or BC-MLP `labguard-bcmlp/1`) as a
step-wise policy, dispatching on the file's `format` (read with torch.load(weights_only=True))."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from policy.gripper import GripperLatch


def checkpoint_format(path: str | Path) -> str:
    """The checkpoint's `format` tag (`policy.act.checkpoint.read_weights_only`: size and
    archive bounds, weights only; CheckpointError, a ValueError, otherwise)."""
    from policy.act.checkpoint import read_weights_only  # lazy: torch (policy.act.checkpoint)

    return str(read_weights_only(path)["format"])


def load_policy(path: str | Path, ensemble_k: float | None = None, hysteresis: float | None = None) -> Any:
    """-> ACTPolicy or BCPolicy. `ensemble_k` overrides an ACT checkpoint's ensembling weight,
    `hysteresis` the gripper latch's threshold (checkpoints with a binary gripper only)."""
    pol = _load(path, ensemble_k)
    if hysteresis is not None and pol.latch is not None:
        pol.latch = GripperLatch(hysteresis)
    return pol


def _load(path: str | Path, ensemble_k: float | None) -> Any:
    from policy.act.checkpoint import FORMAT as ACT_FORMAT  # lazy: torch (policy.act.checkpoint)
    from policy.bc.checkpoint import FORMAT as BC_FORMAT  # lazy: torch (policy.bc.checkpoint)

    fmt = checkpoint_format(path)
    if fmt == ACT_FORMAT:
        from policy.act.runner import ACTPolicy  # lazy: torch (policy.act.runner)

        return ACTPolicy.from_checkpoint(path, ensemble_k=ensemble_k)
    if fmt == BC_FORMAT:
        from policy.bc.runner import BCPolicy  # lazy: torch (policy.bc.runner)

        return BCPolicy.from_checkpoint(path)
    raise ValueError(f"{path}: unknown checkpoint format {fmt!r} (expected {ACT_FORMAT} or {BC_FORMAT})")
