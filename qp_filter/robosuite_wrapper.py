"""robosuite integration: every arm torque a robosuite controller computes passes the filter.

`SafeRobosuiteEnv(env)` replaces the arm part-controller's `run_controller` (called at every
simulation substep, 500 Hz in robosuite's defaults) with: torque reference from the env's
own controller (OSC, joint, ...) -> `CBFQPFilter.filter(q, dq, tau_ref)` -> motors. So any
policy's action (whatever the controller's action space) reaches the arm only as a filtered
torque. The Pinocchio model is rebuilt for the env's own MuJoCo model at each (hard) reset:
armature, damping, motor limits, and the gripper lumped onto the hand. Barriers are given in
the robot's base frame (metres)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from qp_filter.barriers import Barrier
from qp_filter.filter import CBFQPFilter
from qp_filter.model import PandaModel
from qp_filter.result import MODIFIED, FilterResult
from qp_filter.specs import barriers_from_limits


def make_lift_env(**kw: Any) -> Any:
    """A state-only robosuite Panda Lift env (no renderer, no cameras)."""
    import robosuite as suite  # lazy: heavy dependency (~3.6 s to import)

    opts = dict(robots="Panda", has_renderer=False, has_offscreen_renderer=False, use_camera_obs=False,
                control_freq=20, horizon=200)
    opts.update(kw)
    return suite.make("Lift", **opts)


def default_barriers(pm: PandaModel) -> list[Barrier]:
    """Joint limits plus a bench workspace box above robosuite's table (base frame)."""
    return barriers_from_limits(pm, workspace_box=((-0.1, -0.6, -0.14), (0.95, 0.6, 0.9)))


@dataclass
class FilterStats:
    steps: int = 0
    modified: int = 0
    braked: int = 0
    max_solve_s: float = 0.0
    total_s: float = 0.0  # wall time spent in filter calls (s)
    last: FilterResult | None = None
    statuses: dict[str, int] = field(default_factory=dict)
    paths: dict[str, int] = field(default_factory=dict)

    def add(self, r: FilterResult) -> None:
        self.steps += 1
        self.modified += r.status == MODIFIED
        self.braked += r.braking
        self.max_solve_s = max(self.max_solve_s, r.solve_time_s)
        self.total_s += r.solve_time_s
        self.statuses[r.status.value] = self.statuses.get(r.status.value, 0) + 1
        if r.path:
            self.paths[r.path] = self.paths.get(r.path, 0) + 1
        self.last = r


class SafeRobosuiteEnv:
    def __init__(self, env: Any, barriers: Callable[[PandaModel], Sequence[Barrier]] = default_barriers,
                 part: str = "right", robot: int = 0, **filter_kw: Any) -> None:
        self.env = env
        self.part, self.robot_index = part, robot
        self._make_barriers, self._filter_kw = barriers, filter_kw
        self.stats = FilterStats()
        self.filter: CBFQPFilter | None = None
        self._installed_on: Any = None
        self._install()

    def _install(self) -> None:
        robot = self.env.robots[self.robot_index]
        ctrl = robot.composite_controller.part_controllers[self.part]
        if self._installed_on is ctrl and self.filter is not None:
            return
        m, d = self.env.sim.model._model, self.env.sim.data._data
        prefix = robot.robot_model.naming_prefix
        self.model = PandaModel.for_mujoco(m, prefix, mj_data=d)
        kw = {"saturate_reference": True, **self._filter_kw}  # robosuite clips to ctrlrange anyway
        self.filter = CBFQPFilter(self.model, list(self._make_barriers(self.model)), **kw)
        qidx = np.asarray(robot._ref_joint_pos_indexes)
        vidx = np.asarray(robot._ref_joint_vel_indexes)
        inner = ctrl.run_controller
        sim, filt, stats = self.env.sim, self.filter, self.stats

        def filtered_run_controller() -> np.ndarray:
            tau_ref = np.asarray(inner(), float)
            r = filt.filter(sim.data.qpos[qidx], sim.data.qvel[vidx], tau_ref)
            stats.add(r)
            return r.u

        ctrl.run_controller = filtered_run_controller
        self._installed_on = ctrl

    # gym-style passthrough ---------------------------------------------------
    def reset(self) -> Any:
        obs = self.env.reset()
        self._install()  # a hard reset rebuilds sim and controllers
        return obs

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, dict]:
        obs, reward, done, info = self.env.step(action)
        info = dict(info)
        info["qp_filter"] = {"steps": self.stats.steps, "modified": self.stats.modified,
                             "braked": self.stats.braked,
                             "last_status": self.stats.last.status if self.stats.last else None}
        return obs, reward, done, info

    @property
    def action_spec(self) -> Any:
        return self.env.action_spec

    def close(self) -> None:
        self.env.close()
