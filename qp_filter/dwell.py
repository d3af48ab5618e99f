"""Dwell certificate: a sound pass verdict for the filter calls that follow a full evaluation,
without M^-1, frame Jacobians or rows (docs/qp_filter.md, "Dwell certificate").

Applies when every barrier is a joint limit (state-affine rows, `Barrier.affine`) or an
`EESpeedLimit` (the lab set of `policy.motion`). At a full evaluation the filter anchors the
certificate at (q0, dq0) with the speed points' Jacobians J(q0) (from K). At each of
the next `max_calls` calls, with the state inside the envelope |[q; dq] - [q0; dq0]|inf <=
`radius` (one comparison), it evaluates the command's exact
ddq = M^-1 (u - bias) by one ABA pass and then
- joint rows: their exact margins (the same product W [q; dq; ddq] + c the direct pass
  test uses);
- speed rows (h_eff = s_eff^2 - |s|^2, margin -2 s^T (J ddq + a0) + k h_eff): the lower bound
  k (s_eff^2 - V^2) - 2 V G with |s| <= V and |J ddq + a0| <= G from q-independent
  kinematic bounds of the serial revolute chain (`ReachBound`):
      |J(q) x| <= r . |x|,   |(J(q) - J(q0)) x| <= |q - q0| . (C |x|),   |a0| <= |dq| . (C |dq|),
  so |s| = |J(q) dq| <= V = |J(q0) dq| + |q - q0|inf 1^T C |dq| and |J ddq + a0| <= G =
  |J(q0) ddq| + |q - q0|inf 1^T C |ddq| + |dq| . (C |dq|), with J(q0) stored at the anchor.
If every margin (bound) is >= `safety` x delta_bar, where delta_bar >= the pass test's own
rounding margin delta, the full filter's pass test would pass too, so the call returns u
with status pass (path "certified dwell"). Otherwise (or outside the envelope, or after
max_calls) the caller runs the full filter, which re-anchors. A non-finite input never gets
here (the caller brakes first). The rounding scale delta_bar needs no M^-1 or bias:
|M^-1|max <= 1 / min armature (M = M_rigid + diag(armature), M_rigid PSD), |bias| =
|u - M ddq| <= u_max + m_max |ddq|_1 (`mass_bound`), and the joint rows' |h|, |b| over the
envelope from the anchor's values and their Lipschitz constant. min_barrier on this path is a
lower bound of min h (anchor's joint h minus its Lipschitz change over the envelope, speed
h >= s_max^2 - V^2), not the exact value.
"""

from __future__ import annotations

import math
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


def mass_bound(model: RobotModel) -> float:
    """A q-independent bound on every entry of M(q) (kg m^2), revolute joints:
    M_jj = armature_j + sum over the bodies l below joint j of z_j^T I_l z_j + m_l |z_j x (c_l - o_j)|^2
         <= armature_j + sum_l (lambda_max(I_l) + m_l (d(j, l) + |c_l|)^2),
    with d(j, l) the sum of the joint-placement lengths from joint j down to joint l and c_l
    the body's centre of mass in joint l's frame; |M_jk| <= sqrt(M_jj M_kk) (M is SPD)."""
    m = model.pin_model
    arm = np.asarray(m.armature, float)
    best = 0.0
    for j in range(1, m.njoints):
        total = float(arm[m.joints[j].idx_v])
        for ll in m.subtrees[j]:
            d, i = 0.0, int(ll)
            while i != j:
                d += float(np.linalg.norm(m.jointPlacements[i].translation))
                i = int(m.parents[i])
            inert = m.inertias[ll]
            lam = float(np.linalg.eigvalsh(np.asarray(inert.inertia)).max())
            total += lam + float(inert.mass) * (d + float(np.linalg.norm(inert.lever))) ** 2
        best = max(best, total)
    return best


@dataclass
class _SpeedCert:
    """One speed barrier's bounds and where its quantities sit in the fused product."""

    bar: EESpeedLimit
    slot: int
    bound: ReachBound
    row: int = 0  # out[row:] = J(q0) dq (3), J(q0) ddq (3), 1^T C |dq|, 1^T C |ddq|, C |dq| (n)


