"""Joint-space values for the scripted motion steps: Panda inverse kinematics.

The arm is robosuite's Panda (`qp_filter.model.PandaModel`, Pinocchio on robosuite's
`robot.xml`; its `ee` point is 0.1 m out of the flange) mounted as in robosuite's table
arena, base at (-0.56, 0, 0.912) m in the world frame. `solve` is damped least squares on
position and a gripper-down orientation, started from the previous configuration and clamped
to the joint limits: q <- clip(q + J^T (J J^T + l^2 I)^-1 e), e = [p* - p; log(R* R^T)], each
iterate rounded to 1 µrad. Toward a target out of reach the iteration is chaotic (joints pile
up on their limits): without the rounding, last-bit differences between CPUs' linear algebra
grew into different configurations; with it, every machine computes the same iterates.
`joint_velocity` maps a Cartesian ee velocity (m/s) to dq (rad/s) by a lightly damped
pseudo-inverse (l = 1e-3), with zero angular velocity.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

BASE_WORLD_M = np.array([-0.56, 0.0, 0.912])
Q_HOME = np.array([0.0, np.pi / 16.0, 0.0, -np.pi / 2.0 - np.pi / 3.0, 0.0, np.pi - 0.2, np.pi / 4.0])
R_DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
DAMPING = 0.05           # IK steps (robust near joint limits)
VELOCITY_DAMPING = 1e-3  # dq = J^T (J J^T + l^2 I)^-1 [v; 0]: nearly the exact pseudo-inverse
ITERATIONS = 200
TOL_M = 1e-4
Q_DECIMALS = 6           # iterates rounded to 1 µrad: the same on every machine (module doc)


@lru_cache(maxsize=1)
def _model():  # type: ignore[no-untyped-def]
    from qp_filter.model import PandaModel  # lazy: pulls pinocchio (heavy)

    return PandaModel.load()


def _ee(q: np.ndarray):  # type: ignore[no-untyped-def]
    t = _model().compute(q, np.zeros(7), ["ee"])
    return t.frames["ee"]


def _rot_log(R: np.ndarray) -> np.ndarray:
    import pinocchio as pin  # lazy: heavy optional dependency

    return np.asarray(pin.log3(R))


def _dls(J: np.ndarray, e: np.ndarray, damping: float = DAMPING) -> np.ndarray:
    return J.T @ np.linalg.solve(J @ J.T + damping ** 2 * np.eye(J.shape[0]), e)


def solve(p_world: tuple[float, float, float], q_seed: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """Joint angles (rad) that put the ee at `p_world` (m) gripper-down, and the position
    residual (m) left (large for targets out of reach)."""
    m = _model()
    q = (Q_HOME if q_seed is None else np.asarray(q_seed, float)).copy()
    target = np.asarray(p_world, float) - BASE_WORLD_M
    err = np.inf
    for _ in range(ITERATIONS):
        f = _ee(q)
        e = np.concatenate([target - f.p, _rot_log(R_DOWN @ f.R.T)])
        err = float(np.linalg.norm(e[:3]))
        if err < TOL_M and np.linalg.norm(e[3:]) < 1e-3:
            break
        q = np.round(np.clip(q + _dls(f.J, e), m.q_min, m.q_max), Q_DECIMALS)
    return q, err


def joint_velocity(q: np.ndarray, v_world: np.ndarray) -> np.ndarray:
    """dq (rad/s) for the Cartesian ee velocity `v_world` (m/s), zero angular velocity."""
    f = _ee(np.asarray(q, float))
    return _dls(f.J, np.concatenate([np.asarray(v_world, float), np.zeros(3)]), VELOCITY_DAMPING)


def home_position() -> np.ndarray:
    """World position (m) of the ee at the home configuration."""
    return _ee(Q_HOME).p + BASE_WORLD_M
