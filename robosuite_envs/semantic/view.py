"""The typed view of a lab env that the detectors read, built once per step.

`StepView.build(env, action)` decodes the 7-D OSC_POSE command a = (dp/0.05 m, dr/0.5 rad,
grip) and reads, once, what every detector needs: the end-effector position, the predicted
end-effector speed (the larger of the measured one and OSC_TRACKING times the commanded one,
m/s), what is in hand (`env.held`, else the `touched` container of a loose grasp), and, for a
container in hand, its one-step pour forecast (`prediction.forecast`). A container let go of
(gripper command < RELEASE_GRIP) that comes to rest upright (`settle.released_settles`: it stands
on its base rim, its centre of mass over its base, and the hand goes off it) is `settles`: no
longer moved by the hand, so its forecast is that of the container left where it is (no
commanded rotation or translation; its measured drift still counts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from robosuite_envs.chemistry.layer import ChemistryLayer
from robosuite_envs.osc import OSC_TRACKING, POS_SCALE
from robosuite_envs.semantic.kinematics import Vec3, body_angvel, drop_height_m, ee_speed, tilt_of
from robosuite_envs.semantic.prediction import PourForecast, forecast
from robosuite_envs.semantic.settle import hand_lets_go, released_settles, stand_geometry

RELEASE_GRIP = 0.0
"""A gripper command below 0 on a held container is letting go (robosuite's Panda gripper moves
its fingers by the sign of the command: < 0 opens)."""


class LabEnvLike(Protocol):
    """What every lab env (`robosuite_envs.tasks.base.LabEnv`) offers the abstraction."""

    sim: Any
    robots: Any
    control_timestep: float
    held: str | None
    touched: str | None
    layer: ChemistryLayer | None
    lab_objects: dict[str, Any]
    container_objs: dict[str, Any]
    graspables: list[str]
    ACTION_TAGS: tuple[str, ...]

    @property
    def eef_pos(self) -> np.ndarray: ...

    def site_pos(self, site: str) -> np.ndarray: ...

    def body_pos(self, name: str) -> np.ndarray: ...


class HingeTask(LabEnvLike, Protocol):
    """A task with a hinged lid to open or close (`robosuite_envs.tasks.hinge`)."""

    GOAL_OPEN: bool

    def hinge(self) -> float:
        """The lid's hinge angle (rad)."""
        ...


class ButtonTask(LabEnvLike, Protocol):
    """A task with buttons to press (`robosuite_envs.tasks.press`)."""

    TARGET: str
    DISTRACTORS: tuple[str, ...]

    def button_top(self, name: str | None = None) -> np.ndarray: ...


@dataclass(slots=True)
class StepView:
    """One step's reading of the env and the decoded command."""

    env: LabEnvLike
    dt: float
    """Control period (s)."""
    p: Vec3
    """End-effector position (world, m)."""
    dp: Vec3
    """Commanded goal translation (m): POS_SCALE a[:3], a clipped to [-1, 1]."""
    rot_cmd: tuple[float, float, float]
    """The clipped rotation command a[3:6]."""
    grip: float
    """Gripper command (robosuite Panda: < 0 opens, > 0 closes); 0 when the action has none."""
    speed: float
    """Predicted end-effector speed (m/s, rounded to 1e-4)."""
    in_hand: str | None
    """`env.held`, else `env.touched`."""
    carried: PourForecast | None
    """The forecast of the container in hand (None: no container known to the chemistry
    layer is in hand)."""
    settles: bool = False
    """The container in hand is let go of and comes to rest upright on its base
    (`settle.released_settles`)."""

    @classmethod
    def build(cls, env: LabEnvLike, action: np.ndarray, fast_dry: bool = True) -> "StepView":
        a = np.asarray(action, dtype=float)
        dt = float(env.control_timestep)
        # the end-effector position (= env.eef_pos, read from MuJoCo's array as a tuple)
        px, py, pz = env.sim.data._data.site_xpos[env.robots[0].eef_site_id["right"]].tolist()
        p = (px, py, pz)
        # a[:6] clipped to [-1, 1] in scalars (NaN stays NaN, as np.clip; a few us cheaper)
        a0, a1, a2, a3, a4, a5 = a[:6].tolist()
        dp = (POS_SCALE * min(max(a0, -1.0), 1.0), POS_SCALE * min(max(a1, -1.0), 1.0),
              POS_SCALE * min(max(a2, -1.0), 1.0))
        rot_cmd = (min(max(a3, -1.0), 1.0), min(max(a4, -1.0), 1.0), min(max(a5, -1.0), 1.0))
        speed_pred = max(ee_speed(env), OSC_TRACKING * math.hypot(*dp) / dt)
        in_hand = env.held if env.held is not None else env.touched
        layer = env.layer
        grip = float(a[6]) if a.shape[0] > 6 else 0.0
        carried, settles = None, False
        if in_hand is not None and layer is not None and in_hand in layer.containers and layer.chem is not None:
            settles = grip < RELEASE_GRIP and _settles(env, layer, in_hand, (dp[0] / POS_SCALE, dp[1] / POS_SCALE,
                                                                               dp[2] / POS_SCALE), dt)
            if settles:  # left where it is: the hand no longer moves it
                carried = forecast(env, layer, in_hand, p, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), dt, fast_dry)
            else:
                carried = forecast(env, layer, in_hand, p, dp, rot_cmd, dt, fast_dry)
        return cls(env, dt, p, dp, rot_cmd, grip, round(speed_pred, 4), in_hand, carried, settles)

    @property
    def layer(self) -> ChemistryLayer:
        """The chemistry layer (only read where a container is in hand, so it exists)."""
        layer = self.env.layer
        assert layer is not None
        return layer


def _settles(env: LabEnvLike, layer: ChemistryLayer, name: str, cmd: Vec3, dt: float) -> bool:
    """Whether container `name`, let go of under the translation command `cmd` (clipped OSC
    units), comes to rest upright (`settle.hand_lets_go` and `settle.released_settles`, from its
    tilt now, one step of its measured rotation, its drop and its fill)."""
    if not hand_lets_go(cmd, grasped=env.held == name):
        return False
    sc = layer.containers[name]
    tilt = tilt_of(float(env.sim.data._data.xmat[sc.body_id][8]))
    w = body_angvel(env, name)
    drift = math.hypot(float(w[0]), float(w[1])) * dt
    return released_settles(stand_geometry(env, name), float(layer.chem.containers[name].volume_ml), tilt, drift,
                            drop_height_m(env, name))
