"""Featherstone's articulated body algorithm on a packed serial chain, compiled (numba) over
flat float vectors with integer offsets (no array views, no allocation).

Why flat: the earlier recursion (`pass_kernel`, until 2026-12-18) carved ~45 reshaped views
of its workspace and parameters per call; in numba every view is a new array struct with a
reference-count update, and stores through views of one buffer may alias every later load,
so the 7-joint recursion took ~4.5 us where its ~5000 flops need ~1.5 us. Here every array
is a flat float64 vector (the chain parameters `P` as `pass_kernel.pack` lays them out, the
workspace `ws`) indexed by offsets, and the small per-joint products keep their operands in
scalars.

Chain data in P (n joints, as `pass_kernel.pack` writes them): the joint placements' rotations
R_p (n x 3 x 3, row-major) at 0 and translations p_p (n x 3) at 9n, the bodies' 6x6 spatial
inertias I6 at 12n (linear rows first, Pinocchio's order), the armature at 48n, the gravity
vector (3) at 52n; the joint axes (0 x, 1 y, 2 z) are a separate int vector.

The recursion is the one `pinocchio.aba` runs, in local joint frames, with S = e_{3+axis}
(a revolute joint about a coordinate axis of its frame): liMi = (R_p Rj(q), p_p); a motion
goes parent -> child as (R^T (v - p x w); R^T w), a force child -> parent as (R f; R n + p x
R f); the base accelerates at -g (gravity), so a body's true linear acceleration is ABA's
plus R0^T g. ddq = M^-1 (tau - nle) with the armature on M's diagonal; tests compare it with
the filter's M^-1 (u - bias) and the point motion with Pinocchio's frame queries
(tests/qp_filter/test_chain.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit  # lazy: this module is imported lazily (numba, ~0.4 s)

# numpy's error model: no ZeroDivisionError branches (D >= min armature > 0 is checked at build)
_jit = njit(cache=True, nogil=True, error_model="numpy")

WS_PER_JOINT = 50  # R (9), R0 (9), v (6), c (6), pA (6), U (6), A (6), D, u
WS_SHARED = 4 * 36 + 2 * 6  # IA, Ia, X, Y, pa, a


def workspace(n: int) -> np.ndarray:
    """The scratch vector `aba` works in (allocated once per filter, not per call)."""
    return np.zeros(WS_PER_JOINT * n + WS_SHARED)


@_jit
def ws_offsets(n):  # type: ignore[no-untyped-def]
    """Offsets in the workspace: local rotations R, world rotations R0, body velocities v,
    bias accelerations c, bias forces pA, U = IA S, accelerations A (gravity-offset), D, u,
    then the shared 6x6 blocks IA, Ia, X, Y and the 6-vectors pa, a."""
    s = WS_PER_JOINT * n
    return 0, 9 * n, 18 * n, 24 * n, 30 * n, 36 * n, 42 * n, 48 * n, 49 * n, s, s + 36, s + 72, s + 108, s + 144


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
def _congruence(ws, oR, P, op, oIa, oX, oY, oIA):  # type: ignore[no-untyped-def]
    """IA += X^T Ia X (upper triangle computed, mirrored), X the 6x6 parent -> child motion
    transform [[R^T, -R^T [p]x], [0, R^T]], R = ws[oR:oR + 9], p = P[op:op + 3]."""
    p0, p1, p2 = P[op], P[op + 1], P[op + 2]
    for r in range(3):
        R0r, R1r, R2r = ws[oR + r], ws[oR + 3 + r], ws[oR + 6 + r]  # column r of R = row r of R^T
        for c in range(3):
            ws[oX + 6 * r + c] = ws[oR + 3 * c + r]
            ws[oX + 6 * (3 + r) + 3 + c] = ws[oR + 3 * c + r]
            ws[oX + 6 * (3 + r) + c] = 0.0
        # row r of -R^T [p]x, [p]x = [[0, -p2, p1], [p2, 0, -p0], [-p1, p0, 0]]
        ws[oX + 6 * r + 3] = -(R1r * p2 - R2r * p1)
        ws[oX + 6 * r + 4] = -(R2r * p0 - R0r * p2)
        ws[oX + 6 * r + 5] = -(R0r * p1 - R1r * p0)
    for r in range(6):  # Y = Ia X (X's lower-left block is 0)
        for c in range(6):
            acc = 0.0
            for k in range(3 if c < 3 else 6):
                acc += ws[oIa + 6 * r + k] * ws[oX + 6 * k + c]
            ws[oY + 6 * r + c] = acc
    for r in range(6):  # IA += X^T Y, symmetric
        for c in range(r, 6):
            acc = 0.0
            for k in range(3 if r < 3 else 6):
                acc += ws[oX + 6 * k + r] * ws[oY + 6 * k + c]
            ws[oIA + 6 * r + c] += acc
            if c != r:
                ws[oIA + 6 * c + r] += acc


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
def _backward_pass(P, axis, n, tau, ws):  # type: ignore[no-untyped-def]
    """Pass 2, leaf to root, one running articulated inertia IA (a serial chain): U = IA S,
    D = S^T U + armature, u = tau - S^T pA; Ia = IA - U U^T / D and pa = pA + Ia c + U u / D
    go to the parent, whose IA = I6 + X^T Ia X and pA += X^T pa."""
    oR, _, _, oc, opA, oU, _, oD, ou, oIA, oIa, oX, oY, opa = ws_offsets(n)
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
        w = uu / D
        for r in range(6):
            ur = ws[u_ + r] / D
            acc = ws[opA + 6 * i + r] + ws[u_ + r] * w
            for s in range(6):
                x = ws[oIA + 6 * r + s] - ur * ws[u_ + s]
                ws[oIa + 6 * r + s] = x
                acc += x * ws[oc + 6 * i + s]
            ws[opa + r] = acc
        for t in range(36):
            ws[oIA + t] = P[oI6 + 36 * (i - 1) + t]
        _congruence(ws, oR + 9 * i, P, 9 * n + 3 * i, oIa, oX, oY, oIA)
        _force_to_parent(ws, oR + 9 * i, P, 9 * n + 3 * i, opa, opA + 6 * (i - 1))


@_jit
def aba_flat(P, axis, q, dq, tau, ddq, ws):  # type: ignore[no-untyped-def]
    """ddq <- M^-1 (tau - nle(q, dq)) on the chain packed in P (module docstring), armature on
    M's diagonal; ws (from `workspace(n)`) then holds the local and world rotations R, R0, the
    body velocities v and the (gravity-offset) accelerations A that `point_motion` reads."""
    n = q.shape[0]
    _forward_pass(P, axis, n, q, dq, ws)
    _backward_pass(P, axis, n, tau, ws)
    oR, _, _, oc, _, oU, oA, oD, ou, _, _, _, _, opa = ws_offsets(n)
    oa, og = opa + 6, 52 * n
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
