"""The certified pass test of the lab barrier set in one compiled call (numba): input checks,
forward dynamics, the grasp point's motion and every row's exact margin.

Inside a robosuite env step the pass test was ~45 small numpy and Pinocchio calls (the dwell
certificate ~25 plus `pin.aba`), each 1.5-20 us with the caches cold between MuJoCo substeps
(docs/qp_filter.md). `certify(q, dq, u, P, I, S)` does the same arithmetic as the direct pass
test (`CBFQPFilter._nominal_passes` for joint limits and `EESpeedLimit` rows) in one call:
- ddq = M^-1 (tau - nle) by the articulated body algorithm (`aba_flat`, what
  `pinocchio.aba` computes, with armature), tau = u - D dq;
- the speed points' velocity and classical acceleration J ddq + a0 (LOCAL_WORLD_ALIGNED) from
  the same recursion's body velocities and accelerations (`point_motion`);
- the joint rows' [h; b; margin] = W [q; dq; ddq] + c (the filter's affine rows, W as CSR);
- the verdict: every margin >= safety x delta_bar (`compiled_pass` states the argument).
All parameters are two flat vectors (`pack`: floats P, ints I) read by offsets, and the
scratch S holds [ub; q; dq; ddq; tau; point motion (12); the ABA workspace]: no array views
beyond the five the recursion takes, no allocation.

The recursion (`aba_flat`), in local joint frames as `pinocchio.aba` runs it, with S =
e_{3+axis} (a revolute joint about a coordinate axis of its frame): liMi = (R_p Rj(q), p_p); a
motion goes parent -> child as (R^T (v - p x w); R^T w), a force child -> parent as (R f;
R n + p x R f); the base accelerates at -g, so a body's true linear acceleration is ABA's plus
R0^T g; the child's articulated inertia reaches the parent as X^T Ia X in 3x3 blocks
(`_to_parent`). Chain data in P (n joints, as `pack` writes them): R_p (n x 3 x 3,
row-major) at 0, p_p (n x 3) at 9n, the 6x6 spatial inertias I6 at 12n (linear rows first,
Pinocchio's order, payloads included), the armature at 48n, the gravity vector at 52n; the
joint axes (0 x, 1 y, 2 z) are the last n entries of I.
Why flat vectors and scalars: the earlier version (until 2026-12-18) carved ~45 reshaped
views per call; in numba each view is a new array struct with a reference-count update, and
stores through views of one buffer may alias every later load, so the 7-joint recursion took
~4.5 us where its ~5000 flops need ~1.5 us.
One file on purpose: numba's on-disk cache (`cache=True`, in `__pycache__`) is keyed on the
source file of the cached function only, so `certify`, which inlines the recursion, must live
in the file that holds it; a recursion edited in another file would leave a stale compiled
`certify` with the old workspace layout (seen: a segmentation fault).
Imported lazily (numba is a robosuite dependency, ~0.4 s to import).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit  # lazy: this whole module is imported lazily (numba, ~0.4 s)

# numpy's error model: no ZeroDivisionError branches (D >= min armature > 0 is checked at build)
_jit = njit(cache=True, nogil=True, error_model="numpy")


# ---------------------------------------------------------------- the articulated body algorithm
WS_PER_JOINT = 50  # R (9), R0 (9), v (6), c (6), pA (6), U (6), A (6), D, u
WS_SHARED = 36 + 2 * 6  # IA, pa, a


def workspace(n: int) -> np.ndarray:
    """The scratch vector `aba_flat` works in (allocated once per filter, not per call)."""
    return np.zeros(WS_PER_JOINT * n + WS_SHARED)


@_jit
def ws_offsets(n):  # type: ignore[no-untyped-def]
    """Offsets in the workspace: local rotations R, world rotations R0, body velocities v,
    bias accelerations c, bias forces pA, U = IA S, accelerations A (gravity-offset), D, u,
    then the shared running articulated inertia IA (6x6) and the 6-vectors pa, a."""
    s = WS_PER_JOINT * n
    return 0, 9 * n, 18 * n, 24 * n, 30 * n, 36 * n, 42 * n, 48 * n, 49 * n, s, s + 36, s + 42


@_jit
def _local_rotation(P, i, ax, q, ws, o):  # type: ignore[no-untyped-def]
    """ws[o:o + 9] <- R_p[i] Rj(q) (row-major), Rj a rotation by q about coordinate axis ax:
    Rj maps e_a -> c e_a + s e_b and e_b -> -s e_a + c e_b (a, b the next two axes)."""
    c, s = math.cos(q), math.sin(q)
    a, b = (ax + 1) % 3, (ax + 2) % 3
    rp = 9 * i
    for r in range(3):
        ws[o + 3 * r + ax] = P[rp + 3 * r + ax]
        ws[o + 3 * r + a] = c * P[rp + 3 * r + a] + s * P[rp + 3 * r + b]
        ws[o + 3 * r + b] = -s * P[rp + 3 * r + a] + c * P[rp + 3 * r + b]


@_jit
def _world_rotation(ws, oR, oR0, i):  # type: ignore[no-untyped-def]
    """R0[i] <- R0[i - 1] R[i] (R0[0] = R[0])."""
    d, r_ = oR0 + 9 * i, oR + 9 * i
    if i == 0:
        for t in range(9):
            ws[d + t] = ws[r_ + t]
        return
    p = d - 9
    for r in range(3):
        x0, x1, x2 = ws[p + 3 * r], ws[p + 3 * r + 1], ws[p + 3 * r + 2]
        for c in range(3):
            ws[d + 3 * r + c] = x0 * ws[r_ + c] + x1 * ws[r_ + 3 + c] + x2 * ws[r_ + 6 + c]


@_jit
def _motion_to_child(ws, oR, P, op, src, dst):  # type: ignore[no-untyped-def]
    """ws[dst:dst + 6] <- (R^T (v - p x w); R^T w) for m = ws[src:src + 6] = (v; w) in the parent
    frame, R = ws[oR:oR + 9], p = P[op:op + 3]."""
    w0, w1, w2 = ws[src + 3], ws[src + 4], ws[src + 5]
    p0, p1, p2 = P[op], P[op + 1], P[op + 2]
    t0 = ws[src] - (p1 * w2 - p2 * w1)
    t1 = ws[src + 1] - (p2 * w0 - p0 * w2)
    t2 = ws[src + 2] - (p0 * w1 - p1 * w0)
    for r in range(3):
        ws[dst + r] = ws[oR + r] * t0 + ws[oR + 3 + r] * t1 + ws[oR + 6 + r] * t2
        ws[dst + 3 + r] = ws[oR + r] * w0 + ws[oR + 3 + r] * w1 + ws[oR + 6 + r] * w2


@_jit
def _bias_terms(P, oI, ws, ov, oc, opA, ax, qd):  # type: ignore[no-untyped-def]
    """c = v x (S qd) (S = e_{3+ax}) and pA = v x* (I6 v) for the body velocity v = ws[ov:ov + 6]."""
    v0, v1, v2, v3, v4, v5 = ws[ov], ws[ov + 1], ws[ov + 2], ws[ov + 3], ws[ov + 4], ws[ov + 5]
    s0 = qd if ax == 0 else 0.0
    s1 = qd if ax == 1 else 0.0
    s2 = qd if ax == 2 else 0.0
    ws[oc], ws[oc + 1], ws[oc + 2] = v1 * s2 - v2 * s1, v2 * s0 - v0 * s2, v0 * s1 - v1 * s0
    ws[oc + 3], ws[oc + 4], ws[oc + 5] = v4 * s2 - v5 * s1, v5 * s0 - v3 * s2, v3 * s1 - v4 * s0
    h0 = P[oI] * v0 + P[oI + 1] * v1 + P[oI + 2] * v2 + P[oI + 3] * v3 + P[oI + 4] * v4 + P[oI + 5] * v5
    h1 = P[oI + 6] * v0 + P[oI + 7] * v1 + P[oI + 8] * v2 + P[oI + 9] * v3 + P[oI + 10] * v4 + P[oI + 11] * v5
    h2 = P[oI + 12] * v0 + P[oI + 13] * v1 + P[oI + 14] * v2 + P[oI + 15] * v3 + P[oI + 16] * v4 + P[oI + 17] * v5
    h3 = P[oI + 18] * v0 + P[oI + 19] * v1 + P[oI + 20] * v2 + P[oI + 21] * v3 + P[oI + 22] * v4 + P[oI + 23] * v5
    h4 = P[oI + 24] * v0 + P[oI + 25] * v1 + P[oI + 26] * v2 + P[oI + 27] * v3 + P[oI + 28] * v4 + P[oI + 29] * v5
    h5 = P[oI + 30] * v0 + P[oI + 31] * v1 + P[oI + 32] * v2 + P[oI + 33] * v3 + P[oI + 34] * v4 + P[oI + 35] * v5
    ws[opA] = v4 * h2 - v5 * h1
    ws[opA + 1] = v5 * h0 - v3 * h2
    ws[opA + 2] = v3 * h1 - v4 * h0
    ws[opA + 3] = v4 * h5 - v5 * h4 + v1 * h2 - v2 * h1
    ws[opA + 4] = v5 * h3 - v3 * h5 + v2 * h0 - v0 * h2
    ws[opA + 5] = v3 * h4 - v4 * h3 + v0 * h1 - v1 * h0


@_jit
def _forward_pass(P, axis, n, q, dq, ws):  # type: ignore[no-untyped-def]
    """Pass 1, root to leaf: local and world rotations, body velocities v, bias accelerations
    c = v x S dq and the bodies' bias forces pA = v x* (I v) (the initial articulated ones)."""
    oR, oR0, ov, oc, opA = 0, 9 * n, 18 * n, 24 * n, 30 * n
    for i in range(n):
        ax = axis[i]
        _local_rotation(P, i, ax, q[i], ws, oR + 9 * i)
        _world_rotation(ws, oR, oR0, i)
        o = ov + 6 * i
        if i == 0:
            for r in range(6):
                ws[o + r] = 0.0
        else:
            _motion_to_child(ws, oR + 9 * i, P, 9 * n + 3 * i, o - 6, o)
        ws[o + 3 + ax] += dq[i]
        _bias_terms(P, 12 * n + 36 * i, ws, o, oc + 6 * i, opA + 6 * i, ax, dq[i])


