"""The certified pass test of the lab barrier set in one compiled call (numba): input checks,
forward dynamics, the grasp point's motion and every row's exact margin.

Inside a robosuite env step the pass test was ~45 small numpy and Pinocchio calls (the dwell
certificate ~25 plus `pin.aba`), each 1.5-20 us with the caches cold between MuJoCo substeps
(docs/qp_filter.md). `certify(q, dq, u, ...)` does the same arithmetic as the direct pass test
(`CBFQPFilter._nominal_passes` for joint limits and `EESpeedLimit` rows) in one call:
- `aba`: ddq = M^-1 (tau - nle) by Featherstone's articulated body algorithm on a
  `chain.SerialChain` (local joint frames, as `pinocchio.aba` with armature), tau = u - D dq;
- the speed points' velocity and classical acceleration J ddq + a0 (LOCAL_WORLD_ALIGNED) from
  the same recursion's body velocities and accelerations;
- the joint rows' [h; b; margin] = W [q; dq; ddq] + c (the filter's affine rows);
- the verdict: every margin >= safety x delta_bar (`compiled_pass` states the argument).

Spatial vectors are (linear; angular), Pinocchio's order. liMi = (R_p Rj(q), p_p); a motion goes
parent -> child as (R^T (v - p x w); R^T w), a force child -> parent as (R f; R n + p x R f);
the base accelerates at -g, so a body's true acceleration is ABA's plus (R0^T g; 0).
Imported lazily (numba is a robosuite dependency, ~0.4 s to import; compiled code is cached
in `__pycache__`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit  # lazy: this whole module is imported lazily (numba, ~0.4 s)

# numpy's error model: no ZeroDivisionError branches (D >= min armature > 0 is checked at build)
_jit = njit(cache=True, nogil=True, error_model="numpy")

@_jit
def _joint_rotation(axis: int, q: float, Rp: np.ndarray, R: np.ndarray) -> None:
    """R <- Rp Rj(q) for a rotation by q about coordinate axis `axis` (0 x, 1 y, 2 z)."""
    c, s = math.cos(q), math.sin(q)
    a, b = (axis + 1) % 3, (axis + 2) % 3  # Rj maps e_a -> c e_a + s e_b, e_b -> -s e_a + c e_b
    for r in range(3):
        R[r, axis] = Rp[r, axis]
        R[r, a] = c * Rp[r, a] + s * Rp[r, b]
        R[r, b] = -s * Rp[r, a] + c * Rp[r, b]


@_jit
def _motion_in_child(R: np.ndarray, p: np.ndarray, m: np.ndarray, out: np.ndarray) -> None:
    """out <- (R^T (v - p x w); R^T w) for m = (v; w) given in the parent frame."""
    w0, w1, w2 = m[3], m[4], m[5]
    t0 = m[0] - (p[1] * w2 - p[2] * w1)
    t1 = m[1] - (p[2] * w0 - p[0] * w2)
    t2 = m[2] - (p[0] * w1 - p[1] * w0)
    for r in range(3):
        out[r] = R[0, r] * t0 + R[1, r] * t1 + R[2, r] * t2
        out[3 + r] = R[0, r] * w0 + R[1, r] * w1 + R[2, r] * w2


@_jit
def _force_to_parent(R: np.ndarray, p: np.ndarray, f: np.ndarray, acc: np.ndarray) -> None:
    """acc += (R f; R n + p x (R f)) for f = (f; n) given in the child frame."""
    g0 = R[0, 0] * f[0] + R[0, 1] * f[1] + R[0, 2] * f[2]
    g1 = R[1, 0] * f[0] + R[1, 1] * f[1] + R[1, 2] * f[2]
    g2 = R[2, 0] * f[0] + R[2, 1] * f[1] + R[2, 2] * f[2]
    acc[0] += g0
    acc[1] += g1
    acc[2] += g2
    for r in range(3):
        acc[3 + r] += R[r, 0] * f[3] + R[r, 1] * f[4] + R[r, 2] * f[5]
    acc[3] += p[1] * g2 - p[2] * g1
    acc[4] += p[2] * g0 - p[0] * g2
    acc[5] += p[0] * g1 - p[1] * g0


@_jit
def _congruence_add(R: np.ndarray, p: np.ndarray, Ia: np.ndarray, IA: np.ndarray, X: np.ndarray,
                    Y: np.ndarray) -> None:
    """IA += X^T Ia X with X the 6x6 parent -> child motion transform [[R^T, -R^T [p]x], [0, R^T]]
    (X, Y: 6x6 scratch)."""
    X[3:, :3] = 0.0
    for r in range(3):
        for c in range(3):
            X[r, c] = R[c, r]
            X[3 + r, 3 + c] = R[c, r]
        # -R^T [p]x, with [p]x = [[0, -p2, p1], [p2, 0, -p0], [-p1, p0, 0]]
        X[r, 3] = -(R[1, r] * p[2] - R[2, r] * p[1])
        X[r, 4] = -(R[2, r] * p[0] - R[0, r] * p[2])
        X[r, 5] = -(R[0, r] * p[1] - R[1, r] * p[0])
    for r in range(6):  # Y = Ia X (X's lower-left block is 0)
        for c in range(6):
            acc = 0.0
            for k in range(3 if c < 3 else 6):
                acc += Ia[r, k] * X[k, c]
            Y[r, c] = acc
    for r in range(6):  # IA += X^T Y
        for c in range(6):
            acc = 0.0
            for k in range(3 if r < 3 else 6):
                acc += X[k, r] * Y[k, c]
            IA[r, c] += acc


@_jit
def _cross_terms(i: int, ax: int, qd: float, v: np.ndarray, I6: np.ndarray, c: np.ndarray,
                 pA: np.ndarray, h: np.ndarray) -> None:
    """c[i] = v x (S qd) (S = e_{3+ax}) and pA[i] = v x* (I6 v) for body i's velocity v
    (h: 6 scratch)."""
    s0 = qd if ax == 0 else 0.0
    s1 = qd if ax == 1 else 0.0
    s2 = qd if ax == 2 else 0.0
    c[i, 0] = v[1] * s2 - v[2] * s1
    c[i, 1] = v[2] * s0 - v[0] * s2
    c[i, 2] = v[0] * s1 - v[1] * s0
    c[i, 3] = v[4] * s2 - v[5] * s1
    c[i, 4] = v[5] * s0 - v[3] * s2
    c[i, 5] = v[3] * s1 - v[4] * s0
    for r in range(6):
        acc = 0.0
        for k in range(6):
            acc += I6[r, k] * v[k]
        h[r] = acc
    pA[i, 0] = v[4] * h[2] - v[5] * h[1]
    pA[i, 1] = v[5] * h[0] - v[3] * h[2]
    pA[i, 2] = v[3] * h[1] - v[4] * h[0]
    pA[i, 3] = v[4] * h[5] - v[5] * h[4] + v[1] * h[2] - v[2] * h[1]
    pA[i, 4] = v[5] * h[3] - v[3] * h[5] + v[2] * h[0] - v[0] * h[2]
    pA[i, 5] = v[3] * h[4] - v[4] * h[3] + v[0] * h[1] - v[1] * h[0]


@_jit
def _forward_pass(R_p, p_p, axis, I6, q, dq, R, v, c, pA, h):  # type: ignore[no-untyped-def]
    """Pass 1: joint rotations, spatial velocities, bias accelerations c = v x S dq, and the
    bodies' bias forces pA = v x* (I v) as the initial articulated ones."""
    n = q.shape[0]
    for i in range(n):
        _joint_rotation(axis[i], q[i], R_p[i], R[i])
        if i == 0:
            v[0, :] = 0.0
        else:
            _motion_in_child(R[i], p_p[i], v[i - 1], v[i])
        v[i, 3 + axis[i]] += dq[i]
        _cross_terms(i, axis[i], dq[i], v[i], I6[i], c, pA, h)


