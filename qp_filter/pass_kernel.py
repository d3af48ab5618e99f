"""The certified pass test of the lab barrier set in one compiled call (numba): input checks,
forward dynamics, the grasp point's motion and every row's exact margin.

Inside a robosuite env step the pass test was ~45 small numpy and Pinocchio calls (the dwell
certificate ~25 plus `pin.aba`), each 1.5-20 us with the caches cold between MuJoCo substeps
(docs/qp_filter.md). `certify(q, dq, u, P, I, S)` does the same arithmetic as the direct pass
test (`CBFQPFilter._nominal_passes` for joint limits and `EESpeedLimit` rows) in one call:
- ddq = M^-1 (tau - nle) by the articulated body algorithm (`aba_kernel.aba_flat`, what
  `pinocchio.aba` computes, with armature), tau = u - D dq;
- the speed points' velocity and classical acceleration J ddq + a0 (LOCAL_WORLD_ALIGNED) from
  the same recursion's body velocities and accelerations (`aba_kernel.point_motion`);
- the joint rows' [h; b; margin] = W [q; dq; ddq] + c (the filter's affine rows, W as CSR);
- the verdict: every margin >= safety x delta_bar (`compiled_pass` states the argument).
All parameters are two flat vectors (`pack`: floats P, ints I) read by offsets, and the
scratch S holds [ub; q; dq; ddq; tau; point motion (12); the ABA workspace]: no array views
beyond the five the recursion takes, no allocation.
Imported lazily (numba is a robosuite dependency, ~0.4 s to import; compiled code is cached
in `__pycache__`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit  # lazy: this whole module is imported lazily (numba, ~0.4 s)

from qp_filter.aba_kernel import aba_flat, point_motion, workspace

# numpy's error model: no ZeroDivisionError branches (D >= min armature > 0 is checked at build)
_jit = njit(cache=True, nogil=True, error_model="numpy")

# constants after the chain data in P (see `pack`)
C_INV_ARM, C_UMAX, C_MMAX, C_SAFETY, C_SAT = range(5)
CERTIFIED, REFUSED, NOT_APPLICABLE = 0, 1, 2
SP_FIXED = 8  # speed row: joint, r (3), angular, s_max, s_eff^2, k, then the reach bound r_k (n)


HEAD = 4  # I starts with n, 3k (affine rows), nnz (their nonzeros), number of speed rows


def pack(chain: tuple[np.ndarray, ...], axis: np.ndarray, consts: np.ndarray, W: np.ndarray, c: np.ndarray,
         SP: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's parameters as one float vector P and one int vector I (read by offsets,
    `_offsets`; the chain first, as `aba_kernel` reads it). chain = (R_p, p_p, I6, armature, damping, lo, hi, gravity); consts = [1 / min
    armature, max |tau bound|, m_max, safety, saturate]; the affine rows [h; b; margin] =
    W z + c go in as CSR (W's nonzeros: the joint rows touch one or two entries each); SP: one
    row per speed barrier (SP_FIXED + n)."""
    n = int(chain[3].shape[0])
    nz = [np.flatnonzero(row) for row in W]
    cols = np.concatenate(nz) if nz else np.zeros(0, dtype=np.int64)
    vals = np.concatenate([W[r, ix] for r, ix in enumerate(nz)]) if nz else np.zeros(0)
    rowptr = np.r_[0, np.cumsum([ix.size for ix in nz])].astype(np.int64)
    floats = [np.asarray(a, float).ravel() for a in (*chain, consts, c, vals, SP)]
    P = np.ascontiguousarray(np.concatenate(floats))
    I = np.r_[n, W.shape[0], cols.size, SP.shape[0], rowptr, cols, axis].astype(np.int64)
    return P, np.ascontiguousarray(I)


@_jit
def _admit(q, dq, u, ub, P, olo, ohi, sat):  # type: ignore[no-untyped-def]
    """ub[:n] <- the command the filter compares (clipped to [lo, hi] = P[olo:], P[ohi:] when
    `sat`); False when an input is not finite or (without saturation) |u| exceeds the
    symmetric box."""
    n = q.shape[0]
    for j in range(n):
        if not (math.isfinite(q[j]) and math.isfinite(dq[j]) and math.isfinite(u[j])):
            return False
        x = u[j]
        if sat:
            x = min(max(x, P[olo + j]), P[ohi + j])
        elif not abs(x) <= P[ohi + j]:
            return False
        ub[j] = x
    return True


@_jit
def _fmin(a, b):  # type: ignore[no-untyped-def]
    """min that keeps a NaN (Python's and numba's min(inf, nan) is inf: a NaN margin would vanish)."""
    if a != a or b != b:
        return math.nan
    return a if a <= b else b


