"""Dwell certificate: a sound pass verdict for the filter calls that follow a full evaluation,
without M^-1, frame Jacobians or rows (docs/qp_filter.md, "Dwell certificate").

Applies when every barrier is a joint limit (state-affine rows, `Barrier.affine`) or an
`EESpeedLimit` (the lab set of `policy.motion`). At a full evaluation the filter anchors the
certificate at (q0, dq0) with the exact point velocities v0 (the V column of K). At each of
the next `max_calls` calls, with the state inside the envelope |q - q0| <= q_radius,
|dq - dq0| <= dq_radius (inf-norms, one comparison), it evaluates the command's exact
ddq = M^-1 (u - bias) by one ABA pass and then
- joint rows: their exact margins (the same product W [q; dq; ddq] + c the direct pass
  test uses);
- speed rows (h_eff = s_eff^2 - |s|^2, margin -2 s^T (J ddq + a0) + k h_eff): the lower bound
  k (s_eff^2 - V^2) - 2 V G with |s| <= V and |J ddq + a0| <= G from q-independent
  kinematic bounds of the serial revolute chain (`ReachBound`):
      |J(q) x| <= r . |x|,   |J(q) - J(q0)| x| <= |q - q0| . (C |x|),   |a0| <= |dq| . (C |dq|),
  so V = |s0| + r . |dq - dq0| + |q - q0| . (C |dq0|),  G = r . |ddq| + |dq| . (C |dq|).
If every margin (bound) is >= `safety` x delta_bar, where delta_bar >= the pass test's own
rounding margin delta, the full filter's pass test would pass too, so the call returns u
with status pass (path "certified dwell"). Otherwise (or outside the envelope, or after
max_calls) the caller runs the full filter, which re-anchors. A non-finite input never gets
here (the caller brakes first).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from qp_filter.barriers.base import Barrier
from qp_filter.barriers.ee_speed import EESpeedLimit
from qp_filter.model import RobotModel


@dataclass(frozen=True)
class ReachBound:
    """q-independent bounds on one point's Jacobian (linear or angular rows) on a serial chain
    of revolute joints: |column k of J(q)| <= r[k] and |d column k / d q_j| <= C[j, k].

    Linear: column k is z_k x (p - o_k), so r[k] = the sum of the link lengths from joint k
    to the point. d/dq_j rotates it rigidly for j < k (norm <= r[k]) and moves p for j >= k
    (z_k x (z_j x (p - o_j)), norm <= r[j]). Angular: column k is z_k (r = 1), d/dq_j is
    z_j x z_k for j < k (norm <= 1) and 0 for j >= k. Joints off the chain: r = 0, C = 0."""

    r: np.ndarray
    C: np.ndarray

    @classmethod
    def of_point(cls, model: RobotModel, point: str, angular: bool) -> ReachBound:
        idx, lengths, offset = model.point_chain(point)
        n = model.nv
        r, C = np.zeros(n), np.zeros((n, n))
        for i, k in enumerate(idx):
            r[k] = 1.0 if angular else sum(lengths[i:]) + offset
        for a, j in enumerate(idx):
            for b, k in enumerate(idx):
                if angular:
                    C[j, k] = 1.0 if a < b else 0.0
                else:
                    C[j, k] = r[k] if a < b else r[j]
        return cls(r, C)


@dataclass
class _SpeedCert:
    """One speed barrier's bounds and its anchor: |s0| and g0 = [C |dq0|; r] (so that
    V = |s0| + g0 . |[q; dq] - [q0; dq0]|)."""

    bar: EESpeedLimit
    slot: int
    bound: ReachBound
    s0: float = 0.0
    g0: np.ndarray | None = None


class DwellCertificate:
    """The certificate of one filter (its barriers, model and joint-row product)."""

    def __init__(self, model: RobotModel, W: np.ndarray | None, c: np.ndarray | None,
                 speeds: list[_SpeedCert], umax: float, max_calls: int, q_radius: float,
                 dq_radius: float, safety: float) -> None:
        self.model, self.W, self.c, self.speeds = model, W, c, speeds
        self.n = model.nv
        self.max_calls = int(max_calls)
        self.radius = np.r_[np.full(self.n, float(q_radius)), np.full(self.n, float(dq_radius))]
        self.safety = float(safety)
        self.umax = float(umax)  # the filter's largest |torque bound| (N m)
        self._z0: np.ndarray | None = None
        self._left = 0
        self._zz = np.zeros(3 * self.n)
        self._w = np.zeros(2 * self.n)
        self._inv_arm = np.inf
        self.stats = {"anchored": 0, "certified": 0, "outside": 0, "refused": 0, "expired": 0}

    @classmethod
    def build(cls, model: RobotModel, barriers: Sequence[Barrier], slot: dict[str, int],
              W: np.ndarray | None, c: np.ndarray | None, umax: float, max_calls: int = 25, q_radius: float = 0.05,
              dq_radius: float = 0.5, safety: float = 10.0) -> DwellCertificate | None:
        """None when some barrier cannot be certified (not affine and not an EESpeedLimit), the
        model has no positive armature (delta_bar needs |M^-1|max <= 1 / min armature), or a
        speed point's chain is not serial-revolute."""
        if not max_calls >= 1:
            raise ValueError(f"max_calls must be >= 1, got {max_calls}")
        arm = np.asarray(model.pin_model.armature, float)
        if arm.shape != (model.nv,) or not float(arm.min()) > 0.0:
            return None
        speeds: list[_SpeedCert] = []
        for b in barriers:
            if b.affine() is not None:
                continue
            if type(b) is not EESpeedLimit:
                return None
            try:
                bound = ReachBound.of_point(model, b.point, b.angular)
            except ValueError:
                return None
            speeds.append(_SpeedCert(b, slot[b.point], bound))
        return cls(model, W, c, speeds, umax, max_calls, q_radius, dq_radius, safety)

    def invalidate(self) -> None:
        self._z0, self._left = None, 0

    def anchor(self, q: np.ndarray, dq: np.ndarray, K: np.ndarray) -> None:
        """Start a window at the fully evaluated state (q, dq) with its frame terms K."""
        if not (np.isfinite(K).all() and np.isfinite(q).all() and np.isfinite(dq).all()):
            self.invalidate()
            return
        n = self.n
        adq = np.abs(dq)
        for sc in self.speeds:
            rows = slice(3, 6) if sc.bar.angular else slice(0, 3)
            sc.s0 = float(np.linalg.norm(K[sc.slot, rows, n]))
            sc.g0 = np.r_[sc.bound.C @ adq, sc.bound.r]
        arm_min = float(np.min(self.model.pin_model.armature))
        if not arm_min > 0.0:  # the armature was changed since `build`: no bound on M^-1
            self.invalidate()
            return
        # |M^-1|max <= 1 / min armature: M = M_rigid (PSD) + diag(armature) >= min(armature) I
        self._inv_arm = 1.0 / arm_min
        self._z0 = np.concatenate((q, dq))
        self._left = self.max_calls
        self.stats["anchored"] += 1

    def certify(self, q: np.ndarray, dq: np.ndarray, u: np.ndarray, x: np.ndarray) -> float | None:
        """min h (exact joint values, speed values bounded below) when the call is certified
        to pass, else None. x = [q; dq] (a view the caller already has); u in the torque box
        and finite inputs are the caller's duty."""
        z0 = self._z0
        if z0 is None:
            return None
        if self._left <= 0:
            self.stats["expired"] += 1
            self.invalidate()
            return None
        w = self._w
        np.subtract(x, z0, out=w)
        np.abs(w, out=w)
        if not (w <= self.radius).all():
            self.stats["outside"] += 1
            self.invalidate()
            return None
        self._left -= 1
        ddq, bias = self.model.acceleration(q, dq, u)
        worst, bmax, hmin = self._margins(q, dq, ddq, w)
        delta_bar = 1e-9 * (1.0 + bmax + (self.umax + float(np.abs(bias).max())) * self._inv_arm)
        if not worst >= self.safety * delta_bar:  # NaN fails too
            self.stats["refused"] += 1
            return None
        self.stats["certified"] += 1
        return hmin

    def _margins(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                 w: np.ndarray) -> tuple[float, float, float]:
        """(smallest margin or margin bound, max |b| bound, min h or its bound) over all rows."""
        worst, bmax, hmin = np.inf, 0.0, np.inf
        if self.W is not None and self.c is not None:
            z = self._zz
            np.concatenate((q, dq, ddq), out=z)
            y = self.W @ z
            y += self.c
            k = y.shape[0] // 3
            worst, hmin, bmax = float(y[2 * k:].min()), float(y[:k].min()), float(np.abs(y).max())
        if self.speeds:
            adq, add = np.abs(dq), np.abs(ddq)
            for sc in self.speeds:
                assert sc.g0 is not None
                bar, rb = sc.bar, sc.bound
                V = sc.s0 + float(sc.g0 @ w)
                A0 = float(adq @ (rb.C @ adq))
                G = float(rb.r @ add) + A0
                worst = min(worst, bar.k * (bar.s_eff2 - V * V) - 2.0 * V * G)
                bmax = max(bmax, 2.0 * V * A0 + bar.k * (bar.s_eff2 + V * V))
                hmin = min(hmin, bar.max_speed ** 2 - V * V)
        return worst, bmax, hmin
