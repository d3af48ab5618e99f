"""Kinematic readings of the sim that the semantic abstraction needs: rotations, velocities
from MuJoCo's Jacobians, and the drop below a container (a MuJoCo ray).

Rotations of the per-step forecast are plain tuples (`Vec3`, and `Mat3`: a 3x3 matrix
row-major): a handful of 3-vectors per step costs less in scalar arithmetic than in numpy
calls (each ~1 us, more right after a physics step has evicted the caches). The products sum
left to right, so they may differ from numpy's (BLAS, fused multiply-add) in the last bit.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import mujoco
import numpy as np

LET_GO_MAX_DROP_M = 0.02
"""A touched container whose inner floor is at most this above the surface below stands on it
(the base is about 1 cm thick): opening the gripper lets it settle rather than fall."""
RELEASE_MAX_DROP_M = 0.04
"""A reference height (inner floor above the surface below, m) well above a container standing
on a surface (the tests use it); the release rule itself is the SOP's (`place`:
`action.drop_height_m`, `action.tilt_deg`, docs/shield.md "Letting go")."""

_DOWN = np.array([0.0, 0.0, -1.0])

Vec3 = tuple[float, float, float]
Mat3 = tuple[float, float, float, float, float, float, float, float, float]
"""A 3x3 matrix, row-major."""
I3: Mat3 = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


def rodrigues(x: float, y: float, z: float) -> Mat3:
    """exp([w]x) for w = (x, y, z) (rad): Rodrigues' formula, row-major; I3 below 1e-9 rad."""
    th = math.sqrt(x * x + y * y + z * z)
    if th < 1e-9:
        return I3
    x, y, z = x / th, y / th, z / th
    s, c = math.sin(th), 1.0 - math.cos(th)
    return (1.0 - c * (y * y + z * z), c * x * y - s * z, c * x * z + s * y,
            c * x * y + s * z, 1.0 - c * (x * x + z * z), c * y * z - s * x,
            c * x * z - s * y, c * y * z + s * x, 1.0 - c * (x * x + y * y))


def exp_so3(w: np.ndarray | Sequence[float]) -> np.ndarray:
    """`rodrigues` as a (3, 3) array."""
    return np.array(rodrigues(float(w[0]), float(w[1]), float(w[2]))).reshape(3, 3)


def mat_mul(a: Mat3, b: Mat3) -> Mat3:
    """a b."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = b
    return (a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
            a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
            a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8)


def mat_vec(a: Mat3, v: Vec3) -> Vec3:
    """a v."""
    x, y, z = v
    return (a[0] * x + a[1] * y + a[2] * z, a[3] * x + a[4] * y + a[5] * z, a[6] * x + a[7] * y + a[8] * z)


def tilt_of(up_z: float) -> float:
    """Tilt from upright (rad) of a body whose up axis has world z component `up_z`."""
    return math.acos(max(-1.0, min(1.0, up_z)))


_JAC: dict[int, np.ndarray] = {}
"""A (3, nv) scratch Jacobian per model size: mj_jacSite / mj_jacBody overwrite all of it (they
zero it first), so one buffer serves every call of a single-threaded control loop."""


def jac_vel(env: Any, site: int | None = None, body: int | None = None) -> np.ndarray:
    """World-frame translational velocity of a site, or angular velocity of a body: J qvel with
    MuJoCo's own Jacobian (what robosuite's get_site_xvelp / get_body_xvelr compute, by id)."""
    m, d = env.sim.model._model, env.sim.data._data
    J = _JAC.get(m.nv)
    if J is None:
        J = _JAC[m.nv] = np.zeros((3, m.nv))
    if site is not None:
        mujoco.mj_jacSite(m, d, J, None, site)
    else:
        mujoco.mj_jacBody(m, d, None, J, body)
    return np.dot(J, d.qvel)


def ee_speed(env: Any) -> float:
    """Measured end-effector speed (m/s); 0 when the env has no such site."""
    try:
        x, y, z = jac_vel(env, site=int(env.robots[0].eef_site_id["right"])).tolist()
    except Exception:
        return 0.0
    return math.hypot(x, y, z)


def body_angvel(env: Any, name: str) -> np.ndarray:
    """World-frame angular velocity of a lab object's root body (rad/s); zeros if unknown."""
    try:
        sc = env.layer.containers.get(name) if getattr(env, "layer", None) is not None else None
        bid = sc.body_id if sc is not None else env.sim.model.body_name2id(env.lab_objects[name].root_body)
        return jac_vel(env, body=int(bid))
    except Exception:
        return np.zeros(3)


def tilt_rate_deg_s(env: Any, name: str) -> float:
    """Measured tilting rate of a body: its angular velocity about horizontal axes (deg/s)."""
    w = body_angvel(env, name)
    return float(math.degrees(math.hypot(float(w[0]), float(w[1]))))


def release_drop_m(env: Any, name: str) -> float:
    """Distance (m) from a container's inner floor straight down to the first surface under it
    (MuJoCo ray, the container's own body excluded); inf when nothing is below."""
    sc = env.layer.containers[name]
    m, d = env.sim.model._model, env.sim.data._data
    pnt = np.asarray(d.site_xpos[sc.floor_site], dtype=np.float64)
    dist = mujoco.mj_ray(m, d, pnt, _DOWN, None, 1, int(sc.body_id), np.zeros(1, np.int32))
    return float("inf") if dist < 0 else float(dist)


def drop_height_m(env: Any, name: str) -> float:
    """How far a container let go of now falls: its base (the inner floor less the object's
    `base` thickness) above the first surface below, m, >= 0; inf when nothing is below."""
    base = float(getattr(env.lab_objects[name], "base", 0.0) or 0.0)
    return max(0.0, release_drop_m(env, name) - base)