@_jit
def _force_to_parent(ws, oR, P, op, src, dst):  # type: ignore[no-untyped-def]
    """ws[dst:dst + 6] += (R f; R n + p x (R f)) for f = ws[src:src + 6] = (f; n) in the child
    frame, R = ws[oR:oR + 9], p = P[op:op + 3]."""
    f0, f1, f2, n0, n1, n2 = ws[src], ws[src + 1], ws[src + 2], ws[src + 3], ws[src + 4], ws[src + 5]
    g0 = ws[oR] * f0 + ws[oR + 1] * f1 + ws[oR + 2] * f2
    g1 = ws[oR + 3] * f0 + ws[oR + 4] * f1 + ws[oR + 5] * f2
    g2 = ws[oR + 6] * f0 + ws[oR + 7] * f1 + ws[oR + 8] * f2
    p0, p1, p2 = P[op], P[op + 1], P[op + 2]
    ws[dst] += g0
    ws[dst + 1] += g1
    ws[dst + 2] += g2
    ws[dst + 3] += ws[oR] * n0 + ws[oR + 1] * n1 + ws[oR + 2] * n2 + p1 * g2 - p2 * g1
    ws[dst + 4] += ws[oR + 3] * n0 + ws[oR + 4] * n1 + ws[oR + 5] * n2 + p2 * g0 - p0 * g2
    ws[dst + 5] += ws[oR + 6] * n0 + ws[oR + 7] * n1 + ws[oR + 8] * n2 + p0 * g1 - p1 * g0


