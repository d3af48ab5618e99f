"""Clearance between robot spheres and convex obstacles (spheres, boxes) as exponential CBFs.

For robot sphere s (center p_s on a link, radius r_s) and obstacle o:
    h = d_o(p_s) - r_s,  hd = n^T v_s,  hdd = n^T (J_s ddq + a0_s) + v_s^T H v_s
with H the PSD Hessian of the signed distance; the row drops v^T H v >= 0, so
    n^T J_s ddq >= -n^T a0_s - (k1 + k2) hd - k1 k2 h
implies the exact high-order CBF condition (conservative). One row per (sphere, obstacle).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from qp_filter.barriers.base import Barrier
from qp_filter.geometry import Box, Sphere, obstacle_distance
from qp_filter.terms import StateView, Terms


class ClearanceBarrier(Barrier):
    def __init__(self, robot_spheres: Sequence[tuple[str, float]], obstacles: Sequence[Sphere | Box],
                 k1: float = 4.0, k2: float = 4.0, name: str = "collision") -> None:
        if not robot_spheres or not obstacles:
            raise ValueError("clearance barrier needs at least one robot sphere and one obstacle")
        self.points = tuple(p for p, _ in robot_spheres)
        self.frames = tuple(dict.fromkeys(self.points))
        self.radii = np.array([r for _, r in robot_spheres], float)
        self.spheres = [o for o in obstacles if isinstance(o, Sphere)]
        self.boxes = [o for o in obstacles if isinstance(o, Box)]
        if len(self.spheres) + len(self.boxes) != len(obstacles):
            raise TypeError("obstacles must be Sphere or Box")
        self._sc = np.array([s.center for s in self.spheres], float).reshape(-1, 3)
        self._sr = np.array([s.radius for s in self.spheres], float)
        self._blo = np.array([b.lo for b in self.boxes], float).reshape(-1, 3)
        self._bhi = np.array([b.hi for b in self.boxes], float).reshape(-1, 3)
        # all obstacles in one array, spheres first (row order): a sphere is lo = hi = centre
        self._olo = np.concatenate((self._sc, self._blo))
        self._ohi = np.concatenate((self._sc, self._bhi))
        self._r = np.concatenate((self._sr, np.zeros(len(self.boxes))))
        self._is_box = np.r_[np.zeros(len(self.spheres), bool), np.ones(len(self.boxes), bool)]
        self.k1, self.k2 = float(k1), float(k2)
        self.n_obstacles = len(obstacles)
        self.size = len(self.points) * self.n_obstacles
        self.name = name
        self._any_box = bool(self._is_box.any())
        self._rr = self._r[None, :] + self.radii[:, None]  # (S,K) sphere + obstacle radii
        self._cb = np.array([-(self.k1 + self.k2), -1.0])
        self._slot_src: dict[str, int] | None = None  # the slot map _idx was made for
        self._idx = np.zeros(0, dtype=np.intp)

    def _distances(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clearances h (S,K) = distance to each obstacle - sphere radius, and unit normals."""
        P = p[:, None, :]
        diff = P - np.minimum(np.maximum(P, self._olo), self._ohi) if self._any_box else P - self._olo
        dist = np.sqrt(np.add.reduce(diff * diff, axis=2))
        if not dist.all():  # a point on a box or at a sphere centre: the general signed distance
            d, n = obstacle_distance(p, self._olo, self._ohi, self._r, self._is_box)
            d -= self.radii[:, None]
            return d, n
        n = diff / dist[..., None]
        dist -= self._rr
        return dist, n

    def values(self, t: StateView) -> np.ndarray:
        p = np.array([t.frames[k].p for k in self.points])
        return self._distances(p)[0].ravel()

    def _index(self, t: Terms) -> np.ndarray:
        """Slots of the spheres' points in t's stacked arrays (cached per slot map)."""
        if t.slot is not self._slot_src:
            self._idx = t.points(self.points)
            self._slot_src = t.slot
        return self._idx

    def fill(self, t: Terms, A: np.ndarray, b: np.ndarray, h: np.ndarray) -> None:
        idx = self._index(t)
        d, n = self._distances(t.P[idx])  # (S,K), (S,K,3)
        h[:] = d.ravel()
        R = np.matmul(n, t.K[idx, :3]).reshape(self.size, -1)  # rows [n^T J_s | n^T v_s | n^T a0_s]
        nv = A.shape[1]
        A[:] = R[:, :nv]
        # b = -n^T a0 - (k1 + k2) n^T v - k1 k2 h
        np.matmul(R[:, nv:], self._cb, out=b)
        b -= (self.k1 * self.k2) * h

    def row_names(self) -> list[str]:
        obs = [f"sphere{i}" for i in range(len(self.spheres))] + [f"box{i}" for i in range(len(self.boxes))]
        return [f"{self.name}:{p}|{o}" for p in self.points for o in obs]
