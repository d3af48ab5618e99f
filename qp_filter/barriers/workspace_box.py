"""End-effector workspace box (axis-aligned, world frame) as exponential CBFs.

For axis k: h = p_k - lo_k and h = hi_k - p_k; hd = +-v_k; hdd = +-(J_k ddq + a0_k), with
J the point's linear Jacobian and a0 = dJ/dt dq its drift acceleration. Exact (h is linear
in p, no curvature term).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from qp_filter.barriers.base import Barrier
from qp_filter.terms import StateView, Terms


class WorkspaceBox(Barrier):
    def __init__(self, point: str, lo: npt.ArrayLike, hi: npt.ArrayLike, k1: float = 4.0, k2: float = 4.0) -> None:
        self.lo, self.hi = np.asarray(lo, float), np.asarray(hi, float)
        if self.lo.shape != (3,) or self.hi.shape != (3,) or np.any(self.lo >= self.hi):
            raise ValueError("workspace box needs lo < hi, 3 numbers each")
        self.point = point
        self.frames = (point,)
        self.k1, self.k2 = float(k1), float(k2)
        self.size = 6
        self.name = "workspace"
        self._N = np.vstack([np.eye(3), -np.eye(3)])
        self._cb = np.array([-(self.k1 + self.k2), -1.0])

    def values(self, t: StateView) -> np.ndarray:
        p = t.frames[self.point].p
        return np.concatenate([p - self.lo, self.hi - p])

    def fill(self, t: Terms, A: np.ndarray, b: np.ndarray, h: np.ndarray) -> None:
        i = t.slot[self.point]
        p = t.P[i]
        np.subtract(p, self.lo, out=h[:3])
        np.subtract(self.hi, p, out=h[3:])
        # six half-spaces n^T p >= c (n = +-e_k): rows [n^T J | n^T v | n^T a0] in one product
        R = self._N @ t.K[i, :3]
        nv = A.shape[1]
        A[:] = R[:, :nv]
        # b = -n^T a0 - (k1 + k2) n^T v - k1 k2 h
        np.matmul(R[:, nv:], self._cb, out=b)
        b -= (self.k1 * self.k2) * h

    def row_names(self) -> list[str]:
        return [f"{self.point}_{a}_min" for a in "xyz"] + [f"{self.point}_{a}_max" for a in "xyz"]
