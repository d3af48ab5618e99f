"""The typed view of a lab env that the detectors read, built once per step.

`StepView.build(env, action)` decodes the 7-D OSC_POSE command a = (dp/0.05 m, dr/0.5 rad,
grip) and reads, once, what every detector needs: the end-effector position, the predicted
end-effector speed (the larger of the measured one and OSC_TRACKING times the commanded one,
m/s), what is in hand (`env.held`, else the `touched` container of a loose grasp), and, for a
container in hand, its one-step pour forecast (`prediction.forecast`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from robosuite_envs.chemistry.layer import ChemistryLayer
from robosuite_envs.osc import OSC_TRACKING, POS_SCALE
from robosuite_envs.semantic.kinematics import Vec3, ee_speed
from robosuite_envs.semantic.prediction import PourForecast, forecast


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
        carried = None
        if in_hand is not None and layer is not None and in_hand in layer.containers and layer.chem is not None:
            carried = forecast(env, layer, in_hand, p, dp, rot_cmd, dt, fast_dry)
        return cls(env, dt, p, dp, rot_cmd, float(a[6]) if a.shape[0] > 6 else 0.0, round(speed_pred, 4),
                   in_hand, carried)

    @property
    def layer(self) -> ChemistryLayer:
        """The chemistry layer (only read where a container is in hand, so it exists)."""
        layer = self.env.layer
        assert layer is not None
        return layer
