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
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from qp_filter.barriers import Barrier
from qp_filter.filter import CBFQPFilter
from qp_filter.model import PandaModel
from qp_filter.result import COMPILED_PATH, MODIFIED, PASS, FilterResult, compiled_pass_result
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


@dataclass(slots=True)
class FilterStats:
    """Counts of the wrapper's filter calls. A call the compiled pass test certified (the lab
    tasks' usual call, `CBFQPFilter.compiled_torque`) is counted by `add_compiled_pass` without
    building its `FilterResult`; `last` builds it on demand, and `statuses` / `paths` fold those
    passes in (status "pass", path "compiled pass test")."""

    steps: int = 0
    modified: int = 0
    braked: int = 0
    max_solve_s: float = 0.0
    total_s: float = 0.0  # wall time spent in filter calls (s)
    compiled_passes: int = 0
    _last: FilterResult | None = None
    _last_compiled: tuple[np.ndarray, float, float] | None = None  # (u, min h, s) when the latest call was one
    _statuses: dict[str, int] = field(default_factory=dict)
    _paths: dict[str, int] = field(default_factory=dict)

    def add(self, r: FilterResult) -> None:
        self.steps += 1
        self.modified += r.status == MODIFIED
        self.braked += r.braking
        self.max_solve_s = max(self.max_solve_s, r.solve_time_s)
        self.total_s += r.solve_time_s
        self._statuses[r.status.value] = self._statuses.get(r.status.value, 0) + 1
        if r.path:
            self._paths[r.path] = self._paths.get(r.path, 0) + 1
        self._last, self._last_compiled = r, None

    def add_compiled_pass(self, u: np.ndarray, min_h: float, took_s: float) -> None:
        """A call `CBFQPFilter.compiled_torque` certified (u returned, min h, wall time)."""
        self.steps += 1
        self.compiled_passes += 1
        self.total_s += took_s
        if took_s > self.max_solve_s:
            self.max_solve_s = took_s
        self._last_compiled = (u, min_h, took_s)

    @property
    def last(self) -> FilterResult | None:
        """The latest call's result."""
        if self._last_compiled is not None:
            self._last, self._last_compiled = compiled_pass_result(*self._last_compiled), None
        return self._last

    @property
    def statuses(self) -> dict[str, int]:
        out = dict(self._statuses)
        if self.compiled_passes:
            out[PASS.value] = out.get(PASS.value, 0) + self.compiled_passes
        return out

    @property
    def paths(self) -> dict[str, int]:
        out = dict(self._paths)
        if self.compiled_passes:
            out[COMPILED_PATH] = out.get(COMPILED_PATH, 0) + self.compiled_passes
        return out


def _state_reader(sim: Any, qidx: Any, vidx: Any) -> Callable[[], tuple[np.ndarray, np.ndarray]]:
    """() -> (q, dq) of the arm, read from the sim's MuJoCo data at each call. For contiguous
    indices (robosuite's arms) two views of `data.qpos` / `data.qvel` are made once and returned
    each time: MuJoCo allocates an MjData's arrays once (robosuite's MjSim keeps its one MjData for
    its lifetime), so the views always show the current state. Otherwise a fancy-index copy per
    call."""
    qs, vs = _index(qidx), _index(vidx)
    data = sim.data._data
    if isinstance(qs, slice) and isinstance(vs, slice):
        views = (data.qpos[qs], data.qvel[vs])
        return lambda: views if data is not None else views  # the closure holds the MjData too
    return lambda: (data.qpos[qs], data.qvel[vs])


def _index(idx: Any) -> slice | np.ndarray:
    """A slice for a contiguous ascending index (a view, no fancy-index copy), else the index."""
    idx = np.asarray(idx, dtype=np.intp).reshape(-1)
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)):
        return slice(int(idx[0]), int(idx[0]) + idx.size)
    return idx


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
        inner = ctrl.run_controller
        filt, stats = self.filter, self.stats
        read = _state_reader(self.env.sim, robot._ref_joint_pos_indexes, robot._ref_joint_vel_indexes)
        fast, clock = filt.compiled_pass_function(), time.perf_counter

        def filtered_run_controller() -> np.ndarray:
            nonlocal fast
            tau_ref = np.asarray(inner(), float)
            t0 = clock()
            q, dq = read()
            passed = fast(q, dq, tau_ref)  # the kernel copies q, dq; None: filter decides
            if passed is not None:
                u, h = passed
                stats.add_compiled_pass(u, h, clock() - t0)
                return u
            r = filt.filter(np.array(q), np.array(dq), tau_ref)  # copies: nothing keeps MuJoCo's memory
            stats.add(r)
            fast = filt.compiled_pass_function()  # the compiled copy may have been renewed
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