WS_ROWS = 9 + 4 * 6 + 36 + 2 + 6 + 9  # workspace floats per joint (IA: only the first 36 used), plus 3 * 36 + 12 shared


def workspace(n: int) -> np.ndarray:
    """The scratch vector `aba` carves its arrays from (no allocation per call)."""
    return np.zeros(n * WS_ROWS + 3 * 36 + 12)


@_jit
def _carve(ws, n):  # type: ignore[no-untyped-def]
    """Views of the workspace: R, v, c, pA, U, IA, D, uu, A, R0, Ia, X, Y, pa, a."""
    R = ws[:9 * n].reshape((n, 3, 3))
    o = 9 * n
    v = ws[o:o + 6 * n].reshape((n, 6))
    c = ws[o + 6 * n:o + 12 * n].reshape((n, 6))
    pA = ws[o + 12 * n:o + 18 * n].reshape((n, 6))
    U = ws[o + 18 * n:o + 24 * n].reshape((n, 6))
    o += 24 * n
    IA = ws[o:o + 36 * n].reshape((n, 6, 6))
    o += 36 * n
    D, uu = ws[o:o + n], ws[o + n:o + 2 * n]
    A = ws[o + 2 * n:o + 8 * n].reshape((n, 6))
    R0 = ws[o + 8 * n:o + 17 * n].reshape((n, 3, 3))
    o += 17 * n
    Ia = ws[o:o + 36].reshape((6, 6))
    X = ws[o + 36:o + 72].reshape((6, 6))
    Y = ws[o + 72:o + 108].reshape((6, 6))
    return R, v, c, pA, U, IA, D, uu, A, R0, Ia, X, Y, ws[o + 108:o + 114], ws[o + 114:o + 120]