@_jit
def _rot_sym(R, S):  # type: ignore[no-untyped-def]
    """R S R^T for a symmetric 3x3 S (6-tuple: 00 01 02 11 12 22), R a row-major 9-tuple."""
    t00 = R[0] * S[0] + R[1] * S[1] + R[2] * S[2]
    t01 = R[0] * S[1] + R[1] * S[3] + R[2] * S[4]
    t02 = R[0] * S[2] + R[1] * S[4] + R[2] * S[5]
    t10 = R[3] * S[0] + R[4] * S[1] + R[5] * S[2]
    t11 = R[3] * S[1] + R[4] * S[3] + R[5] * S[4]
    t12 = R[3] * S[2] + R[4] * S[4] + R[5] * S[5]
    t20 = R[6] * S[0] + R[7] * S[1] + R[8] * S[2]
    t21 = R[6] * S[1] + R[7] * S[3] + R[8] * S[4]
    t22 = R[6] * S[2] + R[7] * S[4] + R[8] * S[5]
    return (t00 * R[0] + t01 * R[1] + t02 * R[2],
            t00 * R[3] + t01 * R[4] + t02 * R[5],
            t00 * R[6] + t01 * R[7] + t02 * R[8],
            t10 * R[3] + t11 * R[4] + t12 * R[5],
            t10 * R[6] + t11 * R[7] + t12 * R[8],
            t20 * R[6] + t21 * R[7] + t22 * R[8])