class DwellCertificate:
    """The certificate of one filter: its joint-row product, speed bounds and model.

    One product per call: out = B z with z = [q; dq; ddq; 1; |dq|; |ddq|; w] (w = |x - x0|, 2n),
    whose rows are the joint rows' margins A ddq - b = W_m [q; dq; ddq] + c_m, per speed barrier
    J(q0) dq and J(q0) ddq (rewritten at each anchor), 1^T C |dq|, 1^T C |ddq| and C |dq|, and last
    sum |ddq|. `z[:3n]` doubles as the filter's [q; dq; u] finiteness buffer."""

    def __init__(self, model: RobotModel, W: np.ndarray | None, c: np.ndarray | None,
                 speeds: list[_SpeedCert], umax: float, max_calls: int, radius: float,
                 safety: float) -> None:
        n = self.n = model.nv
        self.model, self.speeds = model, speeds
        self.max_calls, self.radius, self.safety = int(max_calls), float(radius), float(safety)
        self.umax = float(umax)  # the filter's largest |torque bound| (N m)
        self.m_max = mass_bound(model)
        self.k = 0 if W is None else W.shape[0] // 3
        self.B = self._layout(W, c)
        self._hb = None if W is None or c is None else (W[:2 * self.k, :2 * n], c[:2 * self.k])
        # Lipschitz constant (inf-norms) of [h; b] in x, and max row |A|_1 of the joint rows
        self._lip = 0.0 if self._hb is None else float(np.abs(self._hb[0]).sum(axis=1).max())
        self._arow = 0.0 if W is None else float(np.abs(W[2 * self.k:, 2 * n:]).sum(axis=1).max())
        self.z = np.zeros(7 * n + 1)
        self.z[3 * n] = 1.0
        self._x0: np.ndarray | None = None
        self._left = 0
        self._inv_arm, self._bwin, self._hwin = np.inf, np.inf, -np.inf
        self.stats = {"anchored": 0, "certified": 0, "outside": 0, "refused": 0, "expired": 0}

    def _layout(self, W: np.ndarray | None, c: np.ndarray | None) -> np.ndarray:
        """B: the joint margin rows, then per speed barrier its n + 2 rows, then sum |ddq|."""
        n, k = self.n, self.k
        B = np.zeros((k + len(self.speeds) * (n + 8) + 1, 7 * n + 1))
        if W is not None and c is not None:
            B[:k, :3 * n], B[:k, 3 * n] = W[2 * k:], c[2 * k:]
        row = k
        for sc in self.speeds:
            sc.row = row
            csum = sc.bound.C.sum(axis=0)
            B[row + 6, 3 * n + 1:4 * n + 1] = csum
            B[row + 7, 4 * n + 1:5 * n + 1] = csum
            B[row + 8:row + 8 + n, 3 * n + 1:4 * n + 1] = sc.bound.C
            row += n + 8
        B[row, 4 * n + 1:5 * n + 1] = 1.0
        return B

    @classmethod
    def build(cls, model: RobotModel, barriers: Sequence[Barrier], slot: dict[str, int],
              W: np.ndarray | None, c: np.ndarray | None, umax: float, max_calls: int = 100,
              radius: float = 0.2, safety: float = 10.0) -> DwellCertificate | None:
        """None when some barrier cannot be certified (not affine and not an EESpeedLimit), the
        model has no positive armature (delta_bar needs |M^-1|max <= 1 / min armature), or a
        speed point's chain is not serial-revolute."""
        if not (max_calls >= 1 and radius > 0 and safety >= 1):
            raise ValueError(f"need max_calls >= 1, radius > 0, safety >= 1; got {max_calls}, {radius}, {safety}")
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
        return cls(model, W, c, speeds, umax, max_calls, radius, safety)

    def invalidate(self) -> None:
        """End the window: the next call is evaluated in full (and re-anchors)."""
        self._x0, self._left = None, 0

    def anchor(self, q: np.ndarray, dq: np.ndarray, K: np.ndarray) -> None:
        """Start a window at the fully evaluated state (q, dq) with its frame terms K."""
        arm_min = float(np.min(self.model.pin_model.armature))
        if not (arm_min > 0.0 and np.isfinite(K).all() and np.isfinite(q).all() and np.isfinite(dq).all()):
            self.invalidate()
            return
        # |M^-1|max <= 1 / min armature: M = M_rigid (PSD) + diag(armature) >= min(armature) I
        self._inv_arm = 1.0 / arm_min
        n, B = self.n, self.B
        for sc in self.speeds:
            rows = slice(3, 6) if sc.bar.angular else slice(0, 3)
            B[sc.row:sc.row + 3, n:2 * n] = K[sc.slot, rows, :n]  # J(q0) on dq
            B[sc.row + 3:sc.row + 6, 2 * n:3 * n] = K[sc.slot, rows, :n]  # J(q0) on ddq
        x0 = self._x0 = np.concatenate((q, dq))
        self._bwin, self._hwin = 0.0, np.inf
        if self._hb is not None:  # |h|, |b| <= anchor's + lip * radius inside the envelope
            hb = self._hb[0] @ x0 + self._hb[1]
            self._bwin = float(np.abs(hb).max()) + self._lip * self.radius
            self._hwin = float(hb[:self.k].min()) - self._lip * self.radius
        self._left = self.max_calls
        self.stats["anchored"] += 1

    def certify(self, q: np.ndarray, dq: np.ndarray, u: np.ndarray) -> float | None:
        """A lower bound of min h when the call is certified to pass, else None. Expects
        z[:2n] = [q; dq] (the filter's finiteness check writes it), u in the torque box and
        finite inputs (the caller's duty)."""
        x0 = self._x0
        if x0 is None:
            return None
        if self._left <= 0:
            self.stats["expired"] += 1
            self.invalidate()
            return None
        n, z = self.n, self.z
        w = z[5 * n + 1:]
        np.subtract(z[:2 * n], x0, out=w)
        np.abs(w, out=w)
        wmax = float(w.max())
        if not wmax <= self.radius:  # a jump (reset, teleport) or drift: re-anchor
            self.stats["outside"] += 1
            self.invalidate()
            return None
        self._left -= 1
        z[2 * n:3 * n] = self.model.acceleration(q, dq, u)
        np.abs(z[n:3 * n], out=z[3 * n + 1:5 * n + 1])
        out = self.B @ z
        worst, bmax, hmin = self._margins(out, float(w[:n].max()))
        # the pass test's delta <= delta_bar: |b| <= bmax, |M^-1|max <= 1 / min armature,
        # |bias| = |u - M ddq| <= umax + m_max sum |ddq|
        bias_max = self.umax + self.m_max * float(out[-1])
        delta_bar = 1e-9 * (1.0 + bmax + (self.umax + bias_max) * self._inv_arm)
        if not worst >= self.safety * delta_bar:  # NaN fails too
            self.stats["refused"] += 1
            return None
        self.stats["certified"] += 1
        return hmin

    def _margins(self, out: np.ndarray, wq: float) -> tuple[float, float, float]:
        """From out = B z and wq = |q - q0|inf: (smallest margin or margin bound, max |b|
        bound, min h bound).
        Joint rows: exact margins; |A ddq - b| <= |A|_1 |ddq|inf + |b|. Speed row: margin >=
        k (s_eff^2 - V^2) - 2 V G (module docstring), A0 = |dq| . C |dq| >= |a0|, and
        |b| = |2 s^T a0 - k h_eff| <= 2 V A0 + k (s_eff^2 + V^2)."""
        k, n = self.k, self.n
        sum_ddq = float(out[-1])
        worst = float(out[:k].min()) if k else np.inf
        bmax, hmin = self._bwin + self._arow * sum_ddq, self._hwin
        adq = self.z[3 * n + 1:4 * n + 1]
        for sc in self.speeds:
            bar, i = sc.bar, sc.row
            s0, s1, s2, a0, a1, a2, cdq, cddq = out[i:i + 8].tolist()
            V = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2) + wq * cdq
            A0 = float(adq @ out[i + 8:i + 8 + n])
            G = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2) + wq * cddq + A0
            m = bar.k * (bar.s_eff2 - V * V) - 2.0 * V * G
            worst = m if (m != m or m < worst) else worst  # keeps a NaN (min(x, nan) is x)
            bb = 2.0 * V * A0 + bar.k * (bar.s_eff2 + V * V)
            bmax = bb if (bb != bb or bb > bmax) else bmax
            hmin = min(hmin, bar.max_speed ** 2 - V * V)
        return worst, bmax, hmin
