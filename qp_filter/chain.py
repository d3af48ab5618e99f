"""A serial chain of axis-aligned revolute joints, packed for the compiled kernel (`pass_kernel`).

`SerialChain.of(model)` reads a Pinocchio model once: per joint the placement in its parent
joint's frame (R_p, p_p), the joint axis a (a unit vector of the joint frame: RX, RY or RZ),
the body's 6x6 spatial inertia in the joint frame (linear rows first, Pinocchio's
`Inertia.matrix()`, payloads appended with `appendBodyToJoint` included), the rotor armature
and gravity. Forward dynamics on this data (`pass_kernel.aba_flat`) is Featherstone's articulated
body algorithm, the same recursion `pinocchio.aba` runs, so ddq = M^-1 (tau - nle) with M's
armature on the diagonal; it agrees with the filter's M^-1 (tau - nle) from `computeAllTerms`
and Cholesky to rounding (tested on generated states in tests/qp_filter/test_chain.py).
None for anything else (a branching tree, a prismatic or unaligned joint, nq != nv): the
callers then keep Pinocchio.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from qp_filter.model import RobotModel

_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


@dataclass(frozen=True)
class SerialChain:
    """Packed chain data, arrays of float64 (n joints): R_p (n, 3, 3), p_p (n, 3), axis index
    (n,) (0 = x, 1 = y, 2 = z), I6 (n, 6, 6), armature (n,), gravity (3,) (m/s^2)."""

    R_p: np.ndarray
    p_p: np.ndarray
    axis: np.ndarray
    I6: np.ndarray
    armature: np.ndarray
    gravity: np.ndarray

    @classmethod
    def of(cls, model: RobotModel) -> SerialChain | None:
        m = model.pin_model
        n = int(m.nv)
        if int(m.njoints) != n + 1 or int(m.nq) != n:
            return None
        axis = np.zeros(n, dtype=np.int64)
        for j in range(1, n + 1):
            jm = m.joints[j]
            if jm.shortname() not in _AXES or int(m.parents[j]) != j - 1 or int(jm.idx_v) != j - 1:
                return None
            axis[j - 1] = _AXES[jm.shortname()]
        R_p = np.array([np.asarray(m.jointPlacements[j].rotation, float) for j in range(1, n + 1)])
        p_p = np.array([np.asarray(m.jointPlacements[j].translation, float) for j in range(1, n + 1)])
        I6 = np.array([np.asarray(m.inertias[j].matrix(), float) for j in range(1, n + 1)])
        arm = np.asarray(m.armature, float).copy()
        grav = np.asarray(m.gravity.linear, float).copy()
        return cls(np.ascontiguousarray(R_p), np.ascontiguousarray(p_p), axis, np.ascontiguousarray(I6),
                   arm, grav)