@_jit
def _rot_gen(R, B):  # type: ignore[no-untyped-def]
    """R B R^T for a general 3x3 B, both row-major 9-tuples."""
    t00 = R[0] * B[0] + R[1] * B[3] + R[2] * B[6]
    t01 = R[0] * B[1] + R[1] * B[4] + R[2] * B[7]
    t02 = R[0] * B[2] + R[1] * B[5] + R[2] * B[8]
    t10 = R[3] * B[0] + R[4] * B[3] + R[5] * B[6]
    t11 = R[3] * B[1] + R[4] * B[4] + R[5] * B[7]
    t12 = R[3] * B[2] + R[4] * B[5] + R[5] * B[8]
    t20 = R[6] * B[0] + R[7] * B[3] + R[8] * B[6]
    t21 = R[6] * B[1] + R[7] * B[4] + R[8] * B[7]
    t22 = R[6] * B[2] + R[7] * B[5] + R[8] * B[8]
    return (t00 * R[0] + t01 * R[1] + t02 * R[2],
            t00 * R[3] + t01 * R[4] + t02 * R[5],
            t00 * R[6] + t01 * R[7] + t02 * R[8],
            t10 * R[0] + t11 * R[1] + t12 * R[2],
            t10 * R[3] + t11 * R[4] + t12 * R[5],
            t10 * R[6] + t11 * R[7] + t12 * R[8],
            t20 * R[0] + t21 * R[1] + t22 * R[2],
            t20 * R[3] + t21 * R[4] + t22 * R[5],
            t20 * R[6] + t21 * R[7] + t22 * R[8])


@_jit
def _rows_cross(X, p0, p1, p2):  # type: ignore[no-untyped-def]
    """X [p]x for a row-major 9-tuple X: row r becomes (row r of X) x p."""
    return (X[1] * p2 - X[2] * p1, X[2] * p0 - X[0] * p2, X[0] * p1 - X[1] * p0,
            X[4] * p2 - X[5] * p1, X[5] * p0 - X[3] * p2, X[3] * p1 - X[4] * p0,
            X[7] * p2 - X[8] * p1, X[8] * p0 - X[6] * p2, X[6] * p1 - X[7] * p0)


