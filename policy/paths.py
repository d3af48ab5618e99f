"""Where the committed policy checkpoints live (policy/checkpoints/, package data), defined once."""

from __future__ import annotations

from pathlib import Path

CHECKPOINT_DIR = Path(__file__).resolve().parent / "checkpoints"


def checkpoint_path(task: str, algo: str = "act") -> Path:
    """The committed checkpoint of a task, `<algo>_<task>.pt` (read by `eval runtime` by default)."""
    return CHECKPOINT_DIR / f"{algo}_{task}.pt"