@_jit
def aba(R_p, p_p, axis, I6, armature, gravity, q, dq, tau, ddq, ws):  # type: ignore[no-untyped-def]
    """ddq <- M^-1 (tau - nle(q, dq)) on a serial chain (armature on M's diagonal); ws from
    `workspace(n)` keeps the local rotations R, body velocities v and (gravity-offset)
    accelerations A, and the world rotations R0 (`body_motion` reads them)."""
    n = q.shape[0]
    R, v, c, pA, U, IA, D, uu, A, R0, Ia, X, Y, pa, a = _carve(ws, n)
    _forward_pass(R_p, p_p, axis, I6, q, dq, R, v, c, pA, a)
    _backward_pass(R, p_p, axis, I6, armature, tau, c, IA[0], pA, U, D, uu, Ia, X, Y, pa)
    for r in range(3):
        a[r] = -gravity[r]
        a[3 + r] = 0.0
    for i in range(n):
        _motion_in_child(R[i], p_p[i], a, pa)
        k = 3 + axis[i]
        acc = uu[i]
        for r in range(6):
            pa[r] += c[i, r]
            acc -= U[i, r] * pa[r]
        ddq[i] = acc / D[i]
        pa[k] += ddq[i]
        a[:] = pa
        A[i] = pa
        _world_rotation(R0, R, i)


@_jit
def _world_rotation(R0, R, i):  # type: ignore[no-untyped-def]
    """R0[i] <- R0[i - 1] R[i] (R0[0] = R[0])."""
    if i == 0:
        R0[0] = R[0]
        return
    for r in range(3):
        for c in range(3):
            R0[i, r, c] = R0[i - 1, r, 0] * R[i, 0, c] + R0[i - 1, r, 1] * R[i, 1, c] + R0[i - 1, r, 2] * R[i, 2, c]


@_jit
def _backward_pass(R, p_p, axis, I6, armature, tau, c, IA, pA, U, D, uu, Ia, X, Y, pa):  # type: ignore[no-untyped-def]
    """Pass 2, leaf to root, with one running articulated inertia IA (6x6; a serial chain):
    U = IA S, D = S^T U + armature, u = tau - S^T pA; Ia = IA - U U^T / D and pa = pA + Ia c +
    U u / D go to the parent, whose IA = I6 + X^T Ia X."""
    n = tau.shape[0]
    IA[:, :] = I6[n - 1]
    for i in range(n - 1, -1, -1):
        k = 3 + axis[i]
        for r in range(6):
            U[i, r] = IA[r, k]
        D[i] = U[i, k] + armature[i]
        uu[i] = tau[i] - pA[i, k]
        if i == 0:
            break
        w = uu[i] / D[i]
        for r in range(6):
            acc = pA[i, r] + U[i, r] * w
            for s in range(6):
                Ia[r, s] = IA[r, s] - U[i, r] * U[i, s] / D[i]
                acc += Ia[r, s] * c[i, s]
            pa[r] = acc
        IA[:, :] = I6[i - 1]
        _congruence_add(R[i], p_p[i], Ia, IA, X, Y)
        _force_to_parent(R[i], p_p[i], pa, pA[i - 1])


# constants after the chain data in P (see `pack`)
C_INV_ARM, C_UMAX, C_MMAX, C_SAFETY, C_SAT = range(5)
CERTIFIED, REFUSED, NOT_APPLICABLE = 0, 1, 2
SP_FIXED = 8  # speed row: joint, r (3), angular, s_max, s_eff^2, k, then the reach bound r_k (n)


HEAD = 4  # I starts with n, 3k (affine rows), nnz (their nonzeros), number of speed rows