@_jit
def _cols_cross(p0, p1, p2, X):  # type: ignore[no-untyped-def]
    """[p]x X for a row-major 9-tuple X: column c becomes p x (column c of X)."""
    return (p1 * X[6] - p2 * X[3], p1 * X[7] - p2 * X[4], p1 * X[8] - p2 * X[5],
            p2 * X[0] - p0 * X[6], p2 * X[1] - p0 * X[7], p2 * X[2] - p0 * X[8],
            p0 * X[3] - p1 * X[0], p0 * X[4] - p1 * X[1], p0 * X[5] - p1 * X[2])


@_jit
def _to_parent(R, p0, p1, p2, A, B, C):  # type: ignore[no-untyped-def]
    """X^T Ia X for Ia = [[A, B], [B^T, C]] (A, C symmetric 6-tuples, B a 9-tuple) and X the
    parent -> child motion transform [[R^T, -R^T P], [0, R^T]], P = [p]x: with A1, B1, C1 the
    blocks rotated by R (R A R^T, ...), the result is [[A1, B1 - A1 P], [., C1 + P B1 + (P B1)^T
    - P A1 P]] (P^T = -P), as the same three blocks."""
    A1, B1, C1 = _rot_sym(R, A), _rot_gen(R, B), _rot_sym(R, C)
    G = _rows_cross((A1[0], A1[1], A1[2], A1[1], A1[3], A1[4], A1[2], A1[4], A1[5]), p0, p1, p2)  # A1 P
    H = _cols_cross(p0, p1, p2, B1)  # P B1
    Q = _cols_cross(p0, p1, p2, G)  # P A1 P (symmetric)
    B2 = (B1[0] - G[0], B1[1] - G[1], B1[2] - G[2], B1[3] - G[3], B1[4] - G[4], B1[5] - G[5],
          B1[6] - G[6], B1[7] - G[7], B1[8] - G[8])
    C2 = (C1[0] + 2.0 * H[0] - Q[0], C1[1] + H[1] + H[3] - Q[1], C1[2] + H[2] + H[6] - Q[2],
          C1[3] + 2.0 * H[4] - Q[4], C1[4] + H[5] + H[7] - Q[5], C1[5] + 2.0 * H[8] - Q[8])
    return A1, B2, C2


@_jit
def _e(ws, o, r, c, Ur, Uc, g):  # type: ignore[no-untyped-def]
    """Entry (r, c) of IA - U U^T g, IA = ws[o:o + 36] (row-major)."""
    return ws[o + 6 * r + c] - Ur * Uc * g


@_jit
def _articulated(ws, oIA, u_, g):  # type: ignore[no-untyped-def]
    """Ia = IA - U U^T / D (g = 1 / D) as blocks A (symmetric 6-tuple 00 01 02 11 12 22), B (the
    upper right 3x3, row-major 9-tuple), C (symmetric); U = ws[u_:u_ + 6]."""
    U0, U1, U2, U3, U4, U5 = ws[u_], ws[u_ + 1], ws[u_ + 2], ws[u_ + 3], ws[u_ + 4], ws[u_ + 5]
    A = (_e(ws, oIA, 0, 0, U0, U0, g), _e(ws, oIA, 0, 1, U0, U1, g), _e(ws, oIA, 0, 2, U0, U2, g),
         _e(ws, oIA, 1, 1, U1, U1, g), _e(ws, oIA, 1, 2, U1, U2, g), _e(ws, oIA, 2, 2, U2, U2, g))
    B = (_e(ws, oIA, 0, 3, U0, U3, g), _e(ws, oIA, 0, 4, U0, U4, g), _e(ws, oIA, 0, 5, U0, U5, g),
         _e(ws, oIA, 1, 3, U1, U3, g), _e(ws, oIA, 1, 4, U1, U4, g), _e(ws, oIA, 1, 5, U1, U5, g),
         _e(ws, oIA, 2, 3, U2, U3, g), _e(ws, oIA, 2, 4, U2, U4, g), _e(ws, oIA, 2, 5, U2, U5, g))
    C = (_e(ws, oIA, 3, 3, U3, U3, g), _e(ws, oIA, 3, 4, U3, U4, g), _e(ws, oIA, 3, 5, U3, U5, g),
         _e(ws, oIA, 4, 4, U4, U4, g), _e(ws, oIA, 4, 5, U4, U5, g), _e(ws, oIA, 5, 5, U5, U5, g))
    return A, B, C


