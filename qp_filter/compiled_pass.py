"""The certified pass test in one compiled call, for joint limits and speed caps (the barrier
set `policy.motion` installs in the robosuite lab tasks).

Why: inside a robosuite env step the numpy pass test (or the dwell certificate's call) is
~25-45 Python-level numpy and Pinocchio calls, each 1.5-20 us with the caches cold between
MuJoCo substeps, so the filter took 14-20 % of an env step (docs/qp_filter.md).
`CompiledPassTest` runs the direct pass test of `CBFQPFilter._nominal_passes` as one numba
call (`pass_kernel.certify`), on the filter's own model (the Pinocchio model's chain data,
inertias with the lumped payload, armature, damping):

- ddq = M^-1 (u - bias) by the articulated body algorithm (`pass_kernel.aba`, what
  `pinocchio.aba` computes; agreement with the filter's M^-1 (u - bias) is tested);
- joint rows: their exact [h; b; margin] = W [q; dq; ddq] + c (the filter's affine rows);
- speed rows: the point's velocity s and classical acceleration J ddq + a0 from the same
  recursion, margin -2 s^T (J ddq + a0) + k h_eff, exact as in `EESpeedLimit.nominal`.

Verdict: every margin >= safety x delta_bar (safety 10), with delta_bar >= the pass test's
own delta = 1e-9 (1 + |b| + |M^-1|max (tau_max + |bias|)) bounded without M^-1 or the bias:
|M^-1|max <= 1 / min armature, |bias| = |u - M ddq| <= tau_max + m_max |ddq|_1
(`dwell.mass_bound`), |b| of a speed row <= 2 |s| (|J ddq + a0| + sum_k r_k |ddq_k|) + k |h_eff|.
The margins are the pass test's margins computed by another exact recursion, so they differ
by rounding (~1e-13) far below 9 delta_bar; a pass here is then a pass of the full test, so
u_ref is the QP's optimum and is returned (path "compiled pass test", min_barrier exact).
Anything else (a margin below the threshold, NaN, a non-finite input, an out-of-box command
without saturation, a non-float64 input) goes to the numpy path, which decides as before.
Built only when every barrier is a joint limit or an `EESpeedLimit`, the model has positive
armature, is a serial chain of axis-aligned revolute joints, and numba imports (a robosuite
dependency); otherwise None. Speed parameters are read at each call (each `EESpeedLimit` mirrors
them into the kernel's parameters, `EESpeedLimit.mirror`). The chain data is a copy, tagged
with the model's `version`: the filter rebuilds it at the first call after `set_armature`,
`attach_payload`, `add_point` or a damping assignment (edits of `pin_model` itself must call
`model.changed()`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from qp_filter.barriers.base import Barrier
from qp_filter.barriers.ee_speed import EESpeedLimit
from qp_filter.chain import SerialChain
from qp_filter.dwell import ReachBound, mass_bound
from qp_filter.model import RobotModel

SAFETY = 10.0


class CompiledPassTest:
    """`kernel(q, dq, u, *kargs)` -> (code, min h) with `ub` the compared command; codes as in
    `pass_kernel` (CERTIFIED = 0, REFUSED = 1, NOT_APPLICABLE = 2)."""

    CERTIFIED, REFUSED, NOT_APPLICABLE = 0, 1, 2

    def __init__(self, kernel: Callable[..., tuple[int, float]], kargs: tuple[np.ndarray, ...],
                 speeds: list[EESpeedLimit], SP: np.ndarray, ub: np.ndarray) -> None:
        self.kernel, self.kargs, self.speeds, self.SP, self.ub = kernel, kargs, speeds, SP, ub
        self.version = -1  # the model version this copy was made from (`build` sets it)
        self._rows = [SP[i, 5:8] for i in range(len(speeds))]
        for b, row in zip(speeds, self._rows, strict=True):  # (s_max, s_eff^2, k) live in the kernel's parameters
            b.mirror(row)

    def release(self) -> None:
        """Detach from the speed barriers (before this copy is replaced)."""
        for b, row in zip(self.speeds, self._rows, strict=True):
            b.unmirror(row)

    @classmethod
    def build(cls, model: RobotModel, barriers: Sequence[Barrier], W: np.ndarray | None, c: np.ndarray | None,
              lo: np.ndarray, hi: np.ndarray, saturate: bool) -> CompiledPassTest | None:
        """None when the set, the model or the environment does not allow it (module docstring)."""
        speeds = _speed_barriers(barriers)
        arm = np.asarray(model.pin_model.armature, float)
        if speeds is None or arm.shape != (model.nv,) or not arm.min() > 0.0:
            return None
        chain = SerialChain.of(model)
        if chain is None:
            return None
        try:
            from qp_filter import pass_kernel  # lazy: numba (~0.4 s; a robosuite dependency)
        except ImportError:
            return None
        n = model.nv
        SP = _speed_table(model, speeds, pass_kernel.SP_FIXED)
        consts = np.array([1.0 / arm.min(), float(np.abs(np.r_[lo, hi]).max()), mass_bound(model), SAFETY,
                           1.0 if saturate else 0.0])
        parts = (chain.R_p, chain.p_p, chain.I6, chain.armature, model.damping, lo, hi, chain.gravity)
        Wk = np.zeros((0, 3 * n)) if W is None else np.asarray(W, float)
        ck = np.zeros(0) if c is None else np.asarray(c, float)
        P, I = pass_kernel.pack(parts, chain.axis, consts, Wk, ck, SP)
        S = pass_kernel.scratch(n)
        sp_view = P[P.size - SP.size:].reshape(SP.shape)  # the packed copy the kernel reads
        out = cls(pass_kernel.certify, (P, I, S), speeds, sp_view, S[:n])
        out.version = model.version
        return out

    def __call__(self, q: np.ndarray, dq: np.ndarray, u: np.ndarray) -> tuple[int, float]:
        """(code, min h) for (q, dq, u); `ub` then holds the compared command."""
        code, h = self.kernel(q, dq, u, *self.kargs)
        return int(code), float(h)


def _speed_barriers(barriers: Sequence[Barrier]) -> list[EESpeedLimit] | None:
    """The non-affine barriers when all are `EESpeedLimit`s, else None."""
    out: list[EESpeedLimit] = []
    for b in barriers:
        if b.affine() is not None:
            continue
        if type(b) is not EESpeedLimit:
            return None
        assert isinstance(b, EESpeedLimit)
        out.append(b)
    return out


def _speed_table(model: RobotModel, speeds: list[EESpeedLimit], fixed: int) -> np.ndarray:
    """One row per speed barrier: its point's joint and offset, angular flag, the parameters
    (filled by the barrier's mirror) and the point's reach bound r_k (`dwell.ReachBound`)."""
    SP = np.zeros((len(speeds), fixed + model.nv))
    for i, b in enumerate(speeds):
        j, r = model.point_placement(b.point)
        SP[i, 0], SP[i, 1:4], SP[i, 4] = j, r, float(b.angular)
        SP[i, 5:8] = (b.max_speed, b.s_eff2, b.k)
        SP[i, fixed:] = ReachBound.of_point(model, b.point, b.angular).r
    return SP
