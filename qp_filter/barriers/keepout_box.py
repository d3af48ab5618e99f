"""Keep-out box for the end effector (e.g. the air column above a hot plate), exponential CBF.

h = d_box(p) - r with d_box the signed distance of the grasp point p to the box (negative
inside), n its gradient (outward normal at the nearest point), hd = n^T v and
    n^T J ddq >= -n^T a0 - (k1 + k2) hd - k1 k2 h,
dropping the PSD curvature term v^T H v of the distance (conservative). Same rows as a
one-sphere, one-box `ClearanceBarrier`, computed on a scalar fast path.
"""

from __future__ import annotations

import math

import numpy as np

from qp_filter.barriers.clearance import ClearanceBarrier
from qp_filter.geometry import Box, box_distance
from qp_filter.terms import Terms


class KeepOutBox(ClearanceBarrier):
    """Keep a point (the end effector, as a sphere of `radius`) out of an axis-aligned box,
    e.g. the air column above a hot plate. Same math as `ClearanceBarrier`, one row, with a
    scalar fast path."""

    def __init__(self, point: str, box: Box, radius: float = 0.0, k1: float = 4.0, k2: float = 4.0,
                 name: str = "keepout") -> None:
        super().__init__([(point, radius)], [box], k1, k2, name=name)
        self.point, self.radius = point, float(radius)
        self._lo, self._hi = np.asarray(box.lo, float), np.asarray(box.hi, float)
        self._lo_t, self._hi_t = tuple(self._lo.tolist()), tuple(self._hi.tolist())

    def fill(self, t: Terms, A: np.ndarray, b: np.ndarray, h: np.ndarray) -> None:
        i = t.slot[self.point]
        p = t.P[i]
        x, y, z = p.tolist()
        (lx, ly, lz), (hx, hy, hz) = self._lo_t, self._hi_t
        dx, dy, dz = x - min(max(x, lx), hx), y - min(max(y, ly), hy), z - min(max(z, lz), hz)
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        if d > 1e-12:
            n = np.array((dx / d, dy / d, dz / d))
        else:  # inside: nearest face
            dd, nn = box_distance(p[None], self._lo[None], self._hi[None])
            d, n = float(dd[0, 0]), nn[0, 0]
        hv = d - self.radius
        h[0] = hv
        nv = A.shape[1]
        r = n @ t.K[i, :3]  # [n^T J | n^T v | n^T a0]
        A[0] = r[:nv]
        nd, na = r[nv:].tolist()
        b[0] = -na - (self.k1 + self.k2) * nd - self.k1 * self.k2 * hv