@_jit
def _articulated_force(ws, opA, oc, u_, w, A, B, C, opa):  # type: ignore[no-untyped-def]
    """ws[opa:opa + 6] <- pa = pA + Ia c + U w for Ia = [[A, B], [B^T, C]] (`_articulated`)."""
    c0, c1, c2, c3, c4, c5 = ws[oc], ws[oc + 1], ws[oc + 2], ws[oc + 3], ws[oc + 4], ws[oc + 5]
    ws[opa] = ws[opA] + A[0] * c0 + A[1] * c1 + A[2] * c2 + B[0] * c3 + B[1] * c4 + B[2] * c5 + ws[u_] * w
    ws[opa + 1] = ws[opA + 1] + A[1] * c0 + A[3] * c1 + A[4] * c2 + B[3] * c3 + B[4] * c4 + B[5] * c5 + ws[u_ + 1] * w
    ws[opa + 2] = ws[opA + 2] + A[2] * c0 + A[4] * c1 + A[5] * c2 + B[6] * c3 + B[7] * c4 + B[8] * c5 + ws[u_ + 2] * w
    ws[opa + 3] = ws[opA + 3] + B[0] * c0 + B[3] * c1 + B[6] * c2 + C[0] * c3 + C[1] * c4 + C[2] * c5 + ws[u_ + 3] * w
    ws[opa + 4] = ws[opA + 4] + B[1] * c0 + B[4] * c1 + B[7] * c2 + C[1] * c3 + C[3] * c4 + C[4] * c5 + ws[u_ + 4] * w
    ws[opa + 5] = ws[opA + 5] + B[2] * c0 + B[5] * c1 + B[8] * c2 + C[2] * c3 + C[4] * c4 + C[5] * c5 + ws[u_ + 5] * w


@_jit
def _store_inertia(ws, o, P, oI, A, B, C):  # type: ignore[no-untyped-def]
    """ws[o:o + 36] <- P[oI:oI + 36] + [[A, B], [B^T, C]] (the parent's I6 plus the child's
    transformed articulated inertia, row-major)."""
    ws[o + 0] = P[oI + 0] + A[0]
    ws[o + 1] = P[oI + 1] + A[1]
    ws[o + 2] = P[oI + 2] + A[2]
    ws[o + 3] = P[oI + 3] + B[0]
    ws[o + 4] = P[oI + 4] + B[1]
    ws[o + 5] = P[oI + 5] + B[2]
    ws[o + 6] = P[oI + 6] + A[1]
    ws[o + 7] = P[oI + 7] + A[3]
    ws[o + 8] = P[oI + 8] + A[4]
    ws[o + 9] = P[oI + 9] + B[3]
    ws[o + 10] = P[oI + 10] + B[4]
    ws[o + 11] = P[oI + 11] + B[5]
    ws[o + 12] = P[oI + 12] + A[2]
    ws[o + 13] = P[oI + 13] + A[4]
    ws[o + 14] = P[oI + 14] + A[5]
    ws[o + 15] = P[oI + 15] + B[6]
    ws[o + 16] = P[oI + 16] + B[7]
    ws[o + 17] = P[oI + 17] + B[8]
    ws[o + 18] = P[oI + 18] + B[0]
    ws[o + 19] = P[oI + 19] + B[3]
    ws[o + 20] = P[oI + 20] + B[6]
    ws[o + 21] = P[oI + 21] + C[0]
    ws[o + 22] = P[oI + 22] + C[1]
    ws[o + 23] = P[oI + 23] + C[2]
    ws[o + 24] = P[oI + 24] + B[1]
    ws[o + 25] = P[oI + 25] + B[4]
    ws[o + 26] = P[oI + 26] + B[7]
    ws[o + 27] = P[oI + 27] + C[1]
    ws[o + 28] = P[oI + 28] + C[3]
    ws[o + 29] = P[oI + 29] + C[4]
    ws[o + 30] = P[oI + 30] + B[2]
    ws[o + 31] = P[oI + 31] + B[5]
    ws[o + 32] = P[oI + 32] + B[8]
    ws[o + 33] = P[oI + 33] + C[2]
    ws[o + 34] = P[oI + 34] + C[4]
    ws[o + 35] = P[oI + 35] + C[5]