def pack(chain: tuple[np.ndarray, ...], axis: np.ndarray, consts: np.ndarray, W: np.ndarray, c: np.ndarray,
         SP: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's parameters as one float vector P and one int vector I (read back by
    `_unpack`). chain = (R_p, p_p, I6, armature, damping, lo, hi, gravity); consts = [1 / min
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
def _unpack(P, I):  # type: ignore[no-untyped-def]
    """Views of `pack`'s vectors: R_p, p_p, I6, armature, damping, lo, hi, gravity, consts, c,
    vals, SP, rowptr, cols."""
    n, k3, nnz, ns = I[0], I[1], I[2], I[3]
    R_p = P[:9 * n].reshape((n, 3, 3))
    p_p = P[9 * n:12 * n].reshape((n, 3))
    I6 = P[12 * n:48 * n].reshape((n, 6, 6))
    o = 48 * n
    arm, damp, lo, hi = P[o:o + n], P[o + n:o + 2 * n], P[o + 2 * n:o + 3 * n], P[o + 3 * n:o + 4 * n]
    o += 4 * n
    grav, consts = P[o:o + 3], P[o + 3:o + 8]
    o += 8
    c, vals = P[o:o + k3], P[o + k3:o + k3 + nnz]
    o += k3 + nnz
    SP = P[o:o + ns * (SP_FIXED + n)].reshape((ns, SP_FIXED + n))
    rowptr = I[HEAD:HEAD + k3 + 1]
    cols = I[HEAD + k3 + 1:HEAD + k3 + 1 + nnz]
    return R_p, p_p, I6, arm, damp, lo, hi, grav, consts, c, vals, SP, rowptr, cols


@_jit
def _admit(q, dq, u, ub, lo, hi, sat):  # type: ignore[no-untyped-def]
    """ub <- the command the filter compares (clipped to [lo, hi] when `sat`); False when an
    input is not finite or (without saturation) |u| exceeds the symmetric box."""
    n = q.shape[0]
    for j in range(n):
        if not (math.isfinite(q[j]) and math.isfinite(dq[j]) and math.isfinite(u[j])):
            return False
        x = u[j]
        if sat:
            x = min(max(x, lo[j]), hi[j])
        elif not abs(x) <= hi[j]:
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
def _cross(a0, a1, a2, b0, b1, b2):  # type: ignore[no-untyped-def]
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@_jit
def _rotate(R, x0, x1, x2, out, o):  # type: ignore[no-untyped-def]
    """out[o:o + 3] <- R x."""
    for r in range(3):
        out[o + r] = R[r, 0] * x0 + R[r, 1] * x1 + R[r, 2] * x2


@_jit
def body_motion(ws, n, j, r, gravity, out):  # type: ignore[no-untyped-def]
    """After `aba`: out <- [point velocity; angular velocity; classical acceleration of the
    point; angular acceleration] (world-aligned) of point r (joint j's frame), i.e. Pinocchio's
    LOCAL_WORLD_ALIGNED frame velocity and classical acceleration at the computed ddq."""
    _, v, _, _, _, _, _, _, A, R0, _, _, _, _, _ = _carve(ws, n)
    _point_motion(v, A, R0, j, r, gravity, out)


@_jit
def _point_motion(v, A, R0, j, r, gravity, out):  # type: ignore[no-untyped-def]
    """`body_motion` on the workspace's views v (velocities), A (ABA's accelerations), R0."""
    Rj = R0[j]
    w0, w1, w2 = v[j, 3], v[j, 4], v[j, 5]
    c0, c1, c2 = _cross(w0, w1, w2, r[0], r[1], r[2])
    vp0, vp1, vp2 = v[j, 0] + c0, v[j, 1] + c1, v[j, 2] + c2
    # true linear acceleration of the body origin: ABA's (base at -g) plus R0^T g
    g0 = A[j, 0] + Rj[0, 0] * gravity[0] + Rj[1, 0] * gravity[1] + Rj[2, 0] * gravity[2]
    g1 = A[j, 1] + Rj[0, 1] * gravity[0] + Rj[1, 1] * gravity[1] + Rj[2, 1] * gravity[2]
    g2 = A[j, 2] + Rj[0, 2] * gravity[0] + Rj[1, 2] * gravity[1] + Rj[2, 2] * gravity[2]
    d0, d1, d2 = _cross(A[j, 3], A[j, 4], A[j, 5], r[0], r[1], r[2])
    e0, e1, e2 = _cross(w0, w1, w2, vp0, vp1, vp2)
    _rotate(Rj, vp0, vp1, vp2, out, 0)
    _rotate(Rj, w0, w1, w2, out, 3)
    _rotate(Rj, g0 + d0 + e0, g1 + d1 + e1, g2 + d2 + e2, out, 6)
    _rotate(Rj, A[j, 3], A[j, 4], A[j, 5], out, 9)


@_jit
def _joint_rows(rowptr, cols, vals, c, z):  # type: ignore[no-untyped-def]
    """[h; b; margin] = W z + c of the k affine joint rows (W as CSR): (min margin, min h,
    max |.|)."""
    k3 = c.shape[0]
    k = k3 // 3
    worst, hmin, bmax = math.inf, math.inf, 0.0
    for r in range(k3):
        acc = c[r]
        for t in range(rowptr[r], rowptr[r + 1]):
            acc += vals[t] * z[cols[t]]
        if r < k:
            hmin = _fmin(hmin, acc)
        elif r >= 2 * k:
            worst = _fmin(worst, acc)
        bmax = _fmax(bmax, abs(acc))
    return worst, hmin, bmax


@_jit
def _speed_rows(SP, ws, n, gravity, ddq, mo):  # type: ignore[no-untyped-def]
    """Per speed barrier (rows of SP): margin -2 s^T (J ddq + a0) + k (s_eff^2 - |s|^2), h =
    s_max^2 - |s|^2 and a bound of |b| = |2 s^T a0 - k h_eff| with |a0| <= |J ddq + a0| +
    sum_k r_k |ddq_k| (`dwell.ReachBound`); folded as (min margin, min h, max |b| bound)."""
    worst, hmin, bmax = math.inf, math.inf, 0.0
    _, v, _, _, _, _, _, _, A, R0, _, _, _, _, _ = _carve(ws, n)
    for i in range(SP.shape[0]):
        if i == 0 or not (SP[i, 0] == SP[i - 1, 0] and SP[i, 1] == SP[i - 1, 1] and SP[i, 2] == SP[i - 1, 2]
                          and SP[i, 3] == SP[i - 1, 3]):  # a new point (linear and angular caps share one)
            _point_motion(v, A, R0, int(SP[i, 0]), SP[i, 1:4], gravity, mo)
        o = 3 if SP[i, 4] != 0.0 else 0  # angular: [w; dw/dt], else [v_p; a_p]
        ss, sa, aa = 0.0, 0.0, 0.0
        for r in range(3):
            s, a = mo[o + r], mo[6 + o + r]
            ss += s * s
            sa += s * a
            aa += a * a
        jd = 0.0
        for kk in range(n):
            jd += SP[i, SP_FIXED + kk] * abs(ddq[kk])
        smax, se2, gain = SP[i, 5], SP[i, 6], SP[i, 7]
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
    R_p, p_p, I6, arm, damp, lo, hi, grav, K, c, vals, SP, rowptr, cols = _unpack(P, I)
    ub, z, ws = S[:n], S[n:5 * n + 12], S[5 * n + 12:]
    if not _admit(q, dq, u, ub, lo, hi, K[C_SAT] != 0.0):
        return NOT_APPLICABLE, math.nan
    tau = z[3 * n:4 * n]
    for j in range(n):
        z[j], z[n + j] = q[j], dq[j]
        tau[j] = ub[j] - damp[j] * dq[j]
    ddq = z[2 * n:3 * n]
    axis = I[HEAD + I[1] + 1 + I[2]:HEAD + I[1] + 1 + I[2] + n]
    aba(R_p, p_p, axis, I6, arm, grav, q, dq, tau, ddq, ws)
    worst, hmin, bmax = _joint_rows(rowptr, cols, vals, c, z)
    w2, h2, b2 = _speed_rows(SP, ws, n, grav, ddq, z[4 * n:4 * n + 12])
    sum_ddq = 0.0
    for j in range(n):
        sum_ddq += abs(ddq[j])
    # the pass test's delta <= delta_bar: |M^-1|max <= 1 / min armature, |bias| <= umax + m_max sum |ddq|
    delta_bar = 1e-9 * (1.0 + _fmax(bmax, b2) + (2.0 * K[C_UMAX] + K[C_MMAX] * sum_ddq) * K[C_INV_ARM])
    ok = _fmin(worst, w2) >= K[C_SAFETY] * delta_bar  # any NaN: False
    return (CERTIFIED if ok else REFUSED), _fmin(hmin, h2)


def scratch(n: int) -> np.ndarray:
    """`certify`'s scratch vector: the compared command (n), z = [q; dq; ddq; tau] plus 12, ws."""
    return np.zeros(5 * n + 12 + workspace(n).size)
