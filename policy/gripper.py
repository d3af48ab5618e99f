"""A binary gripper command with hysteresis, from a learned policy's regressed gripper value.

robosuite's Panda gripper acts on the sign of its command (any negative value opens it at full
speed), so an averaged value near 0 (-0.005) is a full release. The latch keeps a state
s in {-1 open, +1 closed}; s becomes +1 when the raw value g > +h, -1 when g < -h, else keeps
its value; the executed command is s. The demos' gripper labels are exactly +-1, so the raw
value sits near +-1 and only a clear swing past the threshold switches it.
"""

from __future__ import annotations

import numpy as np

OPEN, CLOSED = -1.0, 1.0


class GripperLatch:
    def __init__(self, threshold: float = 0.5, initial: float = OPEN) -> None:
        if not 0.0 <= threshold < 1.0:
            raise ValueError("hysteresis threshold must lie in [0, 1)")
        if initial not in (OPEN, CLOSED):
            raise ValueError("initial gripper state must be -1 (open) or +1 (closed)")
        self.threshold, self.initial = float(threshold), float(initial)
        self.reset()

    def reset(self) -> None:
        self.state = self.initial

    def __call__(self, g: float) -> float:
        g = float(g)
        if not np.isfinite(g):
            return self.state  # a NaN never toggles the gripper
        if g > self.threshold:
            self.state = CLOSED
        elif g < -self.threshold:
            self.state = OPEN
        return self.state

    def apply(self, action: np.ndarray, dim: int) -> np.ndarray:
        """A copy of `action` with its gripper entry `dim` replaced by the latched command."""
        a = np.array(action, dtype=np.float64)
        a[dim] = self(a[dim])
        return a


def latch_from_meta(meta: dict) -> tuple[GripperLatch | None, int]:
    """The checkpoint's gripper output: meta['action'] = {'gripper': 'binary', 'gripper_dim': i,
    'hysteresis': h}; legacy checkpoints (no such entry) regress the gripper (None)."""
    spec = meta.get("action") or {}
    if spec.get("gripper") != "binary":
        return None, -1
    return GripperLatch(float(spec.get("hysteresis", 0.5))), int(spec.get("gripper_dim", -1))
