"""Where the committed policy checkpoints live (policy/checkpoints/, package data), defined once.

Two generations are committed: `checkpoints/v2/` (object-centric observation, 200 DART demos
per task: docs/policy.md) and the first-generation `checkpoints/` (all robosuite low-dim keys).
A task's default checkpoint is its v2 one where it exists, else the first-generation one.
"""

from __future__ import annotations

from pathlib import Path

CHECKPOINT_DIR = Path(__file__).resolve().parent / "checkpoints"
V2_DIR = CHECKPOINT_DIR / "v2"


def checkpoint_path(task: str, algo: str = "act") -> Path:
    """The committed checkpoint of a task, `<algo>_<task>.pt` (read by `eval runtime` and the
    demo by default): the v2 one when committed, else the first-generation one."""
    v2 = V2_DIR / f"{algo}_{task}.pt"
    return v2 if v2.is_file() else CHECKPOINT_DIR / f"{algo}_{task}.pt"
