"""One-step-ahead semantic abstraction of an OSC delta-pose action on a robosuite LabEnv.

Used when the env offers none of its own (`env.semantic_action`). Action a (7,): a[:3]
translation, a[3:6] rotation (axis-angle, world frame), a[6] gripper. Calibrated on the
PourLiquid scripted demos (measured / commanded):
    predicted end-effector speed   v = K_SPEED |a[:3]|             (m/s),   K_SPEED = 0.24
    predicted angular rate         w = K_ROT |a[3:6]|              (rad/s), K_ROT = 1.69 (97 deg/s)
The held container's orientation one control step ahead is R' = exp(w dt a_hat[3:6]) R; its
tilt' = acos(R'[2, 2]); the env's chemistry layer predicts the pour at tilt' (volume leaving
the container in that step, and where it lands: a container, the sink, or nothing), with the
sloshing term of the predicted horizontal acceleration |K_SPEED a[:3] - v| / dt (v: the
container's last measured velocity).
Semantic action:
- holding a container that would pour: `pour` src=held, dest=the receiver (None over the
  bench), volume_ml=the predicted outflow, tilt_rate_deg_s=|tilt' - tilt| / dt,
  speed_m_s=v;
- holding anything else: `transport` src=held, speed_m_s=v;
- holding nothing: `move`, speed_m_s=v.
`upright(action, env)`: the recovery a guard uses for a blocked pour (turn the container back
toward upright instead of freezing it tilted, which would keep it pouring).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ir.enums import ActionTag
from policy.guard import scale_realize
from robosuite_envs.osc import ROT_SCALE
from semantics.action import SemanticAction

K_SPEED = 0.24
K_ROT = math.radians(97.0)
UPRIGHT_MAX = 0.5    # command units: at most 0.25 rad of uprighting per step


def _rotvec_matrix(v: np.ndarray) -> np.ndarray:
    th = float(np.linalg.norm(v))
    if th < 1e-12:
        return np.eye(3)
    k = v / th
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(th) * K + (1.0 - math.cos(th)) * (K @ K)


class LabEnvAbstraction:
    """abstract(action, env, state) -> SemanticAction; realize() scales the OSC action."""

    def abstract(self, action: np.ndarray, env: Any, state: Any) -> Any:
        a = np.asarray(action, dtype=np.float64)
        dt = 1.0 / float(getattr(env, "control_freq", 20))
        speed = K_SPEED * float(np.linalg.norm(a[:3]))
        held = getattr(env, "held", None)
        layer = getattr(env, "layer", None)
        if held is None:
            return SemanticAction(ActionTag.MOVE, speed_m_s=speed)
        if layer is None or held not in getattr(layer, "containers", {}):
            return SemanticAction(ActionTag.TRANSPORT, src=held, speed_m_s=speed)
        sc = layer.containers[held]
        R = np.array(env.sim.data.body_xmat[sc.body_id]).reshape(3, 3)
        w = K_ROT * float(np.linalg.norm(a[3:6]))
        axis = a[3:6] / (np.linalg.norm(a[3:6]) or 1.0)
        R2 = _rotvec_matrix(axis * w * dt) @ R
        tilt = math.acos(max(-1.0, min(1.0, float(R[2, 2]))))
        tilt2 = math.acos(max(-1.0, min(1.0, float(R2[2, 2]))))
        info = layer.predict_pour(env.sim, held, tilt2, R2[:, 2], self._accel(a, sc, dt), dt)
        if info.volume_ml > 1e-6:
            dest = info.dest if info.dest in getattr(state, "containers", {}) else None
            return SemanticAction(ActionTag.POUR, src=held, dest=dest, volume_ml=float(info.volume_ml),
                                  tilt_rate_deg_s=abs(math.degrees(tilt2 - tilt)) / dt, speed_m_s=speed)
        return SemanticAction(ActionTag.TRANSPORT, src=held, speed_m_s=speed)

    @staticmethod
    def _accel(a: np.ndarray, sc: Any, dt: float) -> float:
        """Predicted horizontal acceleration of the held container (m/s^2): commanded velocity
        K_SPEED a[:3] against the layer's last measured velocity (sloshing tilts the surface)."""
        v_now = getattr(sc, "prev_vel", None)
        if v_now is None:
            return 0.0
        v_cmd = K_SPEED * np.asarray(a[:3], dtype=np.float64)
        dv = (v_cmd - np.asarray(v_now, dtype=np.float64)) / dt
        return float(np.hypot(dv[0], dv[1]))

    def upright(self, action: np.ndarray, env: Any) -> np.ndarray | None:
        return upright_action(action, env)

    def realize(self, repaired: Any, proposed: Any, action: np.ndarray, env: Any) -> np.ndarray:
        return scale_realize(repaired, proposed, action)


def upright_action(action: np.ndarray, env: Any) -> np.ndarray | None:
    """The action with its rotation replaced by one that turns the held container back toward
    upright: axis up x z_world (world frame), magnitude min(UPRIGHT_MAX, tilt / ROT_SCALE)
    command units; translation and gripper kept. None if nothing (known to the chemistry
    layer) is held (or, robosuite lab envs, `touched`: in a loose grasp)."""
    held = getattr(env, "held", None) or getattr(env, "touched", None)
    layer = getattr(env, "layer", None)
    if held is None or layer is None or held not in getattr(layer, "containers", {}):
        return None
    R = np.array(env.sim.data.body_xmat[layer.containers[held].body_id]).reshape(3, 3)
    up = R[:, 2]
    axis = np.cross(up, np.array([0.0, 0.0, 1.0]))
    n = float(np.linalg.norm(axis))
    a = np.array(action, dtype=np.float64)
    tilt = math.acos(max(-1.0, min(1.0, float(up[2]))))
    a[3:6] = 0.0 if n < 1e-9 else axis / n * min(UPRIGHT_MAX, tilt / ROT_SCALE)
    return a