@_jit
def _fmax(a, b):  # type: ignore[no-untyped-def]
    """max that keeps a NaN."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b



@_jit
def _offsets(n, k3, nnz):  # type: ignore[no-untyped-def]
    """Offsets in P (`pack`): damping, lo, hi, gravity, consts, c, vals, SP."""
    o = 52 * n + 8
    return 49 * n, 50 * n, 51 * n, 52 * n, 52 * n + 3, o, o + k3, o + k3 + nnz


@_jit
def _joint_rows(P, I, z, oz):  # type: ignore[no-untyped-def]
    """[h; b; margin] = W z + c of the k affine joint rows (W as CSR in P and I, z read from
    z[oz:]): (min margin, min h, max |.|)."""
    n, k3, nnz = I[0], I[1], I[2]
    oc, ov = _offsets(n, k3, nnz)[5:7]
    ocol = HEAD + k3 + 1
    k = k3 // 3
    worst, hmin, bmax = math.inf, math.inf, 0.0
    for r in range(k3):
        acc = P[oc + r]
        for t in range(I[HEAD + r], I[HEAD + r + 1]):
            acc += P[ov + t] * z[oz + I[ocol + t]]
        if r < k:
            hmin = _fmin(hmin, acc)
        elif r >= 2 * k:
            worst = _fmin(worst, acc)
        bmax = _fmax(bmax, abs(acc))
    return worst, hmin, bmax


@_jit
def _new_point(P, o, w):  # type: ignore[no-untyped-def]
    """Whether speed row o (offset in P, row width w) names another point than the row before."""
    return not (P[o] == P[o - w] and P[o + 1] == P[o + 1 - w] and P[o + 2] == P[o + 2 - w]
                and P[o + 3] == P[o + 3 - w])


@_jit
def _speed_rows(P, I, ws, S, n):  # type: ignore[no-untyped-def]
    """Per speed barrier (rows of SP in P): margin -2 s^T (J ddq + a0) + k (s_eff^2 - |s|^2), h =
    s_max^2 - |s|^2 and a bound of |b| = |2 s^T a0 - k h_eff| with |a0| <= |J ddq + a0| +
    sum_k r_k |ddq_k| (`dwell.ReachBound`); folded as (min margin, min h, max |b| bound). The
    point's motion goes to S[5n:5n + 12], ddq is read at S[3n:4n]."""
    worst, hmin, bmax = math.inf, math.inf, 0.0
    w = SP_FIXED + n
    osp, mo, odd = _offsets(n, I[1], I[2])[7], 5 * n, 3 * n
    for i in range(I[3]):
        o = osp + i * w
        if i == 0 or _new_point(P, o, w):  # linear and angular caps of one point share its motion
            point_motion(ws, n, int(P[o]), P[o + 1], P[o + 2], P[o + 3], P, S, mo)
        m = mo + (3 if P[o + 4] != 0.0 else 0)  # angular: [w; dw/dt], else [v_p; a_p]
        ss, sa, aa = 0.0, 0.0, 0.0
        for r in range(3):
            s, a = S[m + r], S[m + 6 + r]
            ss += s * s
            sa += s * a
            aa += a * a
        jd = 0.0
        for kk in range(n):
            jd += P[o + SP_FIXED + kk] * abs(S[odd + kk])
        smax, se2, gain = P[o + 5], P[o + 6], P[o + 7]
        worst = _fmin(worst, -2.0 * sa + gain * (se2 - ss))
        hmin = _fmin(hmin, smax * smax - ss)
        bmax = _fmax(bmax, 2.0 * math.sqrt(ss) * (math.sqrt(aa) + jd) + gain * abs(se2 - ss))
    return worst, hmin, bmax


# float64 vectors only (any stride): other inputs raise TypeError at dispatch (no compilation
# at run time) and the filter's numpy path converts and decides them
_SIG = "Tuple((int64, float64))(float64[:], float64[:], float64[:], float64[::1], int64[::1], float64[::1])"


@njit(_SIG, cache=True, nogil=True, error_model="numpy")
def certify(q, dq, u, P, I, S):  # type: ignore[no-untyped-def]
    """The compiled pass test: (code, min h); S[:n] <- the compared command. CERTIFIED when every
    row's margin at ddq = M^-1 (ub - bias) is >= safety x delta_bar, REFUSED otherwise (NaN
    included), NOT_APPLICABLE for a wrong size, a non-finite input or an out-of-box command
    without saturation (the filter's full path decides those). P, I from `pack`; S from
    `scratch(n)`."""
    n = I[0]
    if q.shape[0] != n or dq.shape[0] != n or u.shape[0] != n:
        return NOT_APPLICABLE, math.nan
    od, olo, ohi, _, oK, _, _, _ = _offsets(n, I[1], I[2])
    if not _admit(q, dq, u, S, P, olo, ohi, P[oK + C_SAT] != 0.0):
        return NOT_APPLICABLE, math.nan
    for j in range(n):
        S[n + j], S[2 * n + j] = q[j], dq[j]
        S[4 * n + j] = S[j] - P[od + j] * dq[j]  # tau = ub - D dq
    ddq, ws = S[3 * n:4 * n], S[5 * n + 12:]
    axis = I[I.shape[0] - n:]
    aba_flat(P, axis, q, dq, S[4 * n:5 * n], ddq, ws)
    worst, hmin, bmax = _joint_rows(P, I, S, n)
    w2, h2, b2 = _speed_rows(P, I, ws, S, n)
    sum_ddq = 0.0
    for j in range(n):
        sum_ddq += abs(ddq[j])
    # the pass test's delta <= delta_bar: |M^-1|max <= 1 / min armature, |bias| <= umax + m_max sum |ddq|
    delta_bar = 1e-9 * (1.0 + _fmax(bmax, b2) + (2.0 * P[oK + C_UMAX] + P[oK + C_MMAX] * sum_ddq) * P[oK + C_INV_ARM])
    ok = _fmin(worst, w2) >= P[oK + C_SAFETY] * delta_bar  # any NaN: False
    return (CERTIFIED if ok else REFUSED), _fmin(hmin, h2)


def scratch(n: int) -> np.ndarray:
    """`certify`'s scratch vector: the compared command (n), [q; dq; ddq; tau] (4n), the
    point motion (12), the ABA workspace (`aba_kernel.workspace`)."""
    return np.zeros(5 * n + 12 + workspace(n).size)
