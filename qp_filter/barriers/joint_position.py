"""Joint position limits as exponential CBFs (relative degree 2 in torque).

h_lo = q - (q_min + margin),  h_hi = (q_max - margin) - q
hd = +-dq, hdd = +-ddq, so rows  +-ddq >= -(k1 + k2) hd - k1 k2 h.
Invariant set: h >= 0 and hd + k1 h >= 0 (approach speed at most k1 times the distance).
"""

from __future__ import annotations

import numpy as np

from qp_filter.barriers.base import Barrier
from qp_filter.terms import StateView, Terms


class JointPositionLimits(Barrier):
    def __init__(self, q_min: np.ndarray, q_max: np.ndarray, k1: float = 4.0, k2: float = 4.0,
                 margin: float = 0.0) -> None:
        self.lo = np.asarray(q_min, float) + margin
        self.hi = np.asarray(q_max, float) - margin
        if np.any(self.lo >= self.hi):
            raise ValueError("joint position margin leaves an empty interval")
        self.k1, self.k2 = float(k1), float(k2)
        n = self.lo.size
        self.size = 2 * n
        self.name = "joint_position"
        self._A = np.vstack([np.eye(n), -np.eye(n)])
        self._sgn = np.r_[np.ones(n), -np.ones(n)]  # h = sgn * [q; q] + c,  hd = sgn * [dq; dq]
        self._c = np.r_[-self.lo, self.hi]
        self._kd_sgn = -(self.k1 + self.k2) * self._sgn

    def values(self, t: StateView) -> np.ndarray:
        return np.concatenate([t.q - self.lo, self.hi - t.q])

    def fill(self, t: Terms, A: np.ndarray, b: np.ndarray, h: np.ndarray) -> None:
        np.multiply(np.concatenate((t.q, t.q)), self._sgn, out=h)
        h += self._c
        A[:] = self._A
        # b = -(k1 + k2) hd - k1 k2 h with hd = sgn dq
        np.multiply(np.concatenate((t.dq, t.dq)), self._kd_sgn, out=b)
        b -= (self.k1 * self.k2) * h

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        n = self.lo.size
        S = np.diag(self._sgn)
        Sq = np.hstack([S[:, :n] + S[:, n:], np.zeros((2 * n, n))])  # h = sgn [q; q] + c
        Sdq = np.hstack([np.zeros((2 * n, n)), S[:, :n] + S[:, n:]])
        kd, kp = self.k1 + self.k2, self.k1 * self.k2
        return self._A, Sq, self._c, -kd * Sdq - kp * Sq, -kp * self._c

    def row_names(self) -> list[str]:
        n = self.lo.size
        return [f"q{i + 1}_min" for i in range(n)] + [f"q{i + 1}_max" for i in range(n)]