@_jit
def _backward_pass(P, axis, n, tau, ws):  # type: ignore[no-untyped-def]
    """Pass 2, leaf to root, one running articulated inertia IA (a serial chain): U = IA S,
    D = S^T U + armature, u = tau - S^T pA; Ia = IA - U U^T / D and pa = pA + Ia c + U u / D
    go to the parent, whose IA = I6 + X^T Ia X and pA += X^T pa."""
    oR, _, _, oc, opA, oU, _, oD, ou, oIA, opa, _ = ws_offsets(n)
    oI6 = 12 * n
    for t in range(36):
        ws[oIA + t] = P[oI6 + 36 * (n - 1) + t]
    for i in range(n - 1, -1, -1):
        k = 3 + axis[i]
        u_ = oU + 6 * i
        for r in range(6):
            ws[u_ + r] = ws[oIA + 6 * r + k]
        D = ws[u_ + k] + P[48 * n + i]
        ws[oD + i] = D
        uu = tau[i] - ws[opA + 6 * i + k]
        ws[ou + i] = uu
        if i == 0:
            break
        A, B, C = _articulated(ws, oIA, u_, 1.0 / D)
        _articulated_force(ws, opA + 6 * i, oc + 6 * i, u_, uu / D, A, B, C, opa)
        r_, op = oR + 9 * i, 9 * n + 3 * i
        R = (ws[r_], ws[r_ + 1], ws[r_ + 2], ws[r_ + 3], ws[r_ + 4], ws[r_ + 5], ws[r_ + 6], ws[r_ + 7], ws[r_ + 8])
        A2, B2, C2 = _to_parent(R, P[op], P[op + 1], P[op + 2], A, B, C)
        _store_inertia(ws, oIA, P, oI6 + 36 * (i - 1), A2, B2, C2)
        _force_to_parent(ws, r_, P, op, opa, opA + 6 * (i - 1))


@_jit
def aba_flat(P, axis, q, dq, tau, ddq, ws):  # type: ignore[no-untyped-def]
    """ddq <- M^-1 (tau - nle(q, dq)) on the chain packed in P (module docstring), armature on
    M's diagonal; ws (from `workspace(n)`) then holds the local and world rotations R, R0, the
    body velocities v and the (gravity-offset) accelerations A that `point_motion` reads."""
    n = q.shape[0]
    _forward_pass(P, axis, n, q, dq, ws)
    _backward_pass(P, axis, n, tau, ws)
    oR, _, _, oc, _, oU, oA, oD, ou, _, opa, oa = ws_offsets(n)
    og = 52 * n
    for r in range(3):
        ws[oa + r] = -P[og + r]
        ws[oa + 3 + r] = 0.0
    for i in range(n):
        _motion_to_child(ws, oR + 9 * i, P, 9 * n + 3 * i, oa, opa)
        k = 3 + axis[i]
        acc = ws[ou + i]
        for r in range(6):
            x = ws[opa + r] + ws[oc + 6 * i + r]
            ws[opa + r] = x
            acc -= ws[oU + 6 * i + r] * x
        ddq[i] = acc / ws[oD + i]
        ws[opa + k] += ddq[i]
        for r in range(6):
            ws[oa + r] = ws[opa + r]
            ws[oA + 6 * i + r] = ws[opa + r]


