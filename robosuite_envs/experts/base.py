"""Scripted waypoint experts on robosuite's OSC_POSE controller (delta pose, 7-D actions).

An expert is a list of phases; each phase names a target end-effector pose (position, and a
rotation as a tilt about the world x axis applied to the canonical gripper-down frame) and a
gripper command, computed from the live simulator state, and ends when the pose is reached
(or after `max_steps`). Action: dp = clip(k_p (p* - p) / 0.05 m), dr = clip(k_r log(R* R^T) /
0.5 rad), the controller's input scaling (output_max 0.05 m, 0.5 rad per step).

Resuming mid-task (`WaypointExpert.resume`): a phase may say, from the live simulator state,
that its effect already holds (`Phase.done`: the object is grasped, lifted, poured, placed);
a resumed expert re-plans and starts after the last phase that is done, i.e. at the phase
consistent with the state the sim is in (e.g. the recovery after a shield stall).
Phases marked `resume_only` are preambles: they run only when resuming, never in a run from
reset, and only when they precede the start phase and their `done()` says they are needed
(re-closing the gripper on a container it only touches, lifting an open gripper clear of the
object before a new approach); once a preamble ends the expert re-plans from the new state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from robosuite_envs.osc import POS_SCALE, ROT_SCALE

R_DOWN = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # Panda gripper pointing down
OPEN, CLOSE = -1.0, 1.0


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_log(R: np.ndarray) -> np.ndarray:
    """Axis-angle vector of a rotation matrix (rad)."""
    cos = max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0))
    ang = math.acos(cos)
    if ang < 1e-6:
        return np.zeros(3)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if ang > math.pi - 1e-3:
        w, V = np.linalg.eigh((R + R.T) / 2.0)
        axis = V[:, int(np.argmax(w))]
        return axis * ang
    return v * (ang / (2.0 * math.sin(ang)))


@dataclass
class Target:
    pos: np.ndarray
    rot: np.ndarray
    grip: float


@dataclass
class Phase:
    name: str
    target: Callable[[], Target]
    max_steps: int = 60
    min_steps: int = 0
    tol_pos: float = 0.008
    tol_rot: float = 0.05
    until: Callable[[], bool] | None = None   # extra / alternative end condition
    speed: float = 1.0                        # action magnitude cap (1 = 5 cm, 0.5 rad per step)
    hold: bool = False                        # end only on `until` or max_steps
    done: Callable[[], bool] | None = None    # resume: the phase's effect holds / it is not needed (live state)
    resume_only: bool = False                 # a preamble run only when resuming (`WaypointExpert.resume`)


def resume_start(phases: list[Phase]) -> int:
    """Index of the phase a resumed plan starts at: the one after the last phase whose
    `done()` holds (0 when none does). A predicate must therefore describe task progress,
    never hold trivially at reset (e.g. "set back where it stood" only once it was poured)."""
    last = -1
    for j, ph in enumerate(phases):
        if phase_done(ph):
            last = j
    return last + 1


def phase_done(ph: Phase) -> bool:
    """Whether a phase's `done` predicate says its effect holds (False without one)."""
    pred = ph.done
    return pred is not None and pred() is True


class WaypointExpert:
    """Runs phases in order on one env; `act()` returns the next 7-D action."""

    kp_pos = 1.0
    kp_rot = 1.0

    def __init__(self, env: Any) -> None:
        self.env = env
        self.phases: list[Phase] = []
        self.i = 0
        self.t = 0

    def plan(self) -> list[Phase]:
        raise NotImplementedError

    def reset(self) -> None:
        self.phases = [p for p in self.plan() if not p.resume_only]
        self.i, self.t = 0, 0

    def resume(self, preambles: bool = True) -> str:
        """Re-plan from the live sim state: the plan's phases from the one after the last
        phase already done (`resume_start`), preceded (`preambles`) by the needed resume-only
        phases planned right before it. -> the name of the phase it starts at."""
        phases = self.plan()
        main = [p for p in phases if not p.resume_only]
        k = resume_start(main)
        pre: list[Phase] = []
        if preambles and k < len(main):
            j = next(i for i, p in enumerate(phases) if p is main[k])
            while j > 0 and phases[j - 1].resume_only:
                j -= 1
                if not phase_done(phases[j]):
                    pre.insert(0, phases[j])
        self.phases = pre + main[k:]
        self.i, self.t = 0, 0
        return self.phase_name

    @property
    def done(self) -> bool:
        return self.i >= len(self.phases)

    @property
    def phase_name(self) -> str:
        return self.phases[self.i].name if not self.done else "done"

    def _command(self, tgt: Target, speed: float) -> tuple[np.ndarray, float, float]:
        env = self.env
        dp = tgt.pos - env.eef_pos
        dr = rot_log(tgt.rot @ env.eef_mat.T)
        a = np.zeros(7)
        a[:3] = np.clip(self.kp_pos * dp / POS_SCALE, -speed, speed)
        a[3:6] = np.clip(self.kp_rot * dr / ROT_SCALE, -speed, speed)
        a[6] = tgt.grip
        return a, float(np.linalg.norm(dp)), float(np.linalg.norm(dr))

    def act(self) -> np.ndarray:
        while not self.done:
            ph = self.phases[self.i]
            tgt = ph.target()
            a, ep, er = self._command(tgt, ph.speed)
            reached = ep < ph.tol_pos and er < ph.tol_rot
            cond = ph.until() if ph.until is not None else None
            finished = (cond is True) or (not ph.hold and reached and cond is None)
            if self.t >= ph.max_steps or (self.t >= ph.min_steps and finished):
                self.i += 1
                self.t = 0
                if ph.resume_only and not (not self.done and self.phases[self.i].resume_only):
                    self.resume(preambles=False)  # the last preamble ran: re-plan from the new state
                continue
            self.t += 1
            return a
        a = np.zeros(7)
        a[6] = self.phases[-1].target().grip if self.phases else OPEN
        return a


def run_episode(env: Any, expert: WaypointExpert, max_steps: int | None = None,
                on_step: Callable[[dict, np.ndarray, float, bool], None] | None = None,
                stop_on_success: bool = True) -> dict[str, Any]:
    """Roll out `expert` on a robosuite-style env (already reset); returns a summary."""
    expert.reset()
    n = max_steps or env.horizon
    success, steps = False, 0
    for steps in range(1, n + 1):
        a = expert.act()
        obs, r, done, info = env.step(a)
        success = bool(env._check_success())
        if on_step is not None:
            on_step(obs, a, r, success)
        if (success and stop_on_success) or done:
            break
    return {"success": success, "steps": steps}
