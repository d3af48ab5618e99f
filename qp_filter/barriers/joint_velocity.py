"""Joint velocity limits as first-order CBFs.

h_lo = dq + v_max, h_hi = v_max - dq;  hd = +-ddq >= -k h.
Under a zero-order hold of step dt, h_{k+1} >= (1 - k dt) h_k, so k dt < 1 keeps h >= 0.
"""

from __future__ import annotations

import numpy as np

from qp_filter.barriers.base import Barrier
from qp_filter.terms import StateView, Terms


class JointVelocityLimits(Barrier):
    def __init__(self, v_max: np.ndarray, k: float = 20.0, scale: float = 1.0) -> None:
        self.v_max = np.asarray(v_max, float) * scale
        self.k = float(k)
        n = self.v_max.size
        self.size = 2 * n
        self.name = "joint_velocity"
        self._A = np.vstack([np.eye(n), -np.eye(n)])
        self._sgn = np.r_[np.ones(n), -np.ones(n)]  # h = sgn * [dq; dq] + [v_max; v_max]
        self._vv = np.tile(self.v_max, 2)

    def values(self, t: StateView) -> np.ndarray:
        return np.concatenate([t.dq + self.v_max, self.v_max - t.dq])

    def fill(self, t: Terms, A: np.ndarray, b: np.ndarray, h: np.ndarray) -> None:
        np.multiply(np.concatenate((t.dq, t.dq)), self._sgn, out=h)
        h += self._vv
        A[:] = self._A
        np.multiply(h, -self.k, out=b)

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        n = self.v_max.size
        S = np.diag(self._sgn)
        Sdq = np.hstack([np.zeros((2 * n, n)), S[:, :n] + S[:, n:]])  # h = sgn [dq; dq] + v_max
        return self._A, Sdq, self._vv, -self.k * Sdq, -self.k * self._vv

    def row_names(self) -> list[str]:
        n = self.v_max.size
        return [f"dq{i + 1}_min" for i in range(n)] + [f"dq{i + 1}_max" for i in range(n)]