@_jit
def point_motion(ws, n, j, r0, r1, r2, P, out, o):  # type: ignore[no-untyped-def]
    """After `aba_flat`: out[o:o + 12] <- [point velocity; angular velocity; classical
    acceleration of the point; angular acceleration] (world-aligned) of the point (r0, r1, r2)
    of joint j's frame: Pinocchio's LOCAL_WORLD_ALIGNED frame velocity and classical
    acceleration at the computed ddq."""
    oR0, ov, oA, og = 9 * n + 9 * j, 18 * n + 6 * j, 42 * n + 6 * j, 52 * n
    w0, w1, w2 = ws[ov + 3], ws[ov + 4], ws[ov + 5]
    vp0 = ws[ov] + (w1 * r2 - w2 * r1)
    vp1 = ws[ov + 1] + (w2 * r0 - w0 * r2)
    vp2 = ws[ov + 2] + (w0 * r1 - w1 * r0)
    b0, b1, b2 = ws[oA + 3], ws[oA + 4], ws[oA + 5]
    G0, G1, G2 = P[og], P[og + 1], P[og + 2]
    # true linear acceleration of the body origin (ABA's, base at -g, plus R0^T g), then of the point
    a0 = ws[oA] + ws[oR0] * G0 + ws[oR0 + 3] * G1 + ws[oR0 + 6] * G2 + (b1 * r2 - b2 * r1) + (w1 * vp2 - w2 * vp1)
    a1 = ws[oA + 1] + ws[oR0 + 1] * G0 + ws[oR0 + 4] * G1 + ws[oR0 + 7] * G2 + (b2 * r0 - b0 * r2) + (w2 * vp0 - w0 * vp2)
    a2 = ws[oA + 2] + ws[oR0 + 2] * G0 + ws[oR0 + 5] * G1 + ws[oR0 + 8] * G2 + (b0 * r1 - b1 * r0) + (w0 * vp1 - w1 * vp0)
    for r in range(3):
        R0, R1, R2 = ws[oR0 + 3 * r], ws[oR0 + 3 * r + 1], ws[oR0 + 3 * r + 2]
        out[o + r] = R0 * vp0 + R1 * vp1 + R2 * vp2
        out[o + 3 + r] = R0 * w0 + R1 * w1 + R2 * w2
        out[o + 6 + r] = R0 * a0 + R1 * a1 + R2 * a2
        out[o + 9 + r] = R0 * b0 + R1 * b1 + R2 * b2


# ---------------------------------------------------------------- the pass test

# constants after the chain data in P (see `pack`)
C_INV_ARM, C_UMAX, C_MMAX, C_SAFETY, C_SAT = range(5)
CERTIFIED, REFUSED, NOT_APPLICABLE = 0, 1, 2
SP_FIXED = 8  # speed row: joint, r (3), angular, s_max, s_eff^2, k, then the reach bound r_k (n)


HEAD = 4  # I starts with n, 3k (affine rows), nnz (their nonzeros), number of speed rows


def pack(chain: tuple[np.ndarray, ...], axis: np.ndarray, consts: np.ndarray, W: np.ndarray, c: np.ndarray,
         SP: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's parameters as one float vector P and one int vector I (read by offsets,
    `_offsets`; the chain first, as `aba_flat` reads it). chain = (R_p, p_p, I6, armature, damping, lo, hi, gravity); consts = [1 / min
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
    point motion (12), the ABA workspace (`workspace`)."""
    return np.zeros(5 * n + 12 + workspace(n).size)
