"""End-effector speed limits (linear m/s or angular rad/s) as first-order CBFs.

Pour-speed / spill limits while holding an open container:
    h = s_max^2 - |v|^2,  hd = -2 v^T (J ddq + a0)  >= -k h
    <=>  -2 v^T J ddq >= 2 v^T a0 - k h
with J, a0 the linear (angular) rows of the point's Jacobian and drift acceleration.
At v = 0 the row vanishes and the condition reads 0 >= -k h (true inside the set).
Zero-order hold: over a step dt the exact change of h has the extra term -dt^2 |a|^2, which
with a wrist's large accelerations eats into the limit; the rows therefore enforce the limit
backed off by the fraction `backoff` (h_eff = ((1 - backoff) s_max)^2 - |v|^2), while
`values` reports h against the true limit.
"""

from __future__ import annotations

import numpy as np

from qp_filter.barriers.base import Barrier
from qp_filter.terms import StateView, Terms


_PARAMS = ("max_speed", "s_eff2", "k")


class EESpeedLimit(Barrier):
    direct_nominal = True
    _mirrors: list[np.ndarray]

    def __init__(self, point: str, max_speed: float, k: float = 20.0, angular: bool = False,
                 backoff: float = 0.05) -> None:
        if max_speed <= 0 or not 0.0 <= backoff < 1.0:
            raise ValueError("speed limit must be positive and backoff in [0, 1)")
        self.s_eff2 = ((1.0 - backoff) * max_speed) ** 2
        self.point, self.frames = point, (point,)
        self.max_speed, self.k, self.angular = float(max_speed), float(k), bool(angular)
        self.size = 1
        self.name = "ee_angular_speed" if angular else "ee_speed"
        self._sl = slice(3, 6) if angular else slice(0, 3)

    def __setattr__(self, name: str, value: object) -> None:
        """Attributes as usual; a change of max_speed, s_eff2 or k is also written into every
        registered mirror (`mirror`), so compiled kernels read the live parameters."""
        object.__setattr__(self, name, value)
        if name in _PARAMS:
            for target in self.__dict__.get("_mirrors", ()):
                self._write(target)

    def mirror(self, target: np.ndarray) -> None:
        """Keep target (3 floats) = (max_speed, s_eff2, k) from now on."""
        if "_mirrors" not in self.__dict__:
            object.__setattr__(self, "_mirrors", [])
        self._mirrors.append(target)
        self._write(target)

    def unmirror(self, target: np.ndarray) -> None:
        """Stop updating target (the same array object `mirror` got)."""
        self._mirrors[:] = [t for t in self.__dict__.get("_mirrors", ()) if t is not target]

    def _write(self, target: np.ndarray) -> None:
        d = self.__dict__
        if all(p in d for p in _PARAMS):
            target[:] = (d["max_speed"], d["s_eff2"], d["k"])

    def values(self, t: StateView) -> np.ndarray:
        f = t.frames[self.point]
        s = f.w if self.angular else f.v
        return np.array([self.max_speed ** 2 - float(s @ s)])

    def fill(self, t: Terms, A: np.ndarray, b: np.ndarray, h: np.ndarray) -> None:
        K = t.K[t.slot[self.point], self._sl]  # [J | s | a0] rows of the linear or angular part
        nv = A.shape[1]
        r = K[:, nv] @ K  # [s^T J | s^T s | s^T a0]
        ss, sa = r[nv:].tolist()
        h[0] = self.max_speed ** 2 - ss
        np.multiply(r[:nv], -2.0, out=A[0])
        b[0] = 2.0 * sa - self.k * (self.s_eff2 - ss)

    def nominal(self, t: Terms, ddq: np.ndarray, h: np.ndarray, m: np.ndarray) -> float:
        """The row's margin at ddq, -2 s^T (J ddq + a0) + k h_eff, from one product s^T [J | s | a0]."""
        K = t.K[t.slot[self.point], self._sl]
        nv = ddq.shape[0]
        r = K[:, nv] @ K  # [s^T J | s^T s | s^T a0]
        ss, sa0 = r[nv:].tolist()
        b0 = 2.0 * sa0 - self.k * (self.s_eff2 - ss)
        h[0] = self.max_speed ** 2 - ss
        m[0] = -2.0 * float(r[:nv] @ ddq) - b0
        return abs(b0)

    def row_names(self) -> list[str]:
        return [f"{self.name}:{self.point}"]
